#!/usr/bin/python3
"""Every verdict of ema-controller on the simulated HAL, produced by a scenario and judged by running the
executable: its summary, its --summary-json and its exit status (README.md, Running). Then SIGINT at
random instants of a long run: the CSV is whole and ends at a cycle boundary, and the summary's cycle
count equals its rows.

usage: /usr/bin/python3 tests/verdicts/verdicts_test.py [--emulator WORD]... EMA_CONTROLLER CONFIG_DIR [CASE ...]

--emulator: a word of the command that runs a cross-built EMA_CONTROLLER on this machine (qemu-user),
one option per word, in order; none on the host.
"""
import csv
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

# The exit status of each verdict (firmware/run_summary.cpp exit_status(); README.md, Running).
STATUS = {"tracked": 0, "authority lost": 4, "faulted": 5, "never armed": 6, "unstable tuning": 7,
          "interrupted": 8}
failures = []


def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def run(exe, args, timeout=120):
    """exe: the command that starts ema-controller, a list (the emulator's words, then the executable)."""
    p = subprocess.run(exe + args, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


def scenario(tmp, name, base, text):
    path = os.path.join(tmp, name + ".toml")
    with open(path, "w") as f:
        f.write(f'include = "{base}"\n{text}')
    return path


def expect_verdict(exe, tmp, name, path, verdict, extra=(), reason_has=()):
    js = os.path.join(tmp, name + ".json")
    rc, out = run(exe, ["--scenario", path, "--quiet", "--summary-json", js] + list(extra))
    summary = json.load(open(js)) if os.path.exists(js) else {}
    check(summary.get("verdict") == verdict, f"{name}: verdict {summary.get('verdict')!r}, expected {verdict!r}")
    check(rc == STATUS[verdict], f"{name}: exit status {rc}, expected {STATUS[verdict]} for {verdict}")
    check(f"verdict                 {verdict}:" in out, f"{name}: the printed summary says {verdict}")
    for text in reason_has:
        check(text in summary.get("reason", ""), f"{name}: the reason names {text!r}: {summary.get('reason')!r}")
    return summary


def verdicts(exe, config, tmp):
    feasible = os.path.join(config, "feasible_eq29_1d.toml")
    # Eq. 29 at v0 = 3 mm/s needs at most about 6.3e-3 T/m, within the cap (docs/physics.md section 4).
    s = expect_verdict(exe, tmp, "tracked", feasible, "tracked")
    check(s.get("max_error_m", 1) <= s.get("run_max_error_m", 0), "tracked: the closed-loop max is within the run's")
    # The paper's eq. 29 (v0 = 3.5 cm/s) needs 0.038-0.09 T/m to hold: the cap limits it.
    expect_verdict(exe, tmp, "authority_lost", os.path.join(config, "seed_eq29_1d.toml"), "authority lost",
                   reason_has=("the gradient cap",))
    # A driver's heartbeat stops at 5 s: the fault latches after it, whatever the robot does then.
    s = expect_verdict(exe, tmp, "faulted", scenario(tmp, "faulted", feasible, "[sim.faults]\nheartbeat_stop_after_s = 5\n"),
                       "faulted", reason_has=("driver-heartbeat",))
    check(s.get("first_fault_s", 0) >= 5.0, f"faulted: first fault at {s.get('first_fault_s')} s, not before the 5 s injection")
    # The deadman is never held: nothing arms, and the summary says what arming lacked. 5 s, because the
    # flow (3 mm/s mean) carries the unpowered robot out of the +/-5 cm workspace after about 16 s, and that
    # is a fault (a run that long is faulted, truthfully).
    expect_verdict(exe, tmp, "never_armed",
                   scenario(tmp, "never_armed", feasible, "[sim]\nduration_s = 5\n[sim.joystick]\nscript = [[0.0, 0, 0.0]]\n"),
                   "never armed", reason_has=("the deadman was not held",))
    # The paper's literal integral rule with g1 = g2 = 0.05 s, tau = 0.1 s fails Routh-Hurwitz
    # (tau1 (1 + Kc) = 0.2 < tau2 Ki = 1): refused (exit 3) unless allowed, and then the verdict says so.
    unstable = scenario(tmp, "unstable", feasible, '[tuning]\nintegral_rule = "paper"\n')
    rc, _ = run(exe, ["--scenario", unstable, "--quiet"])
    check(rc == 3, f"unstable: refused without --allow-unstable (exit {rc}, expected 3)")
    expect_verdict(exe, tmp, "unstable", unstable, "unstable tuning", extra=["--allow-unstable"])


def usage(exe, config, tmp):
    feasible = os.path.join(config, "feasible_eq29_1d.toml")
    log = os.path.join(tmp, "usage.csv")
    for args, what in ((["--scenario", feasible, "--check-config", feasible, "--log", log], "--scenario with --check-config"),
                       (["--check-config", feasible, "--log", log], "--log without --scenario"),
                       (["--settings-table", "board", "--scenario", feasible, "--log", log], "--settings-table with --scenario"),
                       ([], "no action")):
        rc, out = run(exe, args)
        check(rc == 2 and "ema-controller:" in out, f"usage: {what}: exit {rc}, expected 2")
        check(not os.path.exists(log), f"usage: {what}: no log written")


def interrupted(exe, config, tmp, repeats):
    # 3600 s of virtual time takes minutes of wall time with a log, so every SIGINT lands mid-run.
    long = scenario(tmp, "long", os.path.join(config, "feasible_eq29_1d.toml"), "[sim]\nduration_s = 3600\n")
    rng = random.Random(20261215)
    for k in range(repeats):
        log, js = os.path.join(tmp, f"sigint{k}.csv"), os.path.join(tmp, f"sigint{k}.json")
        p = subprocess.Popen(exe + ["--scenario", long, "--quiet", "--log", log, "--summary-json", js],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # The random instant counts from the run's start: the log exists once the signal handlers are in
        # place and the scenario is loaded (firmware/main.cpp, run_simulated). Start-up takes milliseconds
        # natively and far longer under qemu-user, so a delay counted from the spawn could land before it.
        started_by = time.monotonic() + 60
        while not os.path.exists(log) and p.poll() is None and time.monotonic() < started_by:
            time.sleep(0.01)
        if not os.path.exists(log):
            p.kill()
            out, _ = p.communicate()
            check(False, f"SIGINT/SIGTERM run {k}: no log {log} after 60 s (exit {p.returncode}): {out[-500:]!r}")
            continue
        time.sleep(rng.uniform(0.05, 1.0))
        p.send_signal(rng.choice((signal.SIGINT, signal.SIGTERM)))
        out, _ = p.communicate(timeout=60)
        summary = json.load(open(js)) if os.path.exists(js) else {}
        with open(log, newline="") as f:
            text = f.read()
        rows = list(csv.reader(text.splitlines()))
        header, data = rows[0], rows[1:]
        whole = text.endswith("\n") and all(len(r) == len(header) for r in data)
        # Every row is one cycle: t_s = k / 1000 s (1 kHz, config/base.toml), the last the shutdown cycle.
        at_cycles = all(abs(float(r[0]) - i * 1e-3) < 5e-7 for i, r in enumerate(data))
        state = header.index("state")
        ok = (p.returncode == STATUS["interrupted"] and summary.get("verdict") == "interrupted" and whole and
              at_cycles and data and data[-1][state] == "6" and summary.get("cycles") == len(data))
        check(ok, f"SIGINT/SIGTERM run {k}: exit {p.returncode}, verdict {summary.get('verdict')}, {len(data)} rows "
                  f"whole {whole}, at cycle boundaries {at_cycles}, last state {data[-1][state] if data else None}, "
                  f"summary cycles {summary.get('cycles')}")
        os.remove(log)


def main():
    args, emulator = sys.argv[1:], []
    while len(args) >= 2 and args[0] == "--emulator":
        emulator.append(args[1])
        args = args[2:]
    if len(args) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    exe, config = emulator + [os.path.abspath(args[0])], os.path.abspath(args[1])
    cases = args[2:] or ["verdicts", "usage", "interrupted"]
    with tempfile.TemporaryDirectory() as tmp:
        if "verdicts" in cases:
            verdicts(exe, config, tmp)
        if "usage" in cases:
            usage(exe, config, tmp)
        if "interrupted" in cases:
            interrupted(exe, config, tmp, 20)
    print(f"{len(failures)} check(s) failed" if failures else "all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
