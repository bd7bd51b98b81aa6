#!/usr/bin/env bash
# Quick start (1): installs what is missing, builds, runs the feasible 2-axis scenario on the simulated HAL
# and draws its plot. Output: out/demo.csv, out/demo.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target ema-controller -j"$(nproc)"
mkdir -p out
scenario="${1:-config/feasible_eq29_2d.toml}"
status=0
./build/release/firmware/ema-controller --scenario "$scenario" --log out/demo.csv || status=$?
# 1-3: the run did not happen (README.md, Running); 4-8 are verdicts of a run that did: plot it anyway and
# exit with the verdict's status.
if [ "$status" -ne 0 ] && [ "$status" -lt 4 ]; then exit "$status"; fi
/usr/bin/python3 scripts/plot_run.py out/demo.csv out/demo.png
echo "plot: out/demo.png"
exit "$status"
