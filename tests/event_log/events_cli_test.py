#!/usr/bin/python3
"""ema-controller --events FILE: a log prints as a table (exit 0, a line per row plus the header, each row's
kind and subject on its line); a missing file, a file that is not a database, a corrupt one and one of
another schema version are refused with the file's name and what is wrong (exit 1, README.md Running).

  events_cli_test.py CONTROLLER CONFIG_DIR
"""
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile


def main():
    controller, config_dir = sys.argv[1], sys.argv[2]
    failures = []

    def expect(name, args, status, *texts):
        p = subprocess.run([controller] + args, capture_output=True, text=True)
        out = p.stdout + p.stderr
        missing = [t for t in texts if t not in out]
        if p.returncode != status or missing:
            failures.append(f"{name}: exit {p.returncode} (expected {status}), missing {missing} in: {out.strip()}")
        else:
            print(f"ok {name}")
        return p.stdout

    with tempfile.TemporaryDirectory(prefix="ema-events-") as work:
        db = os.path.join(work, "run.db")
        scenario = os.path.join(config_dir, "feasible_eq29_1d.toml")
        with open(os.path.join(work, "short.toml"), "w") as f:
            f.write(f'include = "{os.path.abspath(scenario)}"\n[sim]\nduration_s = 1\n')
        # A tracked 1 s run (exit 0): config, settings, start, boot -> idle, idle -> tracking, stop.
        expect("a run writes its log", ["--scenario", os.path.join(work, "short.toml"), "--quiet", "--event-log", db],
               0, f"event log               {db}: 2 events written, 0 dropped (ring full)")
        out = expect("the log prints", ["--events", db], 0, "config", "settings", "start", "idle", "tracking", "stop")
        lines = out.splitlines()
        if len(lines) != 7 or "tracked" not in lines[-1] or "exit status 0" not in lines[-1]:
            failures.append(f"the table: {len(lines)} lines, expected a header and 6 rows ending with the stop: {out}")
        expect("a missing file", ["--events", os.path.join(work, "none.db")], 1,
               os.path.join(work, "none.db"), "No such file or directory")
        text = os.path.join(work, "run.csv")
        with open(text, "w") as f:
            f.write("t_s,y0_m\n0.0,0.0\n")
        expect("a file that is not a database", ["--events", text], 1, text, "not a readable SQLite database")
        other = os.path.join(work, "other.db")
        shutil.copy(db, other)
        c = sqlite3.connect(other)
        c.execute("PRAGMA user_version = 2")
        c.commit()
        c.close()
        expect("another schema version", ["--events", other], 1, other, "schema version 2",
               "reads and writes version 1 only")
        # Corrupt: the events table's page (page 2, after the header page; 4096-byte pages) overwritten.
        corrupt = os.path.join(work, "corrupt.db")
        c = sqlite3.connect(db)
        c.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        page = c.execute("PRAGMA page_size").fetchone()[0]
        c.close()
        shutil.copy(db, corrupt)
        with open(corrupt, "r+b") as f:
            f.seek(page)
            f.write(b"\xa5" * page)
        expect("a corrupt file", ["--events", corrupt], 1, corrupt, "malformed")
        # Writing into a file of another version is refused before the run starts (exit 1).
        expect("a run into another version", ["--scenario", os.path.join(work, "short.toml"), "--quiet",
                                              "--event-log", other], 1, other, "schema version 2")
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
