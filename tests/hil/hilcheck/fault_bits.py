"""The supervisor's fault bits (TelemetryRecord::fault_flags, the CSV's faults column, the summary's
'faults latched'), with the names describe_faults() prints for them. The build writes the table from the
firmware's own definition (tests/hil/fault_bits_main.cpp, firmware/supervisor.hpp) into
BUILD_DIR/tests/hil/fault_bits.json; hil_test.sh names that file in the environment variable
HIL_FAULT_BITS. Nothing here is a copy of the header: a bit the checkers use that the firmware renames or
drops stops them with a message, not with a wrong verdict."""
import json
import os
import sys

ENV = "HIL_FAULT_BITS"

# The names of the bits the checkers use, as describe_faults() spells them.
HEARTBEAT_NAME = "driver-heartbeat"
BUS_NAME = "bus"
ESTIMATOR_NAME = "estimator"
DRIVER_EMERGENCY_NAME = "driver-emergency"
POSITION_STALE_NAME = "position-stale"
POSITION_NON_FINITE_NAME = "position-non-finite"
POSITION_OUTSIDE_NAME = "position-outside-workspace"
E2E_NAME = "e2e"
NOT_OPERATIONAL_NAME = "driver-not-operational"
USED = (HEARTBEAT_NAME, BUS_NAME, ESTIMATOR_NAME, DRIVER_EMERGENCY_NAME, POSITION_STALE_NAME,
        POSITION_NON_FINITE_NAME, POSITION_OUTSIDE_NAME, E2E_NAME, NOT_OPERATIONAL_NAME)


def load(path):
    """{name: bit} from the generated file."""
    with open(path) as f:
        return json.load(f)["fault_bits"]


def problems(table):
    """What keeps the checkers from using the table: a bit they use that has no name there, a value that is
    not exactly one bit, two names for one bit, or a name they look for in a summary (a substring match)
    that is part of another name."""
    found = []
    for name in USED:
        if name not in table:
            found.append(f"no bit named {name!r}")
    for name, bit in table.items():
        if not isinstance(bit, int) or bit <= 0 or bit & (bit - 1):
            found.append(f"{name!r}: {bit!r} is not one bit")
    by_bit = {}
    for name, bit in table.items():
        by_bit.setdefault(bit, []).append(name)
    found += [f"one bit {bit!r} for {names}" for bit, names in by_bit.items() if len(names) > 1]
    for name in USED:
        found += [f"{name!r} is part of {other!r}" for other in table if other != name and name in other]
    return found


def _table():
    path = os.environ.get(ENV)
    if not path:
        sys.exit(f"hil_check: {ENV} is not set: it names the fault bits the build wrote "
                 f"(BUILD_DIR/tests/hil/fault_bits.json, target ema_hil_fault_bits)")
    try:
        table = load(path)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"hil_check: cannot read the fault bits from {path} ({ENV}): {e!r}")
    bad = problems(table)
    if bad:
        sys.exit(f"hil_check: the fault bits in {path} do not fit the checkers: " + "; ".join(bad))
    return path, table


PATH, BITS = _table()
NAMES = {bit: name for name, bit in BITS.items()}
HEARTBEAT = BITS[HEARTBEAT_NAME]
BUS = BITS[BUS_NAME]
ESTIMATOR = BITS[ESTIMATOR_NAME]
DRIVER_EMERGENCY = BITS[DRIVER_EMERGENCY_NAME]
POSITION_STALE = BITS[POSITION_STALE_NAME]
POSITION_NON_FINITE = BITS[POSITION_NON_FINITE_NAME]
POSITION_OUTSIDE = BITS[POSITION_OUTSIDE_NAME]
E2E = BITS[E2E_NAME]
NOT_OPERATIONAL = BITS[NOT_OPERATIONAL_NAME]


def case_fault_bits():
    """hil_check.py fault_bits: the table as the checkers loaded it (ctest hil.fault_bits). Loading it has
    checked it already; this prints what they use."""
    print(f"fault bits from {PATH}:")
    for name in USED:
        print(f"  0x{BITS[name]:x} {name}")
    print(f"{len(USED)} of the firmware's {len(BITS)} named bits used by the checkers")
