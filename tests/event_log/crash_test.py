#!/usr/bin/python3
"""The event log and the run log survive SIGKILL at any instant.

  crash_test.py [--emulator WORD]... CONTROLLER CONFIG_DIR [--repeats N] [--seed S]

A deterministic virtual-time run (the shipped feasible 1-axis scenario with the deadman toggled every
0.25 s, then a driver's heartbeat stopped: state changes, a fault) is run once to its end as the reference,
then N times more, each SIGKILLed after a delay drawn from a seeded generator over the reference's wall
time. After each kill:

- the event log, when the run got as far as creating it, opens with Python's own sqlite3 module (not the
  controller's code), PRAGMA integrity_check says ok, it is schema version 1, its rows run seq 1, 2, ...
  without a gap, their loop times never decrease, every kind is one the schema knows, and the rows are a
  prefix of the reference's (every column but the wall clock's utc_ns): nothing torn, nothing mis-read;
  `ema-controller --events` prints it (exit 0, one line per row);
- the CSV run log is a byte prefix of the reference's, and the reader the tests and the plot use
  (tests/hil/hilcheck/run.py read_csv) returns exactly its whole rows, none torn: a row cut by the kill
  (the file not ending with its newline) is left out.

The reader is the HIL checkers' package, which loads the build's fault bits: HIL_FAULT_BITS names
BUILD_DIR/tests/hil/fault_bits.json, as for tests/hil/hil_check.py. Exit status 0 when every repeat
passed, 1 otherwise. ctest (event_log.crash) runs 20 repeats; the long
form is the same command with --repeats 100.
"""
import argparse
import os
import random
import sqlite3
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil"))
from hilcheck.run import read_csv  # noqa: E402

KINDS = {"config", "settings", "start", "state", "fault", "reset", "dropped", "stop"}
COLUMNS = "seq, run, t_ns, kind, subject, detail, state, node, code, fig1, fig2, fig3"


def scenario_text(config_dir):
    # Deadman held from 0 s, released and pressed every 0.25 s up to 4 s: a state change each time after
    # arming (tracking <-> hold); the heartbeat of the first driver stops at 4.5 s (a latched fault and its
    # state change); the run ends at 5 s.
    script = ",\n  ".join(f"[{0.25 * k:.2f}, {1 if k % 2 == 0 else 0}, 0.0]" for k in range(17))
    base = os.path.join(os.path.abspath(config_dir), "feasible_eq29_1d.toml")
    return (f'include = "{base}"\n\n[sim]\nduration_s = 5\n\n[sim.joystick]\nscript = [\n  {script},\n]\n\n'
            f'[sim.faults]\nheartbeat_stop_after_s = 4.5\n')


def events(path):
    """The rows of an event log as the independent reader sees them, after its integrity check; None when
    the kill came before the schema's commit (an empty database)."""
    db = sqlite3.connect(path)
    try:
        check = db.execute("PRAGMA integrity_check").fetchall()
        if check != [("ok",)]:
            raise AssertionError(f"integrity_check: {check}")
        version = db.execute("PRAGMA user_version").fetchone()[0]
        tables = db.execute("SELECT count(*) FROM sqlite_master").fetchone()[0]
        if version == 0 and tables == 0:
            return None
        if version != 1:
            raise AssertionError(f"schema version {version}")
        return db.execute(f"SELECT {COLUMNS} FROM events ORDER BY seq").fetchall()
    finally:
        db.close()


class Run:
    def __init__(self, command, work, name, scenario):
        self.db = os.path.join(work, name + ".db")
        self.csv = os.path.join(work, name + ".csv")
        self.args = command + ["--scenario", scenario, "--quiet", "--log", self.csv, "--event-log", self.db]

    def start(self):
        return subprocess.Popen(self.args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--emulator", action="append", default=[])
    ap.add_argument("controller")
    ap.add_argument("config_dir")
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--seed", type=int, default=20261219)
    a = ap.parse_args()
    command = a.emulator + [a.controller]
    failures = []
    with tempfile.TemporaryDirectory(prefix="ema-crash-") as work:
        scenario = os.path.join(work, "toggling.toml")
        with open(scenario, "w") as f:
            f.write(scenario_text(a.config_dir))
        ref = Run(command, work, "reference", scenario)
        t0 = time.monotonic()
        p = ref.start()
        _, err = p.communicate()
        wall = time.monotonic() - t0
        # The heartbeat fault latches: faulted, exit status 5 (README.md, Running).
        if p.returncode != 5:
            print(f"FAIL reference run: exit status {p.returncode}, expected 5 (faulted): {err.decode()}")
            return 1
        ref_rows = events(ref.db)
        ref_csv = open(ref.csv, "rb").read()
        ref_csv_rows = read_csv(ref.csv)
        kinds = [r[3] for r in ref_rows]
        # config, settings, start; boot -> waiting -> idle -> tracking, 25 toggles, the fault, its state; stop.
        print(f"reference: {len(ref_rows)} events ({kinds.count('state')} state, {kinds.count('fault')} fault), "
              f"{len(ref_csv_rows)} CSV rows, {wall:.3f} s wall")
        if kinds[:3] != ["config", "settings", "start"] or kinds[-1] != "stop" or "fault" not in kinds:
            failures.append(f"reference: unexpected kinds {kinds}")
        rng = random.Random(a.seed)
        landed = {"before the log": 0, "empty log": 0, "mid-run": 0, "complete": 0}
        cut_rows = 0  # CSVs whose last row the kill cut
        for k in range(a.repeats):
            run = Run(command, work, f"killed{k}", scenario)
            delay = rng.uniform(0.0, wall * 1.05)
            p = run.start()
            time.sleep(delay)
            p.kill()
            p.wait()
            where = f"repeat {k} (killed after {delay * 1e3:.1f} ms)"
            try:
                rows = events(run.db) if os.path.exists(run.db) else None
            except (AssertionError, sqlite3.DatabaseError) as e:
                failures.append(f"{where}: event log: {e}")
                continue
            if rows is None:
                landed["before the log" if not os.path.exists(run.db) else "empty log"] += 1
            else:
                n = len(rows)
                landed["complete" if n == len(ref_rows) else "mid-run"] += 1
                if [r[0] for r in rows] != list(range(1, n + 1)):
                    failures.append(f"{where}: seq not 1..{n} without gaps")
                if any(b[2] < a_[2] for a_, b in zip(rows, rows[1:])):
                    failures.append(f"{where}: loop times decrease")
                if not {r[3] for r in rows} <= KINDS:
                    failures.append(f"{where}: unknown kinds {({r[3] for r in rows} - KINDS)}")
                if rows != ref_rows[:n]:
                    bad = next(i for i in range(n) if rows[i] != ref_rows[i]) if n <= len(ref_rows) else len(ref_rows)
                    failures.append(f"{where}: row {bad + 1} differs from the reference's")
                shown = subprocess.run(command + ["--events", run.db], capture_output=True, text=True)
                if shown.returncode != 0 or len(shown.stdout.splitlines()) != n + 1:
                    failures.append(f"{where}: --events exit {shown.returncode}, "
                                    f"{len(shown.stdout.splitlines())} lines for {n} rows: {shown.stderr}")
            if os.path.exists(run.csv):
                data = open(run.csv, "rb").read()
                if not ref_csv.startswith(data):
                    failures.append(f"{where}: the CSV is not a prefix of the reference's")
                whole = max(0, data.count(b"\n") - 1)  # rows that end with their newline, the header not counted
                cut_rows += 0 if data.endswith(b"\n") else 1
                got = read_csv(run.csv)
                if got != ref_csv_rows[:whole]:
                    failures.append(f"{where}: read_csv gave {len(got)} rows, expected the {whole} whole ones")
        print("kills: " + ", ".join(f"{v} {k}" for k, v in landed.items()) + f"; {cut_rows} CSVs ended in a cut row")
        # Not vacuous: some kills must land while events were being committed.
        if a.repeats >= 10 and landed["mid-run"] == 0:
            failures.append("no kill landed mid-run: the harness did not test what it claims")
    for f in failures:
        print("FAIL " + f)
    print(f"{a.repeats} kills: {'passed' if not failures else f'{len(failures)} failures'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
