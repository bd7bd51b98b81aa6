# shellcheck shell=bash
# The XSTATE helper for UML (xstate-pad.c explains why it exists), sourced by
# uml.bash.  xstate_helper sets xstate_so to the shared object to preload into
# the UML process, or to nothing when none is needed; it dies when the helper
# is needed and cannot be had.  Uses rd, verbose, uml_ver and tool_dir.

xstate_so=

# Builds xstate-pad.c with the first host C compiler that works into the
# cache directory (else the run directory) and sets xstate_so.  The file name
# carries a hash of the source and the compiler, so an edit or another
# compiler builds afresh; the rename makes parallel first runs safe.
xstate_build() {
	local src=$tool_dir/xstate-pad.c dir cc key out
	dir=${VCAN_RUN_CACHE:-${XDG_CACHE_HOME:-${HOME:-/nonexistent}/.cache}/vcan-run}
	if ! mkdir -p -- "$dir" 2>/dev/null || [[ ! -w $dir ]]; then
		dir=$rd
	fi
	[[ -r $src ]] || return 1
	for cc in ${VCAN_RUN_HOST_CC:-} cc gcc clang; do
		command -v "$cc" >/dev/null 2>&1 || continue
		key=$({ cat -- "$src" && command -v "$cc" && "$cc" -dumpmachine && "$cc" -dumpversion; } 2>/dev/null |
			sha256sum) || continue
		out=$dir/xstate-pad-${key:0:16}.so
		if [[ ! -f $out ]]; then
			if ! "$cc" -O2 -Wall -shared -fPIC -o "$out.$$.tmp" "$src" -ldl >>"$rd/cc.log" 2>&1 ||
				! mv -f -- "$out.$$.tmp" "$out"; then
				rm -f -- "$out.$$.tmp"
				continue
			fi
		fi
		xstate_so=$out
		return 0
	done
	return 1
}

xstate_helper() {
	local xstate=${VCAN_RUN_XSTATE:-auto} py size=
	case $xstate in auto|pad|none) ;; *) die "VCAN_RUN_XSTATE must be auto, pad or none, got '$xstate'" ;; esac
	[[ $(uname -m) == x86_64 ]] || xstate=none
	[[ $xstate == none ]] && return 0
	if [[ -n ${VCAN_RUN_XSTATE_HELPER:-} ]]; then
		[[ -f $VCAN_RUN_XSTATE_HELPER && -r $VCAN_RUN_XSTATE_HELPER ]] ||
			die "VCAN_RUN_XSTATE_HELPER names no readable file: '$VCAN_RUN_XSTATE_HELPER'"
		xstate_so=$(readlink -f -- "$VCAN_RUN_XSTATE_HELPER")
		return 0
	fi
	xstate_build && return 0
	[[ $verbose == 1 && -s $rd/cc.log ]] && { log "helper build log:"; sed 's/^/  | /' "$rd/cc.log" >&2; }
	# Running UML on its legacy FXSAVE path instead (NT_X86_XSTATE hidden
	# from it) is no alternative: vector state then leaks between guest
	# contexts and corrupts ordinary programs even with glibc's AVX code
	# disabled.  Refuse when the padding is needed.
	py=$(command -v /usr/bin/python3 python3 2>/dev/null | head -n1)
	[[ -n $py ]] && size=$("$py" "$tool_dir/xstate-size.py" 2>/dev/null)
	if [[ $xstate == pad || ! $size =~ ^[0-9]+$ || $size -gt 2696 ]]; then
		die "no usable host C compiler (cc, gcc, clang; see VCAN_RUN_HOST_CC) to build the" \
			"XSTATE helper that UML $uml_ver needs on this host (host XSTATE ${size:-unknown} bytes;" \
			"UML handles 2696)"
	fi
}
