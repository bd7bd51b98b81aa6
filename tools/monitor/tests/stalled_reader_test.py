#!/usr/bin/python3
"""A telemetry reader that stops reading costs the loop nothing; what it missed is counted.

usage: stalled_reader_test.py CONTROLLER CONFIG_DIR OUT_DIR [SECONDS]

Two paced runs (ema-controller --realtime) of the same scenario, every cycle published (rate_hz = the loop
rate, the heaviest stream), one after the other:
  without a reader  nobody listens on the port (each datagram refused by the kernel, counted);
  stalled reader    a socket with the smallest receive buffer that reads nothing for the first half of the
                    run, then reads again: the kernel drops what does not fit meanwhile.
Asserted: both runs reach the same verdict with no overrun fault; the publisher never lost a datagram
to a full send buffer; the reader's sequence numbers account for every datagram the controller says it
sent (received + the gaps = sent), and the stall did drop some. Printed, not asserted (this machine is
shared): the loop's wake-up and compute percentiles of both runs side by side with their ratio.
"""
import os
import re
import select
import socket
import struct
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import live_run  # noqa: E402

failures = []


def check(ok, what):
    print(("pass  " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def run(controller, scenario):
    r = subprocess.run([controller, "--scenario", scenario, "--realtime", "--quiet"], capture_output=True, text=True,
                       timeout=120)
    out = r.stdout
    fig = {"status": r.returncode, "out": out}
    for name, key in (("wake", "wake-up latency"), ("compute", "compute time")):
        m = re.search(key + r" \[us\]: p50 (\S+) p99 (\S+) p99\.9 (\S+) max (\S+)", out)
        fig[name] = [float(x) for x in m.groups()] if m else None
    m = re.search(r"(\d+) samples and (\d+) events sent, (\d+) dropped \(socket buffer full\), (\d+) refused", out)
    fig["samples"], fig["events"], fig["dropped"], fig["refused"] = (int(x) for x in m.groups()) if m else (0, 0, -1, -1)
    m = re.search(r"overrun faults (\d+)", out)
    fig["overrun_faults"] = int(m.group(1)) if m else -1
    m = re.search(r"^verdict\s+(\w[\w ]*?):", out, re.M)
    fig["verdict"] = m.group(1) if m else None
    return fig


class StalledReader(threading.Thread):
    """Binds now; reads nothing until resume_at (monotonic), then everything, until stopped."""

    def __init__(self, port, resume_at):
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1)  # the kernel's minimum
        self.sock.bind(("127.0.0.1", port))
        self.resume_at, self.stop, self.seqs = resume_at, False, []

    def run(self):
        while time.monotonic() < self.resume_at:
            time.sleep(0.01)
        while not self.stop:
            if select.select([self.sock], [], [], 0.1)[0]:
                b = self.sock.recv(4096)
                self.seqs.append(struct.unpack_from("<I", b, 12)[0])


def main():
    controller, config_dir, out = (os.path.abspath(a) for a in sys.argv[1:4])
    seconds = float(sys.argv[4]) if len(sys.argv) > 4 else 5.0
    os.makedirs(out, exist_ok=True)
    port = live_run.free_port(socket.SOCK_DGRAM)
    scenario = os.path.join(out, "stalled.toml")
    live_run.write_scenario(scenario, config_dir, port, seconds, "rate_hz = 200\n")  # into [telemetry]

    base = run(controller, scenario)
    reader = StalledReader(port, time.monotonic() + seconds / 2)
    reader.start()
    stalled = run(controller, scenario)
    time.sleep(0.3)
    reader.stop = True
    reader.join()

    for name, f in (("without a reader", base), ("stalled reader", stalled)):
        check(f["status"] == base["status"] and f["verdict"] == base["verdict"] and f["overrun_faults"] == 0,
              f"{name}: verdict {f['verdict']}, exit status {f['status']}, overrun faults {f['overrun_faults']}")
        check(f["dropped"] == 0, f"{name}: the publisher never found its send buffer full ({f['dropped']} dropped)")
    check(base["refused"] > 0, f"without a reader the kernel refused {base['refused']} datagrams, counted")
    sent = stalled["samples"] + stalled["events"]
    seqs = reader.seqs
    gaps = sum(b - a - 1 for a, b in zip(seqs, seqs[1:]))
    lost = (seqs[0] if seqs else 0) + gaps + (sent - 1 - seqs[-1] if seqs else sent)
    check(len(seqs) > 0 and all(b > a for a, b in zip(seqs, seqs[1:])), f"the reader received {len(seqs)} datagrams in order")
    check(len(seqs) + lost == sent, f"received {len(seqs)} + lost by the sequence numbers {lost} = {len(seqs) + lost}, "
          f"the {sent} the controller sent")
    check(lost > 0, f"the stall dropped {lost} datagrams ({100 * lost / max(sent, 1):.0f} %), counted by the reader")

    lines = [f"loop timing, {seconds:g} s paced at 200 Hz, every cycle published (us; ratio = stalled / without)",
             f"{'':22}{'p50':>9}{'p99':>9}{'p99.9':>9}{'max':>10}"]
    for name in ("wake", "compute"):
        b, s = base[name], stalled[name]
        if not b or not s:
            lines.append(f"{name}: not printed by the controller")
            continue
        lines.append(f"{name + ' without reader':22}" + "".join(f"{v:>9g}" for v in b[:3]) + f"{b[3]:>10g}")
        lines.append(f"{name + ' stalled reader':22}" + "".join(f"{v:>9g}" for v in s[:3]) + f"{s[3]:>10g}")
        lines.append(f"{name + ' ratio':22}" + "".join(f"{(x / y if y else float('nan')):>9.2f}" for x, y in zip(s, b)))
    report = "\n".join(lines)
    print(report)
    with open(os.path.join(out, "stalled-reader.txt"), "w") as f:
        f.write(report + "\n")
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
