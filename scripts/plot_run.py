#!/usr/bin/python3
"""Draws a run log (ema-controller --log) as the seed paper's Figure 4/5 panels in one PNG.

usage: /usr/bin/python3 scripts/plot_run.py RUN.csv OUT.png [--cap 0.01]

Panels: trajectory in the xy plane (or position over time for one axis), actual and desired position
over time, tracking error, and the applied gradients with the +/- cap lines. A log of the CAN HAL has no
plant truth (its y, e, v and vf columns are empty): the position and the error drawn are then the
controller's estimate, and say so.
"""
import argparse
import csv
import io
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    # A run killed inside a write leaves its last row cut (no newline after it): only whole rows are drawn.
    with open(path, newline="") as f:
        text = f.read()
    rows = list(csv.reader(io.StringIO(text[:text.rfind("\n") + 1], newline="")))
    if len(rows) < 2:
        sys.exit(f"plot_run: {path}: no data rows")
    header, data = rows[0], rows[1:]
    cols = {name: [float(r[i]) if r[i] != "" else math.nan for r in data] for i, name in enumerate(header)}
    return cols


def has_truth(c):
    return not all(math.isnan(v) for v in c["y0_m"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--cap", type=float, default=1e-2, help="gradient cap [T/m] drawn as lines")
    a = ap.parse_args()
    c = read(a.csv)
    axes = sum(1 for k in c if k.startswith("yd") and k.endswith("_m"))
    if axes == 0:
        sys.exit(f"plot_run: {a.csv}: no yd{{k}}_m columns: not an ema-controller log")
    t = c["t_s"]
    names = "xyz"
    truth = has_truth(c)
    actual = "actual" if truth else "estimate"
    # Without the plant's truth, the position is the one the law used and the error is the one it saw.
    y = lambda k: c[f"y{k}_m"] if truth else c[f"yhat{k}_m"]  # noqa: E731
    e = lambda k: c[f"e{k}_m"] if truth else [d - p for d, p in zip(c[f"yd{k}_m"], c[f"yhat{k}_m"])]  # noqa: E731
    mm = 1e3

    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    fig.suptitle(a.csv)
    p = ax[0][0]
    if axes >= 2:
        p.plot([v * mm for v in c["yd0_m"]], [v * mm for v in c["yd1_m"]], "k--", lw=1, label="desired")
        p.plot([v * mm for v in y(0)], [v * mm for v in y(1)], "b", lw=1, label=actual)
        p.set_xlabel("x [mm]")
        p.set_ylabel("y [mm]")
        p.set_title("trajectory in the xy plane")
        p.axis("equal")
    else:
        if truth:
            p.plot(t, [v * 1e3 for v in c["vf0_mps"]], "c", lw=1, label="blood flow")
        p.plot(t, [v * 1e3 for v in c["vfhat0_mps"]], "m", lw=1, label="flow estimate")
        p.set_xlabel("t [s]")
        p.set_ylabel("velocity [mm/s]")
        p.set_title("blood flow and its estimate")
    p.legend(loc="best")
    p.grid(True, alpha=0.3)

    p = ax[0][1]
    for k in range(axes):
        p.plot(t, [v * mm for v in c[f"yd{k}_m"]], "--", lw=1, label=f"desired {names[k]}")
        p.plot(t, [v * mm for v in y(k)], lw=1, label=f"{actual} {names[k]}")
    p.set_xlabel("t [s]")
    p.set_ylabel("position [mm]")
    p.set_title(f"{actual} and desired position")
    p.legend(loc="best")
    p.grid(True, alpha=0.3)

    p = ax[1][0]
    for k in range(axes):
        p.plot(t, [v * 1e6 for v in e(k)], lw=1, label=f"e{names[k]}")
    p.set_xlabel("t [s]")
    p.set_ylabel("tracking error [um]")
    p.set_title("tracking error y_d - y" if truth else "tracking error the controller saw, y_d - y_hat")
    p.legend(loc="best")
    p.grid(True, alpha=0.3)

    p = ax[1][1]
    for k in range(axes):
        p.plot(t, c[f"u{k}_tpm"], lw=1, label=f"u{names[k]} applied")
    p.axhline(a.cap, color="r", ls=":", lw=1, label=f"+/- cap {a.cap:g} T/m")
    p.axhline(-a.cap, color="r", ls=":", lw=1)
    p.set_xlabel("t [s]")
    p.set_ylabel("gradient [T/m]")
    p.set_title("magnetic field gradient")
    p.legend(loc="best")
    p.grid(True, alpha=0.3)

    fig.tight_layout()
    fig.savefig(a.png, dpi=110)


if __name__ == "__main__":
    main()
