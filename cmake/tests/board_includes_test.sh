#!/usr/bin/env bash
# The board-include check on small trees: a clean board passes; a board header including sim_hal/, a
# board source including the bench, each fails naming the file and the include; the simulated wiring and
# a library's tests may include the simulation.
set -u
cmake=$1 script=$2
tree=$(mktemp -d)
trap 'rm -rf "$tree"' EXIT
fail=0
check() {  # NAME EXPECTED_STATUS(0|1) [TEXT that the output must contain]
	out=$("$cmake" -DROOT="$tree" -P "$script" 2>&1)
	rc=$?
	if { [ "$2" = 0 ] && [ $rc -ne 0 ]; } || { [ "$2" = 1 ] && [ $rc -eq 0 ]; }; then
		echo "FAIL $1: exit $rc"; echo "$out"; fail=1; return
	fi
	if [ -n "${3:-}" ] && ! grep -qF "$3" <<<"$out"; then
		echo "FAIL $1: output lacks '$3'"; echo "$out"; fail=1; return
	fi
	echo "ok   $1"
}
mkdir -p "$tree"/{control,hal,drivers/can,firmware/sim,firmware/tests}
echo '#include "control/types.hpp"' >"$tree/firmware/loop.hpp"
echo '#include "sim_hal/sim_plant.hpp"' >"$tree/firmware/sim/session.cpp"
echo '#include "sim_hal/sim_plant.hpp"' >"$tree/firmware/tests/test_x.cpp"
check "clean board, simulated wiring and tests may include sim_hal" 0
echo '#include "sim_hal/sim_plant.hpp"' >"$tree/firmware/loop.hpp"
check "board header including sim_hal/" 1 'firmware/loop.hpp: #include "sim_hal/sim_plant.hpp"'
echo '#include "control/types.hpp"' >"$tree/firmware/loop.hpp"
printf '#include <cstdio>\n  #  include "bench/driver_node.hpp"\n' >"$tree/drivers/can/x.cpp"
check "board source including the bench" 1 'drivers/can/x.cpp: #  include "bench/driver_node.hpp"'
exit $fail
