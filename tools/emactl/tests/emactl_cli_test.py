#!/usr/bin/python3
"""emactl's command line without a bus: help, usage errors, refused configurations, a missing interface,
and calibrate --probe (the field-probe path of the shared solver) on readings generated here.

Usage: emactl_cli_test.py EMACTL CONFIG.toml WORK_DIR
"""
import os
import random
import subprocess
import sys
import tomllib

failures = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        failures.append(what)


def run(emactl, *args):
    p = subprocess.run([emactl, *args], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


# config/axes_3d.toml's matrix, which config/hil_commissioning_3d.toml includes [T/m/A].
A = [[2.5e-3, 0.4e-3, -2.5e-3, -0.4e-3, 1.0e-3, 0.2e-3, -1.0e-3, -0.2e-3],
     [0.3e-3, 2.5e-3, -0.3e-3, -2.5e-3, 0.2e-3, 1.0e-3, -0.2e-3, -1.0e-3],
     [0.8e-3, 0.8e-3, 0.8e-3, 0.8e-3, -2.0e-3, -2.0e-3, -2.0e-3, -2.0e-3]]


def hadamard8():
    h = [[1]]
    while len(h) < 8:
        h = [r + r for r in h] + [r + [-x for x in r] for r in h]
    return h


def probe_csv(path, a, c, sigma, seed):
    rng = random.Random(seed)
    with open(path, "w") as f:
        f.write(",".join([f"i{k}_a" for k in range(8)] + ["gx_tpm", "gy_tpm", "gz_tpm"]) + "\n")
        for row in hadamard8():
            for sign in (1, -1):
                i = [sign * c * x for x in row]
                g = [sum(a[r][k] * i[k] for k in range(8)) + rng.gauss(0, sigma) for r in range(3)]
                f.write(",".join(repr(x) for x in i + g) + "\n")


def main():
    emactl, cfg, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    rc, out, _ = run(emactl, "--help")
    check(rc == 0 and "Exit status" in out and "calibrate" in out, "--help lists the subcommands and the exit statuses")
    rc, out, _ = run(emactl, "coil-test", "--help")
    check(rc == 0 and "--arm" in out and "--limit" in out, "coil-test --help states the safety options")
    rc, _, err = run(emactl, "scan")
    check(rc == 2 and "--config" in err, f"no --config: exit {rc}, asks for it")
    bad = os.path.join(work, "bad.toml")
    with open(bad, "w") as f:
        f.write('include = "%s"\n[can]\nwatchdog_cycles = 0\n' % os.path.abspath(cfg))
    rc, _, err = run(emactl, "--config", bad, "scan")
    check(rc == 3 and "watchdog_cycles" in err and "bad.toml" in err, f"refused configuration: exit {rc}, names file and key ({err.strip()})")
    rc, _, err = run(emactl, "--config", cfg, "coil-test", "0", "--current", "0.2")
    check(rc == 2 and "--arm" in err, f"coil-test without --arm: exit {rc} ({err.strip()})")
    rc, _, err = run(emactl, "--config", cfg, "wiring-check", "--arm", "--current", "0.8")
    check(rc == 2 and "0.8" in err and "limit" in err, f"--current above the 0.5 A limit: exit {rc} ({err.strip()})")
    rc, _, err = run(emactl, "--config", cfg, "coil-test", "8", "--current", "0.2", "--arm")
    check(rc == 2 and "no such coil" in err, f"coil 8 of 8 coils (0..7): exit {rc} ({err.strip()})")
    rc, _, err = run(emactl, "--config", cfg, "--interface", "vcan9", "scan")
    check(rc == 4 and "vcan9" in err, f"missing interface: exit {rc}, names it ({err.strip()})")
    rc, _, err = run(emactl, "decode", os.path.join(work, "absent.log"))
    check(rc == 4 and "absent.log" in err, f"decode of a missing capture: exit {rc}")

    # Field probe: 16 Hadamard patterns of +-0.5 A, readings with 1-sigma 2e-5 T/m. The covariance
    # sigma^2 (I^T I)^-1 with I^T I = 16 c^2 Id gives each entry sigma / (4 c) = 1e-5 T/m/A; every one of
    # the 24 within 4.5 of those (a false failure once in 6000 seeds).
    sigma, c = 2e-5, 0.5
    csv_path, snippet = os.path.join(work, "probe.csv"), os.path.join(work, "probe.toml")
    probe_csv(csv_path, A, c, sigma, 11)
    rc, out, err = run(emactl, "--config", cfg, "calibrate", "--probe", csv_path, "--probe-sigma", str(sigma),
                       "--output", snippet)
    check(rc == 0 and "pass" in out, f"calibrate --probe: exit {rc} {err.strip()}")
    if rc == 0:
        with open(snippet, "rb") as f:
            got = tomllib.load(f)["coils"]["actuation_tpm_per_a"]
        worst = max(abs(got[r][k] - A[r][k]) for r in range(3) for k in range(8)) / (sigma / (4 * c))
        check(worst <= 4.5, f"calibrate --probe: every entry within 4.5 sigma (worst {worst:.2f})")
    # The same bench with its z row the sum of the others: rank 2, refused, no snippet.
    a2 = [A[0], A[1], [A[0][k] + A[1][k] for k in range(8)]]
    probe_csv(csv_path, a2, c, sigma, 12)
    os.remove(snippet) if os.path.exists(snippet) else None
    rc, out, _ = run(emactl, "--config", cfg, "calibrate", "--probe", csv_path, "--probe-sigma", str(sigma),
                     "--output", snippet)
    check(rc == 1 and "rank 2" in out and not os.path.exists(snippet), f"rank-deficient probe readings refused: exit {rc}")
    # Readings 10 x noisier than stated: the residual is not explained, refused.
    probe_csv(csv_path, A, c, 10 * sigma, 13)
    rc, out, _ = run(emactl, "--config", cfg, "calibrate", "--probe", csv_path, "--probe-sigma", str(sigma))
    check(rc == 1 and "residual not explained" in out, f"residual beyond the stated noise refused: exit {rc}")
    with open(csv_path, "a") as f:
        f.write("0.5,abc,0,0,0,0,0,0,0,0,0\n")
    rc, _, err = run(emactl, "--config", cfg, "calibrate", "--probe", csv_path, "--probe-sigma", str(sigma))
    check(rc == 4 and "probe.csv:18" in err and "abc" in err, f"bad probe cell named by file and line: exit {rc} ({err.strip()})")
    print(f"{len(failures)} check(s) failed" if failures else "every check passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
