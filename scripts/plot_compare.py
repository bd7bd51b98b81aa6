#!/usr/bin/python3
"""Draws the comparison matrix (ema-compare --csv) as one PNG: RMS tracking error per cell and variant.

usage: /usr/bin/python3 scripts/plot_compare.py COMPARISON.csv OUT.png

One panel per axis count (1D, 2D); along x the 36 cells of that panel grouped by flow, then tracker rate,
latency and noise; along y the RMS error on a log scale, one marker per variant; a faulted run is drawn
hollow. The 25 um line is target 1's bound.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

VARIANTS = [
    ("truth", "GLC, truth (flow known)", "o", "tab:green"),
    ("ekf", "GLC, EKF with flow estimation", "s", "tab:blue"),
    ("ekf-zero", "GLC, EKF, flow assumed zero", "^", "tab:orange"),
    ("pid", "PID baseline (EKF velocity)", "D", "tab:red"),
]
FLOWS = ["eq29", "eq30", "constant"]


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_compare: {path}: no data rows")
    return rows


def cell_key(r):
    return (FLOWS.index(r["flow"]), float(r["tracker_rate_hz"]), float(r["latency_ms"]), float(r["sigma_um"]))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[2])
    rows = read(sys.argv[1])
    fig, axes = plt.subplots(2, 1, figsize=(15, 9), sharey=True)
    for ax, n_axes in zip(axes, ("1", "2")):
        mine = [r for r in rows if r["axes"] == n_axes]
        cells = sorted({cell_key(r) for r in mine})
        index = {c: i for i, c in enumerate(cells)}
        for k, (name, label, marker, color) in enumerate(VARIANTS):
            xs, ys, hollow_x, hollow_y = [], [], [], []
            for r in mine:
                if r["variant"] != name:
                    continue
                x = index[cell_key(r)] + (k - 1.5) * 0.15
                (hollow_x if int(r["fault_flags"]) else xs).append(x)
                (hollow_y if int(r["fault_flags"]) else ys).append(float(r["rms_um"]))
            ax.scatter(xs, ys, marker=marker, color=color, label=label, s=28)
            if hollow_x:
                ax.scatter(hollow_x, hollow_y, marker=marker, facecolors="none", edgecolors=color, s=28,
                           label=label + " (faulted)")
        ax.axhline(25.0, color="grey", linestyle="--", linewidth=1)
        ax.text(len(cells) - 0.5, 27.0, "25 um", color="grey", ha="right", fontsize=8)
        for b in range(1, len(FLOWS)):
            ax.axvline(b * len(cells) / len(FLOWS) - 0.5, color="black", linewidth=0.8)
        ax.set_xticks(range(len(cells)))
        ax.set_xticklabels([f"{FLOWS[f]} {rate:.0f}Hz {lat:.0f}ms {sig:.0f}um" for f, rate, lat, sig in cells],
                           rotation=90, fontsize=7)
        ax.set_yscale("log")
        ax.set_ylabel("RMS tracking error [um]")
        ax.set_title(f"{n_axes}D, joystick reference, flow v0 = 3 mm/s")
        ax.grid(True, axis="y", which="both", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="upper center", ncol=len(handles))
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(sys.argv[2], dpi=110)
    print(f"plot: {sys.argv[2]}")


if __name__ == "__main__":
    main()
