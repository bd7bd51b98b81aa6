#!/usr/bin/python3
"""ema-controller --check-system as a process: its lines and exit statuses.

    check_system_test.py host CONTROLLER CONFIG_DIR   # no CAN here: failures and usage errors
    check_system_test.py vcan CONTROLLER CONFIG_DIR   # inside scripts/vcan-run: vcan0 up, then broken

Exit statuses of --check-system (firmware/system_check/check_line.hpp): 0 every check passed, 9
warnings and no failure, 10 a failure; 2 a usage error.
"""
import os
import re
import socket
import subprocess
import sys
import tempfile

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
