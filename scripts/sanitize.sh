#!/usr/bin/env bash
# The sanitizer runs, one command: the in-process suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (the asan preset: every test but those inside User-Mode Linux, where ASan cannot map its shadow memory,
# and the LD_PRELOAD pad, which cannot carry the ASan runtime), then the threaded parts under
# ThreadSanitizer (the tsan preset: the lock-free ring, the fixed-rate runner, the logger thread and the
# CSV it writes, the event log's writer thread, the reopening joystick, the service notifier). Installs
# what is missing first.
#
#   bash scripts/sanitize.sh [asan|tsan]...      default: both
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
presets=("$@")
[ ${#presets[@]} -eq 0 ] && presets=(asan tsan)
for p in "${presets[@]}"; do
  case $p in
    asan|tsan) ;;
    *) echo "sanitize.sh: unknown preset '$p' (asan or tsan)" >&2; exit 2 ;;
  esac
  start=$SECONDS
  cmake --preset "$p" >/dev/null
  cmake --build --preset "$p" -j"$(nproc)"
  ctest --preset "$p"
  echo "sanitize.sh: $p passed in $((SECONDS - start)) s"
done
