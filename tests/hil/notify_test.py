#!/usr/bin/python3
"""The service manager's notification protocol, for real: ema-controller with NOTIFY_SOCKET pointing at a
unix datagram socket this test owns, over vcan0 with ema-bench-sim (run inside scripts/vcan-run by
notify_test.sh).

  notify_test.py CONTROLLER BENCH SCENARIO WORK

1. The controller starts alone (no drivers on the bus): it reports waiting-for-drivers and pings the
   watchdog (its loop cycles while it waits), and sends no READY=1.
2. The bench starts: READY=1 arrives, after the bench started, with the supervisor past waiting.
3. The loop thread alone is stopped (ptrace PTRACE_SEIZE + PTRACE_INTERRUPT of the main thread; the
   notifier's thread keeps running): at most one ping within a ping interval of the stop (earned by the
   cycles before it), then no WATCHDOG=1 for 5 ping intervals. Released (PTRACE_DETACH), the pings come back.
4. SIGINT: STOPPING=1, then the controller exits.

The ping interval is half of WATCHDOG_USEC (sd_watchdog_enabled(3)); 400 ms gives 200 ms.
Exit status: 0 passed, 1 failed.
"""
import ctypes
import os
import signal
import socket
import subprocess
import sys
import threading
import time

WATCHDOG_USEC = 400_000
PING_S = WATCHDOG_USEC / 2 / 1e6
STATUS_POLL_S = 0.02  # ServiceNotifier::kStatusPollNs (firmware/service/service_notifier.hpp)
PTRACE_DETACH, PTRACE_SEIZE, PTRACE_INTERRUPT = 17, 0x4206, 0x4207
WALL = 0x40000000  # __WALL: wait for a thread of another process we trace

libc = ctypes.CDLL(None, use_errno=True)
libc.ptrace.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]
libc.ptrace.restype = ctypes.c_long


class Listener:
    """Every datagram with its CLOCK_MONOTONIC arrival time."""

    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(path)
        self.sock.settimeout(0.05)
        self.messages, self.lock, self.done = [], threading.Lock(), False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while not self.done:
            try:
                data = self.sock.recv(4096).decode()
            except socket.timeout:
                continue
            with self.lock:
                for line in data.split("\n"):
                    if line:
                        self.messages.append((time.monotonic(), line))

    def since(self, t0, prefix):
        with self.lock:
            return [(t, m) for t, m in self.messages if t >= t0 and m.startswith(prefix)]

    def wait_for(self, t0, prefix, timeout_s):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            got = self.since(t0, prefix)
            if got:
                return got[0]
            time.sleep(0.01)
        return None


failures = 0


def check(ok, what):
    global failures
    print(("ok: " if ok else "FAIL: ") + what)
    failures += not ok


def ptrace(request, pid):
    if libc.ptrace(request, pid, None, None) != 0:
        raise OSError(ctypes.get_errno(), f"ptrace({request:#x}, {pid})")


def main():
    controller, bench, scenario, work = sys.argv[1:5]
    listener = Listener(os.path.join(work, "notify.sock"))
    env = dict(os.environ, NOTIFY_SOCKET=os.path.join(work, "notify.sock"), WATCHDOG_USEC=str(WATCHDOG_USEC))
    env.pop("WATCHDOG_PID", None)
    t_start = time.monotonic()
    ctrl = subprocess.Popen([controller, "--scenario", scenario], env=env, stdout=open(f"{work}/ctrl.out", "w"),
                            stderr=subprocess.STDOUT)
    bench_proc = None
    try:
        # 1. Alone on the bus. From its first report on, 1 s of waiting holds 5 ping intervals; at least 2
        #    pings leave room for a loaded host.
        waiting = listener.wait_for(t_start, "STATUS=supervisor waiting-for-drivers", 20)
        check(waiting is not None, "STATUS: waiting-for-drivers once the loop runs")
        t_wait = waiting[0] if waiting else time.monotonic()
        time.sleep(max(0.0, t_wait + 1.0 - time.monotonic()))
        check(not listener.since(t_start, "READY=1"), "no READY=1 while no driver answers")
        status = listener.since(t_start, "STATUS=")
        check(bool(status) and "waiting-for-drivers" in status[-1][1], f"STATUS while alone: {status[-1:]}")
        pings = len(listener.since(t_wait, "WATCHDOG=1"))
        check(pings >= 2, f"watchdog pings while the loop waits for drivers ({pings} in 1 s)")

        # 2. The drivers answer.
        t_bench = time.monotonic()
        bench_proc = subprocess.Popen([bench, "--scenario", scenario, "--duration", "0"],
                                      stdout=open(f"{work}/bench.out", "w"), stderr=subprocess.STDOUT)
        ready = listener.wait_for(t_start, "READY=1", 20)
        check(ready is not None and ready[0] > t_bench, f"READY=1 after the bench started ({ready})")
        time.sleep(3 * STATUS_POLL_S)
        status = listener.since(t_start, "STATUS=")
        check(bool(status) and "waiting-for-drivers" not in status[-1][1], f"STATUS once ready: {status[-1:]}")
        check(len(listener.since(t_start, "READY=1")) == 1, "READY=1 once")

        # 3. The loop thread stops making progress; the process and its notifier thread go on.
        ptrace(PTRACE_SEIZE, ctrl.pid)
        ptrace(PTRACE_INTERRUPT, ctrl.pid)
        os.waitpid(ctrl.pid, WALL)  # returns once the main thread (the loop's) is stopped
        t_stop = time.monotonic()
        # The notifier pings at its next tick when the counter advanced since its previous ping, so cycles
        # run between that ping and the stop earn one more ping up to one interval (plus a status poll and
        # margin) after the stop; it is the last: the counter then stands still.
        grace = t_stop + PING_S + STATUS_POLL_S + 0.1
        time.sleep(grace - t_stop + 5 * PING_S)
        after = [t - t_stop for t, _ in listener.since(t_stop, "WATCHDOG=1")]
        check(len(after) <= 1 and all(t < grace - t_stop for t in after),
              f"at most the one ping the cycles before the stop earned, within {grace - t_stop:.2f} s ({after})")
        late = [t for t in after if t >= grace - t_stop]
        check(not late, f"no WATCHDOG=1 for {5 * PING_S:.1f} s while the loop thread is stopped ({late})")
        check(ctrl.poll() is None, "the controller process is still alive (only its loop thread stopped)")
        t_resume = time.monotonic()
        ptrace(PTRACE_DETACH, ctrl.pid)
        back = listener.wait_for(t_resume, "WATCHDOG=1", 5.0)  # generous: a loaded host resumes slowly
        check(back is not None, f"pings resume once the loop runs again ({back and back[0] - t_resume:.3f} s)")

        # 4. Shutdown.
        t_int = time.monotonic()
        ctrl.send_signal(signal.SIGINT)
        ctrl.wait(timeout=20)
        check(listener.wait_for(t_int, "STOPPING=1", 2) is not None, "STOPPING=1 at shutdown")
    finally:
        for p in (ctrl, bench_proc):
            if p and p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
        listener.done = True
        with open(f"{work}/notify.log", "w") as f:
            for t, m in listener.messages:
                f.write(f"{t - t_start:.3f} {m}\n")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
