#!/usr/bin/env bash
# Host-in-the-loop smoke test: a SocketCAN vcan0 interface is available through
# scripts/vcan-run, can-utils (candump/cansend) exchange frames on it, and a
# python-can socket (system interpreter /usr/bin/python3) sends and receives.
#
#   bash tests/hil/vcan_smoke_test.sh
#
# Re-runs itself through scripts/vcan-run; the checks run in the vcan
# environment (native or User-Mode Linux).  Exit status 0 when all checks pass.

set -u -o pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)

if [[ ${1:-} != --inside ]]; then
	exec "$root/scripts/vcan-run" --interfaces vcan0 --timeout "${VCAN_SMOKE_TIMEOUT:-180}" \
		-- bash "$here/vcan_smoke_test.sh" --inside
fi

failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

work=$(mktemp -d "${TMPDIR:-/tmp}/vcan-smoke.XXXXXX") || { echo "FAIL: mktemp" >&2; exit 1; }
dump_pid=
cleanup() {
	[[ -n $dump_pid ]] && kill "$dump_pid" 2>/dev/null
	rm -rf -- "$work"
}
trap cleanup EXIT

# 1. Interface present and up.
if ip -d link show dev vcan0 2>/dev/null | grep -q 'vcan'; then
	if ip link show dev vcan0 | grep -q '<[^>]*\bUP\b'; then
		pass "vcan0 exists and is up"
	else
		fail "vcan0 exists but is not up"
	fi
else
	fail "vcan0 is missing or not a vcan interface"
	exit 1
fi

# 2. candump captures a frame sent with cansend.  candump needs a moment to
# bind, so the frame is re-sent until candump has seen one (it exits after the
# first matching frame; the filter ignores other traffic on a shared vcan0).
for tool in candump cansend; do
	command -v "$tool" >/dev/null 2>&1 || fail "$tool not found (package can-utils)"
done
if command -v candump >/dev/null 2>&1 && command -v cansend >/dev/null 2>&1; then
	candump -L -n 1 vcan0,123:7FF >"$work/dump" 2>"$work/dump.err" &
	dump_pid=$!
	sent=0
	for _ in $(seq 1 50); do
		kill -0 "$dump_pid" 2>/dev/null || break
		sleep 0.1
		if cansend vcan0 123#DEADBEEF 2>"$work/send.err"; then
			sent=$((sent + 1))
		fi
	done
	if kill -0 "$dump_pid" 2>/dev/null; then
		kill "$dump_pid" 2>/dev/null
	fi
	wait "$dump_pid" 2>/dev/null
	dump_pid=
	if [[ $sent -eq 0 ]]; then
		fail "cansend vcan0 123#DEADBEEF failed: $(cat "$work/send.err")"
	elif grep -Eq '^\([0-9]+\.[0-9]+\) vcan0 123#DEADBEEF$' "$work/dump"; then
		pass "candump -L captured: $(head -n1 "$work/dump")"
	else
		fail "candump did not capture 123#DEADBEEF (captured: '$(cat "$work/dump")'; candump stderr: '$(cat "$work/dump.err")')"
	fi
fi

# 3. python-can: one socket sends, another receives; the receiving socket
# also sees a frame from cansend.
py=/usr/bin/python3
if [[ ! -x $py ]]; then
	fail "$py not found"
elif ! "$py" -c 'import can' 2>"$work/py.err"; then
	fail "$py cannot import can (package python3-can): $(cat "$work/py.err")"
else
	if "$py" - >"$work/py.out" 2>&1 <<'PY'
import subprocess
import sys

import can

def check(cond, what):
    if not cond:
        print("python-can check failed: " + what)
        sys.exit(1)

with can.Bus(interface="socketcan", channel="vcan0") as tx, \
        can.Bus(interface="socketcan", channel="vcan0",
                can_filters=[{"can_id": 0x321, "can_mask": 0x7FF, "extended": False},
                             {"can_id": 0x322, "can_mask": 0x7FF, "extended": False}]) as rx:
    sent = can.Message(arbitration_id=0x321, data=[0xCA, 0xFE, 0x00, 0x01],
                       is_extended_id=False)
    tx.send(sent, timeout=1.0)
    got = rx.recv(timeout=5.0)
    check(got is not None, "no frame received within 5 s")
    check(got.arbitration_id == 0x321 and bytes(got.data) == bytes(sent.data),
          "received %r, expected %r" % (got, sent))
    print("python-can send/recv ok: %s" % got)

    subprocess.run(["cansend", "vcan0", "322#0102"], check=True)
    got = rx.recv(timeout=5.0)
    check(got is not None, "frame from cansend not received within 5 s")
    check(got.arbitration_id == 0x322 and bytes(got.data) == b"\x01\x02",
          "received %r from cansend, expected 322#0102" % got)
    print("python-can received cansend frame: %s" % got)
PY
	then
		pass "$(tr '\n' ';' <"$work/py.out")"
	else
		fail "python-can on vcan0: $(cat "$work/py.out")"
	fi
fi

if [[ $failures -ne 0 ]]; then
	echo "vcan smoke test: $failures check(s) failed" >&2
	exit 1
fi
echo "vcan smoke test: all checks passed"
