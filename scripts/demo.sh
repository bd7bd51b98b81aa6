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
./build/release/firmware/ema-controller --scenario "$scenario" --log out/demo.csv
/usr/bin/python3 scripts/plot_run.py out/demo.csv out/demo.png
echo "plot: out/demo.png"
