# shellcheck shell=bash
# The User-Mode Linux path of vcan-run, sourced by it: run_uml COMMAND [ARGS...]
# boots a UML kernel on the host's root file system (hostfs) with guest-init as
# PID 1, which creates the interfaces and runs the command, then replays the
# command's output and exits with its status.  Uses the globals the options
# set in vcan-run (ifaces, timeout_s, mem, verbose, keep, start_s, tool_dir)
# and xstate_helper from xstate.bash.

uml_pid=
watchdog_pid=
rd=

# Sets uml, uml_ver and mod_dir, or dies explaining what is missing.
uml_check_host() {
	local tool
	uml=${VCAN_RUN_UML:-}
	if [[ -z $uml ]]; then
		uml=$(command -v linux.uml 2>/dev/null) || uml=/usr/bin/linux.uml
	fi
	[[ -x $uml ]] || die "host kernel has no vcan and User-Mode Linux is not installed ($uml missing; Debian package user-mode-linux)"
	for tool in ip insmod mount timeout env; do
		command -v "$tool" >/dev/null 2>&1 ||
			PATH=$PATH:/usr/sbin:/sbin command -v "$tool" >/dev/null 2>&1 ||
			die "'$tool' is needed inside UML and was not found on the host (packages: iproute2, kmod, mount, coreutils)"
	done
	uml_ver=$("$uml" --version 2>/dev/null | head -n1)
	[[ -n $uml_ver ]] || die "cannot get the kernel version of $uml"
	local mod_root=${VCAN_RUN_UML_MODULES:-/usr/lib/uml/modules}
	mod_dir=$mod_root/$uml_ver/kernel
	[[ -d $mod_dir ]] || die "UML modules for $uml_ver not found in $mod_root"
}

# UML makes itself a session leader (its process group id is its pid) and
# does not take its ptrace-stopped helper processes down when it is killed;
# stopped processes ignore SIGTERM.  So a UML that has to be stopped is
# stopped by SIGKILL to its whole process group.
kill_uml() {
	if [[ -n $uml_pid ]]; then
		kill -KILL -- "-$uml_pid" 2>/dev/null
		kill -KILL "$uml_pid" 2>/dev/null
	fi
}
# shellcheck disable=SC2317  # invoked from traps
cleanup() {
	kill_uml
	[[ -n $uml_pid ]] && wait "$uml_pid" 2>/dev/null
	[[ -n $watchdog_pid ]] && kill "$watchdog_pid" 2>/dev/null && wait "$watchdog_pid" 2>/dev/null
	uml_pid=
	watchdog_pid=
	[[ -n $rd ]] || return 0
	if [[ $keep == 1 ]]; then
		log "run directory kept: $rd"
	else
		rm -rf -- "$rd"
	fi
}
# shellcheck disable=SC2317  # invoked from traps
on_signal() {
	log "interrupted by SIG$1, stopping UML"
	trap - EXIT
	cleanup
	exit $((128 + $2))
}

# Per-run directory rd.  It must be visible at the same path inside UML, so it
# may not live under a path the guest mounts over (/dev, /proc, /sys).
make_run_dir() {
	local base=${TMPDIR:-/tmp}
	case $base in /dev|/dev/*|/proc|/proc/*|/sys|/sys/*) base=/tmp ;; esac
	[[ -d $base && -w $base ]] || base=/tmp
	rd=$(mktemp -d "$base/vcan-run.XXXXXXXX") || die "cannot create a run directory in $base"
	trap cleanup EXIT
	trap 'on_signal INT 2' INT
	trap 'on_signal TERM 15' TERM
	trap 'on_signal HUP 1' HUP
	rd=$(cd "$rd" && pwd -P) || die "cannot resolve the run directory"
}

# UML backs its physical memory with an unlinked file in $TMPDIR, else in
# /dev/shm.  That directory needs room for the guest memory and must allow
# PROT_EXEC mappings (no noexec); Docker's 64 MiB /dev/shm is too small.
mem_kib() {
	local n=${1%[KkMmGg]} u=${1##*[0-9]}
	case $u in K|k) echo "$n" ;; M|m) echo $((n * 1024)) ;; G|g) echo $((n * 1024 * 1024)) ;; *) echo $((n / 1024)) ;; esac
}
dir_ok_for_mem() {
	[[ -d $1 && -w $1 ]] || return 1
	local opts avail
	opts=$(findmnt -no OPTIONS --target "$1" 2>/dev/null) || opts=
	[[ ,$opts, == *,noexec,* ]] && return 1
	avail=$(df -Pk "$1" 2>/dev/null | awk 'NR==2 {print $4}')
	[[ -n $avail && $avail -gt $(($(mem_kib "$mem") + 65536)) ]]
}

# The files guest-init reads: config, argv, env, and itself as init.
write_guest_files() {
	local cwd
	cwd=$(pwd -P) || die "cannot determine the working directory"
	case $cwd in /dev|/dev/*|/proc|/proc/*|/sys|/sys/*)
		die "working directory $cwd is not visible inside UML" ;;
	esac
	printf '%s\0' "$@" >"$rd/argv"
	env -0 | grep -zv '^_=' >"$rd/env"
	{
		printf 'RD=%q\n' "$rd"
		printf 'CWD=%q\n' "$cwd"
		printf 'MOD_DIR=%q\n' "$mod_dir"
		printf 'DEADLINE=%q\n' "$(($(date +%s) + timeout_s))"
		printf 'UMASK=%q\n' "$(umask)"
		printf 'IFACES=(%s)\n' "$(printf '%q ' "${ifaces[@]}")"
		printf 'LIMITS=(%s)\n' "$(printf '%q ' \
			"-n $(ulimit -S -n)" "-s $(ulimit -S -s)" "-c $(ulimit -S -c)" "-l $(ulimit -S -l)")"
	} >"$rd/config" || die "cannot write $rd/config"
	if ! cp -- "$tool_dir/guest-init" "$rd/init" || ! chmod +x "$rd/init"; then
		die "cannot copy $tool_dir/guest-init to $rd/init"
	fi
}

show_diagnostics() {
	if [[ -s $rd/guest.log ]]; then
		log "guest log:"
		sed 's/^/  | /' "$rd/guest.log" >&2
	fi
	log "last UML console lines:"
	grep -v '^ *\[<' "$rd/console.log" | tail -n 25 | sed 's/^/  | /' >&2
}
replay() {
	[[ -f $rd/stdout ]] && cat -- "$rd/stdout"
	[[ -f $rd/stderr ]] && cat -- "$rd/stderr" >&2
}

run_uml() {
	uml_check_host
	make_run_dir
	local uml_env=() d uml_tmp=$rd
	xstate_helper  # sets xstate_so
	[[ -n $xstate_so ]] && uml_env+=("LD_PRELOAD=$xstate_so")
	for d in /dev/shm "$rd"; do
		if dir_ok_for_mem "$d"; then uml_tmp=$d; break; fi
	done
	uml_env+=("TMPDIR=$uml_tmp")
	write_guest_files "$@"

	mkdir -p "$rd/uml"
	local umid="vcan-run-$$-${rd##*.}"
	umid=${umid:0:60}
	log "vcan: User-Mode Linux $uml_ver ($uml; host kernel $(uname -r) has no vcan), interfaces ${ifaces[*]}"
	[[ $verbose == 1 ]] && log "XSTATE helper: ${xstate_so:-none}"
	(
		ulimit -c 0
		exec env "${uml_env[@]}" "$uml" \
			mem="$mem" rootfstype=hostfs rootflags=/ rw init="$rd/init" \
			con=null con0=fd:0,fd:1 umid="$umid" uml_dir="$rd/uml"
	) </dev/null >"$rd/console.log" 2>&1 &
	uml_pid=$!
	sleep "$timeout_s" >/dev/null 2>&1 &
	watchdog_pid=$!

	local uml_rc=0 uml_timed_out=0 finished=
	wait -n -p finished "$uml_pid" "$watchdog_pid" 2>/dev/null || uml_rc=$?
	if [[ $finished == "$watchdog_pid" ]]; then
		# Overall timeout: the command inside had its own, shorter limit, so
		# this means boot, shutdown or the guest kernel hung.
		watchdog_pid=
		uml_timed_out=1
		kill_uml
		uml_rc=0
		wait "$uml_pid" 2>/dev/null || uml_rc=$?
	else
		kill "$watchdog_pid" 2>/dev/null
		wait "$watchdog_pid" 2>/dev/null
		watchdog_pid=
		# Helper processes left behind by a crashed UML.
		kill_uml
	fi
	uml_pid=
	local elapsed=$((SECONDS - start_s)) rc

	if [[ $verbose == 1 ]]; then
		log "UML console:"
		sed 's/^/  | /' "$rd/console.log" >&2
		[[ -s $rd/guest.log ]] && { log "guest log:"; sed 's/^/  | /' "$rd/guest.log" >&2; }
	fi
	if [[ -f $rd/setup-error ]]; then
		replay
		log "error: UML guest setup failed: $(cat "$rd/setup-error")"
		[[ $verbose == 1 ]] || show_diagnostics
		exit 125
	fi
	if [[ -f $rd/status ]]; then
		replay
		rc=$(<"$rd/status")
		[[ $rc =~ ^[0-9]+$ ]] || { log "error: malformed status file"; exit 125; }
		if [[ -f $rd/timed-out ]]; then
			log "error: command timed out after ${timeout_s} s (UML run took ${elapsed} s)"
		elif [[ $verbose == 1 ]]; then
			log "command exited with status $rc (UML run took ${elapsed} s)"
		fi
		exit "$rc"
	fi
	replay
	if [[ $uml_timed_out == 1 ]]; then
		log "error: timed out after ${timeout_s} s: UML was killed before the command reported its exit status"
		[[ $verbose == 1 ]] || show_diagnostics
		exit 124
	fi
	log "error: UML exited (status $uml_rc) without reporting the command's exit status (kernel crash or early boot failure)"
	[[ $verbose == 1 ]] || show_diagnostics
	exit 125
}
