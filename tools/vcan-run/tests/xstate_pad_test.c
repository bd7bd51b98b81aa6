/*
 * Test of xstate-pad.so, run with it in LD_PRELOAD (ctest does that):
 *
 *   LD_PRELOAD=path/to/xstate-pad.so xstate_pad_test
 *
 * A short PTRACE_SETREGSET NT_X86_XSTATE, as UML 6.1 issues on hosts whose
 * XSTATE area is larger than 2696 bytes, is refused by the host kernel
 * (EFAULT) when made by the raw system call, and succeeds through ptrace()
 * with the helper preloaded, with the bytes given landing in the tracee.
 * A full-size write passes through.  Exit status 0: pass, 1: fail, 77: skip
 * (not x86-64, or no XSAVE).
 */
#define _GNU_SOURCE
#include <elf.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <sys/wait.h>
#include <unistd.h>

enum {
	legacy_size = 512 + 64, /* FXSAVE area and XSAVE header */
	xmm0_offset = 160,
	xstate_bv_offset = 512,
};

static unsigned char buf[1 << 16] __attribute__((aligned(64)));
static unsigned char back[1 << 16] __attribute__((aligned(64)));
static int failures;

static void check(int ok, const char *what)
{
	printf("%s: %s\n", ok ? "ok" : "FAIL", what);
	if (!ok)
		failures++;
}

static size_t get_xstate(pid_t pid, unsigned char *into, size_t size)
{
	struct iovec iov = { into, size };
	if (ptrace(PTRACE_GETREGSET, pid, (void *)NT_X86_XSTATE, &iov) != 0)
		return 0;
	return iov.iov_len;
}

int main(void)
{
#ifndef __x86_64__
	puts("skip: not x86-64");
	return 77;
#else
	pid_t pid = fork();
	if (pid < 0) {
		perror("fork");
		return 1;
	}
	if (pid == 0) {
		ptrace(PTRACE_TRACEME, 0, NULL, NULL);
		raise(SIGSTOP);
		_exit(0);
	}
	int status;
	if (waitpid(pid, &status, 0) != pid || !WIFSTOPPED(status)) {
		fprintf(stderr, "tracee did not stop\n");
		return 1;
	}

	size_t host_size = get_xstate(pid, buf, sizeof(buf));
	printf("host XSTATE regset: %zu bytes\n", host_size);
	if (host_size <= legacy_size) {
		puts("skip: no extended XSTATE on this host");
		kill(pid, SIGKILL);
		waitpid(pid, &status, 0);
		return 77;
	}

	/* A recognisable XMM0, marked live in the header's XSTATE_BV. */
	for (int i = 0; i < 16; i++)
		buf[xmm0_offset + i] = (unsigned char)(0xa0 + i);
	buf[xstate_bv_offset] |= 0x2;

	struct iovec shortened = { buf, legacy_size };
	errno = 0;
	long raw = syscall(SYS_ptrace, PTRACE_SETREGSET, pid, (void *)NT_X86_XSTATE, &shortened);
	check(raw == -1 && errno == EFAULT, "host kernel refuses a short SETREGSET (EFAULT)");

	shortened.iov_len = legacy_size;
	check(ptrace(PTRACE_SETREGSET, pid, (void *)NT_X86_XSTATE, &shortened) == 0,
	      "short SETREGSET through the helper succeeds");
	check(shortened.iov_len == legacy_size, "caller's iovec left as it was");
	size_t got = get_xstate(pid, back, sizeof(back));
	check(got == host_size, "regset still reads back at full size");
	check(got > 0 && memcmp(back + xmm0_offset, buf + xmm0_offset, 16) == 0,
	      "XMM0 written through the helper reached the tracee");

	struct iovec full = { back, host_size };
	check(ptrace(PTRACE_SETREGSET, pid, (void *)NT_X86_XSTATE, &full) == 0,
	      "full-size SETREGSET passes through");

	kill(pid, SIGKILL);
	waitpid(pid, &status, 0);
	return failures ? 1 : 0;
#endif
}
