#!/usr/bin/env bash
# Tests of vcan-run, one case per ctest (tools.vcan_run.CASE):
#
#   bash tools/vcan-run/tests/vcan_run_test.sh CASE [XSTATE_HELPER_SO]
#
# The uml_* cases boot a real User-Mode Linux (--mode uml, about 4 s each on an
# idle machine) with the given prebuilt helper; uml_exit_status goes through
# scripts/vcan-run and builds the helper from source into an empty cache.
# Exit status 0: pass; 1: a check failed; 77: skipped (no UML, or a host that
# has native vcan for the native-refusal case).

# shellcheck disable=SC2015  # "check && pass || fail": pass always succeeds
set -u -o pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
tool=$here/../vcan-run
entry=$here/../../../scripts/vcan-run
case=${1:?usage: vcan_run_test.sh CASE [XSTATE_HELPER_SO]}
helper=${2:-}

# Only what a case sets itself.
while IFS='=' read -r name _; do unset "$name"; done < <(env | grep '^VCAN_RUN_')
if [[ -n $helper ]]; then
	VCAN_RUN_XSTATE_HELPER=$(readlink -f -- "$helper")  # absolute: cases change directory
	export VCAN_RUN_XSTATE_HELPER
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/vcan-run-test.XXXXXX") || exit 1
trap 'rm -rf -- "$work"' EXIT

failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

# run PROGRAM ARGS...: runs it with stdin from /dev/null; sets rc, out, err.
run() {
	"$@" </dev/null >"$work/out" 2>"$work/err"
	rc=$?
	out=$(<"$work/out")
	err=$(<"$work/err")
	echo "ran: ${*@Q} -> status $rc"
}
expect_rc() { if [[ $rc == "$1" ]]; then pass "status $1"; else fail "status $rc, expected $1; stderr: $err"; fi; }
expect_err() {
	if grep -qF -- "$1" <<<"$err"; then pass "stderr has: $1"; else fail "stderr lacks '$1'; stderr: $err"; fi
}
# An option error: status 125, the message, and no UML started.
expect_usage_error() {
	expect_rc 125
	expect_err "$1"
	if grep -q '^vcan-run: vcan: ' <<<"$err"; then fail "UML was started for an option error"; fi
}
need_uml() {
	command -v linux.uml >/dev/null 2>&1 || [[ -x /usr/bin/linux.uml ]] ||
		{ echo "skip: User-Mode Linux is not installed"; exit 77; }
}

case $case in
help)
	run "$tool" --help
	expect_rc 0
	grep -q '^usage: vcan-run' <<<"$out" && pass "usage on stdout" || fail "no usage on stdout: $out"
	;;
bad_mode)
	run "$tool" --mode bogus -- true
	expect_usage_error "--mode must be auto, native or uml, got 'bogus'"
	VCAN_RUN_MODE=nativ run "$tool" -- true
	expect_usage_error "got 'nativ'"
	;;
no_command)
	run "$tool" --interfaces vcan0
	expect_usage_error "no command given"
	run "$tool" --interfaces vcan0 --
	expect_usage_error "no command given"
	run "$tool" --interfaces
	expect_usage_error "option --interfaces needs a value"
	run "$tool" --timeout 5 --frobnicate -- true
	expect_usage_error "unknown option: --frobnicate"
	;;
bad_interface)
	run "$tool" --interfaces vcan0,bad/name -- true
	expect_usage_error "invalid interface name 'bad/name'"
	run "$tool" --interfaces=vcan0123456789ab -- true
	expect_usage_error "invalid interface name 'vcan0123456789ab'"
	run "$tool" --interfaces vcan0,,vcan1 -- true
	expect_usage_error "invalid interface name ''"
	run "$tool" --interfaces '' -- true
	expect_usage_error "--interfaces is empty"
	;;
bad_values)
	run "$tool" --timeout 0 -- true
	expect_usage_error "--timeout must be a positive number of seconds, got '0'"
	VCAN_RUN_TIMEOUT=10s run "$tool" -- true
	expect_usage_error "got '10s'"
	run "$tool" --mem 256MB -- true
	expect_usage_error "--mem must look like 256M, got '256MB'"
	;;
host_failure)
	# Environment failures found on the host before any boot: 125, naming the culprit.
	VCAN_RUN_UML=$work/no-such-uml run "$tool" --mode uml -- true
	expect_rc 125
	expect_err "$work/no-such-uml missing"
	need_uml
	VCAN_RUN_XSTATE=always run "$tool" --mode uml -- true
	expect_rc 125
	expect_err "VCAN_RUN_XSTATE must be auto, pad or none, got 'always'"
	VCAN_RUN_XSTATE_HELPER=$work/none.so run "$tool" --mode uml -- true
	expect_rc 125
	expect_err "VCAN_RUN_XSTATE_HELPER names no readable file: '$work/none.so'"
	VCAN_RUN_UML_MODULES=$work/modules run "$tool" --mode uml -- true
	expect_rc 125
	expect_err "not found in $work/modules"
	;;
native_refused)
	if [[ -d /sys/module/vcan ]] || modprobe -n -q vcan 2>/dev/null; then
		echo "skip: this host kernel has vcan"
		exit 77
	fi
	run "$tool" --mode native -- true
	expect_rc 125
	expect_err "the host kernel cannot provide vcan here"
	;;
uml_timeout)
	need_uml
	start=$SECONDS
	run "$tool" --mode uml --timeout 6 -- sleep 60
	expect_rc 124
	expect_err "timed out after 6 s"
	((SECONDS - start < 30)) && pass "stopped after $((SECONDS - start)) s" ||
		fail "took $((SECONDS - start)) s for a 6 s timeout"
	;;
uml_guest_failure)
	# A module tree for the right kernel version without the CAN modules: the
	# guest's setup fails, which is an environment failure (125), explained.
	need_uml
	uml=$(command -v linux.uml || echo /usr/bin/linux.uml)
	ver=$("$uml" --version | head -n1)
	mkdir -p "$work/modules/$ver/kernel"
	VCAN_RUN_UML_MODULES=$work/modules run "$tool" --mode uml -- touch "$work/ran"
	expect_rc 125
	expect_err "UML guest setup failed: module net/can/can not found under $work/modules/$ver/kernel"
	[[ ! -e $work/ran ]] && pass "command not run" || fail "command ran despite the setup failure"
	;;
uml_interfaces)
	need_uml
	# shellcheck disable=SC2016  # expanded inside the guest
	run "$tool" --mode uml --interfaces vcan0,can_b.1 -- sh -c '
		for i in vcan0 can_b.1; do ip -d -o link show dev "$i" || exit 10; done
		ip link show dev vcan1 >/dev/null 2>&1 && exit 11
		exit 0'
	expect_rc 0
	for i in vcan0 can_b.1; do
		line=$(grep -F ": $i: " <<<"$out")
		if [[ $line == *'<NOARP,UP,LOWER_UP>'* && $line == *' vcan '* && $line == *'qlen 1000'* ]]; then
			pass "$i is a vcan, up, qlen 1000"
		else
			fail "$i not up as a vcan: ${line:-missing}"
		fi
	done
	;;
uml_stdio_cwd)
	need_uml
	dir="$work/a dir"
	mkdir -p "$dir"
	cd "$dir" || exit 1
	# shellcheck disable=SC2016  # expanded inside the guest
	VCAN_T_VAR='x y' run "$tool" --mode uml -- bash -c '
		pwd -P
		echo "var=$VCAN_T_VAR umask=$(umask)"
		printf "<%s>" "$@"; echo
		echo "to stderr" >&2
		echo made >created
		exit 3' _ 'one two' '' three
	expect_rc 3
	expected=$(printf '%s\n' "$dir" "var=x y umask=$(umask)" "<one two><><three>")
	[[ $out == "$expected" ]] && pass "stdout: cwd, environment, umask, argv" ||
		fail "stdout was:"$'\n'"$out"$'\n'"expected:"$'\n'"$expected"
	expect_err "to stderr"
	grep -v '^vcan-run: ' <<<"$err" | grep -qx 'to stderr' && pass "stderr line intact" ||
		fail "stderr: $err"
	[[ $(cat "$dir/created" 2>/dev/null) == made ]] && pass "file written in the working directory" ||
		fail "no file written in $dir"
	;;
uml_exit_status)
	# The command's own status, through scripts/vcan-run as the other tests
	# call it: no prebuilt helper, so it is built from xstate-pad.c into the
	# (empty) cache, and used.
	need_uml
	unset VCAN_RUN_XSTATE_HELPER
	export VCAN_RUN_CACHE=$work/cache
	run "$entry" --verbose --mode uml -- sh -c 'exit 7'
	expect_rc 7
	expect_err "command exited with status 7"
	so=$(compgen -G "$work/cache/xstate-pad-*.so")
	[[ -n $so && -s $so ]] && pass "helper built into the cache: ${so##*/}" || fail "no helper in $work/cache"
	expect_err "XSTATE helper: $work/cache/xstate-pad-"
	;;
*)
	echo "unknown case '$case'" >&2
	exit 2
	;;
esac

((failures == 0)) || { echo "$failures check(s) failed" >&2; exit 1; }
echo "all checks passed"
