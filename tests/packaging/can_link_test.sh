#!/usr/bin/env bash
# ema-can-link and ema-can-link-up on the board's configuration as the package installs it: the printer's
# settings are the configuration's, the bring-up's `ip` commands carry them, and a refused configuration
# stops the bring-up with the reader's message and status 3.
#
#   bash tests/packaging/can_link_test.sh ROOT EMA_CAN_LINK
set -u -o pipefail
root=${1:?source root}
printer=${2:?ema-can-link}
work=$(mktemp -d)
trap 'rm -rf -- "$work"' EXIT
failures=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; failures=$((failures + 1)); fi; }

# /etc/ema-controller as packaged: the board's file next to the bench files it includes.
cp "$root"/config/*.toml "$root/packaging/config/controller.toml" "$work/"
out=$("$printer" "$work/controller.toml")
rc=$?
check "ema-can-link exits 0" '[[ $rc -eq 0 ]]'
# controller.toml: interface can0, bitrate_bps = 1e6, classic CAN, 2 coils on
# 2 nodes: 1 setpoint frame + SYNC + heartbeat + 2 NMT = 5 frames a cycle, 10 cycles = 50.
check "interface and bit rate from the configuration" '[[ $out == *$'"'"'interface=can0\nbitrate=1000000\nfd=off\n'"'"'* ]]'
check "txqueuelen of 10 busiest cycles" '[[ $out == *txqueuelen=50* ]]'

cmds=$(EMA_CAN_LINK=$printer sh "$root/packaging/can-link/ema-can-link-up" "$work/controller.toml" --dry-run)
check "bring-up sets the bit timing and restart-ms" \
	'grep -qx "ip link set dev can0 type can bitrate 1000000 fd off restart-ms [1-9][0-9]*" <<<"$cmds"'
check "bring-up sets txqueuelen, then up" \
	'[[ $(grep -c . <<<"$cmds") -eq 5 && $(sed -n 3p <<<"$cmds") == "ip link set dev can0 txqueuelen 50" && $(sed -n 4p <<<"$cmds") == "ip link set dev can0 up" ]]'

# CAN FD from the configuration: the data bit rate and fd on.
printf 'include = "controller.toml"\n[can]\nfd = true\ndata_bitrate_bps = 2e6\n' >"$work/fd.toml"
cmds=$(EMA_CAN_LINK=$printer sh "$root/packaging/can-link/ema-can-link-up" "$work/fd.toml" --dry-run)
check "CAN FD: dbitrate and fd on" 'grep -q "type can bitrate 1000000 dbitrate 2000000 fd on restart-ms" <<<"$cmds"'

# A bad value: the reader's message (file, line, key, value, range), status 3, no ip command.
printf 'include = "controller.toml"\n[can]\nbitrate_bps = 5\n' >"$work/bad.toml"
err=$(EMA_CAN_LINK=$printer sh "$root/packaging/can-link/ema-can-link-up" "$work/bad.toml" --dry-run 2>&1)
rc=$?
check "refused configuration: status 3" '[[ $rc -eq 3 ]]'
check "refused configuration: names the file and the key" '[[ $err == *bad.toml:3*can.bitrate_bps* && $err != *"ip link"* ]]'
exit $((failures > 0))
