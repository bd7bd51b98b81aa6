"""What a check found: ok, failed, or not judged because a stall of this host broke a precondition; and the
run's exit status from them."""
import sys

failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL:", msg)


def ok(msg):
    print("ok:", msg)


# A run that a stall of this host made impossible to judge (a precondition that scheduling alone broke,
# shown from the run's own logs) is not judged at all: exit INCONCLUSIVE, and hil_test.sh runs the case
# again (a few times, then it fails). Its other results are printed but may be the stall's consequences.
INCONCLUSIVE = 77
inconclusive_reasons = []


def inconclusive(msg):
    inconclusive_reasons.append(msg)
    print("INCONCLUSIVE (host stall):", msg)


def done():
    if inconclusive_reasons:
        print(f"run not judged: {len(inconclusive_reasons)} precondition(s) broken by a stall of this host "
              f"({len(failures)} check(s) failed with them)")
        sys.exit(INCONCLUSIVE)
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")
    sys.exit(0)
