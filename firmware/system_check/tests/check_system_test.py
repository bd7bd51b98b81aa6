#!/usr/bin/python3
"""ema-controller --check-system as a process: its lines and exit statuses.

    check_system_test.py host CONTROLLER CONFIG_DIR   # no CAN here: failures and usage errors
    check_system_test.py vcan CONTROLLER CONFIG_DIR   # inside scripts/vcan-run: vcan0 up, then broken;
                                                      # then a real CAN device (slcan) with bit timing

Exit statuses of --check-system (firmware/system_check/check_line.hpp): 0 every check passed, 9
warnings and no failure, 10 a failure; 2 a usage error.
"""
import fcntl
import os
import re
import socket
import struct
import subprocess
import sys
import tempfile
import threading

ALL_PASS, WARNINGS, FAILED, USAGE = 0, 9, 10, 2
failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(argv):
    p = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def lines_of(stdout):
    """{check name: (outcome, rest)} of the report's lines."""
    out = {}
    for line in stdout.splitlines():
        # "warn  " + the name padded to 20 + " " + the rest (format_line in check_line.cpp)
        m = re.match(r"^(pass|warn|fail)  (.{20}) (.*)$", line)
        if m:
            out[m.group(2).strip()] = (m.group(1), m.group(3))
    return out


def write_config(folder, config_dir, name, can_keys, runtime_keys=""):
    """A board configuration: the HIL scenario with [can] and [runtime] overridden."""
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write('include = "%s"\n\n[can]\n%s\n\n[runtime]\n%s\n'
                % (os.path.join(config_dir, "hil_feasible_eq29_1d.toml"), can_keys, runtime_keys))
    return path


def host(controller, config_dir, work):
    # Usage errors: contradictory modes, and a configuration of the simulated HAL.
    sim = os.path.join(config_dir, "feasible_eq29_1d.toml")
    for other in (["--scenario", sim], ["--check-config", sim], ["--settings-table", "board"]):
        rc, _, err = run([controller, "--check-system", sim] + other)
        check(rc == USAGE, "--check-system with %s: usage error 2 (got %d: %s)" % (other[0], rc, err.strip()))
    rc, _, err = run([controller, "--check-system", sim])
    check(rc == USAGE and 'hal.kind = "sim"' in err, "a simulated-HAL configuration: usage error naming hal.kind (%d: %s)"
          % (rc, err.strip()))

    # A missing interface and SCHED_FIFO 80 without the privilege: RLIMIT_RTPRIO 0 and, for root, no
    # CAP_SYS_NICE in the bounding set (so not in the executable's effective set either).
    cfg = write_config(work, config_dir, "missing.toml", 'interface = "emanocan9"', "priority = 80")
    argv = ["prlimit", "--rtprio=0"]
    if os.geteuid() == 0:
        argv += ["setpriv", "--bounding-set", "-sys_nice"]
    rc, out, err = run(argv + [controller, "--check-system", cfg])
    got = lines_of(out)
    print(out + err)
    check(rc == FAILED, "missing interface: exit status 10 (got %d)" % rc)
    check(got.get("can interface", ("",))[0] == "fail" and "no interface emanocan9" in got["can interface"][1],
          "the interface line fails naming emanocan9")
    check("can bit rate" not in got, "no bit-timing lines for a missing interface")
    check(got.get("rt priority", ("",))[0] == "fail" and "RLIMIT_RTPRIO 0" in got["rt priority"][1]
          and "LimitRTPRIO=80" in got["rt priority"][1], "the rt priority line fails with RLIMIT_RTPRIO 0 and the fix")
    check(out.rstrip().endswith("(exit status 10)"), "the tally line states exit status 10")


def vcan(controller, config_dir, work):
    # The HIL runtime (default policy, no locking) so that only the link and the operator decide.
    runtime = "priority = 0\nlock_memory = false\nhold_cpu_dma_latency = false\ncpu = -1"
    cfg = write_config(work, config_dir, "vcan.toml", 'interface = "vcan0"\nposition_port = 47000', runtime)

    # vcan0 up: no failure. Warnings, whatever the kernel: vcan has no bit timing (interface, state,
    # bit rate, restart-ms, error reporting) and the operator is scripted; its queue never fills.
    rc, out, err = run([controller, "--check-system", cfg])
    got = lines_of(out)
    print(out + err)
    check(rc == WARNINGS, "vcan0 up: exit status 9, warnings and no failure (got %d)" % rc)
    check(all(o != "fail" for o, _ in got.values()), "no line fails")
    check(got.get("can interface", ("",))[0] == "warn" and "virtual bus" in got["can interface"][1],
          "the interface line warns: a virtual bus")
    for name in ("can state", "can bit rate", "can restart-ms", "can error reporting"):
        check(got.get(name, ("",))[0] == "warn" and got[name][1].startswith("vcan: no bit timing, virtual bus"),
              "%s: warn, vcan: no bit timing, virtual bus" % name)
    check(got.get("can txqueuelen", ("",))[0] == "pass", "txqueuelen passes: vcan delivers within the write")
    check(got.get("joystick", ("",))[0] == "warn", "the scripted operator warns")
    check(got.get("position port", ("",))[0] == "pass", "port 47000 is free")

    # Another socket on the port: that line fails.
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 47000))
        rc, out, _ = run([controller, "--check-system", cfg])
    got = lines_of(out)
    check(rc == FAILED and got.get("position port", ("",))[0] == "fail" and "in use" in got["position port"][1],
          "port 47000 held by another socket: the port line fails, exit 10 (got %d)" % rc)

    # vcan0 set down: the interface fails with the command that brings it up.
    subprocess.run(["ip", "link", "set", "vcan0", "down"], check=True)
    try:
        rc, out, _ = run([controller, "--check-system", cfg])
    finally:
        subprocess.run(["ip", "link", "set", "vcan0", "up"], check=True)
    got = lines_of(out)
    print(out)
    check(rc == FAILED, "vcan0 down: exit status 10 (got %d)" % rc)
    check(got.get("can interface", ("",))[0] == "fail" and "is down" in got["can interface"][1]
          and "ip link set vcan0 up" in got["can interface"][1], "the interface line fails: down, with the fix")

    slcan(controller, config_dir, work, runtime)


class SlcanLink:
    """A CAN device of kind "can" with bit timing, without hardware: the kernel's slcan driver on a pseudo
    terminal (line discipline N_SLCAN). The kernel names it (can0 on Linux 6.1, the next free canN
    beside other CAN devices); SIOCGIFNAME on the terminal tells which. A thread reads the adapter's
    side, so the driver's commands ("O\\r" on up) are taken and `ip link set up` returns."""

    N_SLCAN, TIOCSETD, SIOCGIFNAME = 17, 0x5423, 0x8910

    def __enter__(self):
        release = os.uname().release
        ko = "/usr/lib/uml/modules/%s/kernel/drivers/net/can/slcan/slcan.ko" % release
        if not os.path.isdir("/sys/module/slcan"):
            loaded = subprocess.run(["insmod", ko] if os.path.exists(ko) else ["modprobe", "slcan"],
                                    capture_output=True, text=True)
            if loaded.returncode != 0:
                raise RuntimeError("cannot load slcan: " + loaded.stderr.strip())
        self.master, self.slave = os.openpty()
        fcntl.ioctl(self.slave, self.TIOCSETD, struct.pack("i", self.N_SLCAN))
        self.name = fcntl.ioctl(self.slave, self.SIOCGIFNAME, bytes(16)).split(b"\0")[0].decode()
        threading.Thread(target=self._drain, daemon=True).start()
        return self

    def _drain(self):
        try:
            while os.read(self.master, 256):
                pass
        except OSError:
            pass

    def set(self, bitrate, txqueuelen):
        for cmd in (["ip", "link", "set", self.name, "down"],
                    ["ip", "link", "set", self.name, "type", "can", "bitrate", str(bitrate)],
                    ["ip", "link", "set", self.name, "txqueuelen", str(txqueuelen)],
                    ["ip", "link", "set", self.name, "up"]):
            subprocess.run(cmd, check=True)

    def __exit__(self, *exc):
        os.close(self.slave)
        os.close(self.master)


def slcan(controller, config_dir, work, runtime):
    # The HIL scenario's link: 2 coils on 2 nodes, classic CAN at 1 Mbit/s, watchdog 10 cycles. Frames:
    # 1 setpoint frame (4 coils a frame) + SYNC = 2 a cycle; 2 x 10 + 1 heartbeat + 2 NMT starts = 23
    # needed; one cycle at worst 2 + 3 = 5.
    with SlcanLink() as link:
        cfg = write_config(work, config_dir, "slcan.toml", 'interface = "%s"\nposition_port = 47000' % link.name,
                           runtime)
        link.set(1000000, 23)
        rc, out, err = run([controller, "--check-system", cfg])
        got = lines_of(out)
        print(out + err)
        check(rc == WARNINGS, "slcan %s at 1 Mbit/s: exit status 9 (got %d)" % (link.name, rc))
        check(got.get("can interface", ("",))[0] == "pass" and "kind can" in got["can interface"][1],
              "the interface line passes: kind can, up")
        check(got.get("can state", ("",))[0] == "pass" and got["can state"][1].startswith("error-active"),
              "the state line passes: error-active")
        check(got.get("can bit rate", ("",))[0] == "pass" and got["can bit rate"][1].startswith("1000000 bit/s"),
              "the bit rate line passes: 1000000 bit/s")
        # slcan cannot restart from bus-off nor report bus errors: the kernel refuses both settings.
        check(got.get("can restart-ms", ("",))[0] == "warn" and got["can restart-ms"][1].startswith("restart-ms 0"),
              "restart-ms 0 warns")
        check(got.get("can error reporting", ("",))[0] == "warn", "berr-reporting off warns")
        check(got.get("can txqueuelen", ("",))[0] == "pass", "txqueuelen 23 passes (23 needed)")

        link.set(500000, 4)
        rc, out, _ = run([controller, "--check-system", cfg])
        got = lines_of(out)
        print(out)
        check(rc == FAILED, "slcan %s at 500 kbit/s, txqueuelen 4: exit status 10 (got %d)" % (link.name, rc))
        check(got.get("can bit rate", ("",))[0] == "fail" and got["can bit rate"][1].startswith("500000 bit/s")
              and "bitrate 1000000" in got["can bit rate"][1], "the bit rate line fails: 500000 bit/s, with the fix")
        check(got.get("can txqueuelen", ("",))[0] == "fail" and "txqueuelen 23" in got["can txqueuelen"][1],
              "txqueuelen 4 fails (one cycle takes 5 at worst), fix txqueuelen 23")


def main():
    mode, controller, config_dir = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])
    with tempfile.TemporaryDirectory() as work:
        {"host": host, "vcan": vcan}[mode](controller, config_dir, work)
    if failures:
        print("%d check(s) failed" % len(failures), file=sys.stderr)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
