/*
 * xstate-pad: LD_PRELOAD helper that lets User-Mode Linux 6.1 run on hosts
 * with a large XSTATE area (AMX).
 *
 * UML kernels before the regset rework (6.1 included) save and restore the
 * FPU/vector state of guest processes through PTRACE_{GET,SET}REGSET
 * NT_X86_XSTATE with a buffer of fixed size (2696 bytes: up to AVX-512).  On
 * hosts with a larger XSTATE area (AMX: 11008 bytes) the host kernel rejects
 * the short SETREGSET with EFAULT and the guest's init dies with
 * "userspace - ptrace set fp regs failed, errno = 14".
 *
 * This ptrace() wrapper pads such short writes to the host size.  The extra
 * state (AMX tiles) stays in its initial state: guests cannot enable AMX
 * under UML.  With the padding the full AVX/AVX-512 state of every guest
 * thread is preserved.  It is a pass-through when the sizes already match.
 *
 * Build: cc -O2 -shared -fPIC -o xstate-pad.so xstate-pad.c -ldl
 * (vcan-run does this itself, or uses the CMake target vcan_run_xstate_pad).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <elf.h>
#include <stdarg.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/types.h>
#include <sys/uio.h>

typedef long (*ptrace_fn)(int, ...);

static ptrace_fn real_ptrace;
static size_t host_size; /* bytes of the host's XSTATE regset, 0 until probed */
static unsigned char full[1 << 16] __attribute__((aligned(64)));

__attribute__((constructor)) static void init(void)
{
	/* ISO C has no conversion from void * to a function pointer; POSIX
	 * guarantees the representation, so copy the bits. */
	void *sym = dlsym(RTLD_NEXT, "ptrace");
	memcpy(&real_ptrace, &sym, sizeof(real_ptrace));
}

long ptrace(enum __ptrace_request req, ...)
{
	va_list ap;
	va_start(ap, req);
	pid_t pid = va_arg(ap, pid_t);
	void *addr = va_arg(ap, void *);
	void *data = va_arg(ap, void *);
	va_end(ap);

	if (req == PTRACE_SETREGSET && (long)addr == NT_X86_XSTATE && data) {
		struct iovec *iov = data;
		if (!host_size) {
			struct iovec probe = { full, sizeof(full) };
			if (real_ptrace(PTRACE_GETREGSET, pid, addr, &probe) == 0)
				host_size = probe.iov_len;
		}
		if (host_size > iov->iov_len && host_size <= sizeof(full)) {
			struct iovec padded = { full, host_size };
			memset(full, 0, host_size);
			memcpy(full, iov->iov_base, iov->iov_len);
			return real_ptrace(req, pid, addr, &padded);
		}
	}
	return real_ptrace(req, pid, addr, data);
}
