#!/usr/bin/env bash
# The long form of the soak on the simulated HAL (docs/soak.md): 24 simulated hours of every feasible
# scenario (config/feasible_*.toml) in turn, with the seeded random schedule of every fault kind, built
# optimised (the release preset, as on the board). Prints the report, whose first line has the wall time;
# the exit status is ema-soak's (1: an invariant was violated, named in the report).
#
#   bash scripts/soak.sh [HOURS [SEED]]      default: 24 hours, seed 1
set -euo pipefail
cd "$(dirname "$0")/.."
hours=${1:-24}
seed=${2:-1}
cmake --preset release >/dev/null
cmake --build --preset release --target ema-soak -j"$(nproc)"
csv_dir=build/release/soak
mkdir -p "$csv_dir"
exec build/release/tools/soak/ema-soak --hours "$hours" --seed "$seed" --csv-dir "$csv_dir" config/feasible_*.toml
