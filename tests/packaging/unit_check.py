#!/usr/bin/python3
"""The packaged systemd units, as systemd itself reads them.

  unit_check.py BUILD_DIR verify      systemd-analyze verify: both units load, with no complaint
  unit_check.py BUILD_DIR security    systemd-analyze security of ema-controller.service: the overall
                                      exposure below MAX_EXPOSURE, and no exposure but the allowed ones

Both install the controller package's files (cmake --install, component controller) into a scratch root
next to a copy of this host's own units (sysinit.target, ...), so systemd-analyze --root checks the unit
files, the executables and the paths they name exactly as the package lays them out.
Exit status: 0 passed, 1 failed.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

UNITS = ["ema-controller.service", "ema-can-link.service"]

# What the controller's unit cannot give up, each as systemd-analyze security names it, with the reason.
ALLOWED = {
    "PrivateNetwork=": "the CAN interface and the tracker's UDP datagrams are the host's network",
    "RestrictAddressFamilies=~AF_(INET|INET6)": "AF_INET: the position datagrams (UDP)",
    "RestrictAddressFamilies=~…": "AF_CAN: the coil drivers",
    "RestrictAddressFamilies=~AF_UNIX": "AF_UNIX: sd_notify and the journal",
    "IPAddressDeny=": "the tracker's address is configuration ([can] position_bind), not the unit's",
    "RestrictRealtime=": "the loop runs SCHED_FIFO",
    "SystemCallFilter=~@resources": "sched_setscheduler, sched_setaffinity, mlockall's limits",
    "PrivateDevices=": "the joystick (/dev/input) and /dev/cpu_dma_latency",
    "DeviceAllow=": "the same two, read-only for input; char-rtc:r comes from ProtectClock",
    "SupplementaryGroups=": "group input owns the joystick's device node",
    "PrivateUsers=": "a user namespace would unmap group input from the device's owner",
    "RootDirectory=/RootImage=": "the package installs into the host's root",
}
# The allowed items alone score 1.9 with systemd 252's weights (README.md records it); 2.5
# leaves room for another systemd version's weights. A new exposure fails the allow list first.
MAX_EXPOSURE = 2.5


def scratch_root(build):
    root = tempfile.mkdtemp(prefix="ema-unit-root.")
    shutil.copytree("/lib/systemd/system", os.path.join(root, "lib/systemd/system"), symlinks=True)
    env = dict(os.environ, DESTDIR=root)
    subprocess.run(["cmake", "--install", build, "--prefix", "/usr", "--component", "controller"],
                   check=True, env=env, stdout=subprocess.DEVNULL)
    return root


def verify(root):
    paths = [os.path.join(root, "lib/systemd/system", u) for u in UNITS]
    r = subprocess.run(["systemd-analyze", "verify", f"--root={root}", *paths], capture_output=True, text=True)
    out = (r.stdout + r.stderr).strip()
    print(f"systemd-analyze verify: exit {r.returncode}" + (f"\n{out}" if out else ", nothing to say"))
    return r.returncode == 0 and not out


def security(root):
    r = subprocess.run(["systemd-analyze", "security", "--offline=true", f"--root={root}", UNITS[0]],
                       capture_output=True, text=True)
    print(r.stdout)
    m = re.search(r"Overall exposure level for \S+: ([0-9.]+)", r.stdout)
    if r.returncode != 0 or not m:
        print(f"FAIL: systemd-analyze security: exit {r.returncode}, no overall exposure\n{r.stderr}")
        return False
    ok = True
    for line in r.stdout.splitlines():
        if not line.startswith("✗"):
            continue
        name = line[1:].split()[0]
        if name in ALLOWED:
            print(f"allowed: {name}: {ALLOWED[name]}")
        else:
            print(f"FAIL: exposure not allowed: {line.strip()}")
            ok = False
    exposure = float(m.group(1))
    if exposure >= MAX_EXPOSURE:
        print(f"FAIL: overall exposure {exposure} >= {MAX_EXPOSURE}")
        ok = False
    else:
        print(f"ok: overall exposure {exposure} < {MAX_EXPOSURE}")
    return ok


def main():
    build, mode = sys.argv[1], sys.argv[2]
    root = scratch_root(build)
    try:
        ok = verify(root) if mode == "verify" else security(root)
    finally:
        shutil.rmtree(root)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
