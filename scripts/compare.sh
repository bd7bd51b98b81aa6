#!/usr/bin/env bash
# The estimator and control-law comparison in one command: builds ema-compare (release preset), runs the scenario matrix
# in virtual time (72 cells x 4 variants, 20 s each, on 2 worker threads), and writes
# docs/comparison.md (the table and the verdicts) and docs/comparison.png (the plot, from the CSV the tool
# writes to build/release/comparison.csv). Prints the headline cell and one verdict line per target.
#
# usage: scripts/compare.sh [--jobs N]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
if [[ "${1:-}" == "--jobs" ]]; then jobs="$2"; fi
cmake --preset release >/dev/null
cmake --build --preset release --target ema-compare -j"$jobs"
mkdir -p docs
csv=build/release/comparison.csv
./build/release/tools/compare/ema-compare --config-dir config --md docs/comparison.md --csv "$csv" --jobs "$jobs"
/usr/bin/python3 scripts/plot_compare.py "$csv" docs/comparison.png
