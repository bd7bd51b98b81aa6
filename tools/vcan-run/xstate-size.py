"""Print the size in bytes of the host's ptrace NT_X86_XSTATE regset (0 if it cannot be read).

vcan-run uses it when no C compiler can build xstate-pad.c, to tell whether UML needs the helper
on this host (it does when the size exceeds the 2696 bytes UML 6.1 handles).
"""
import ctypes
import os

PTRACE_TRACEME = 0
PTRACE_GETREGSET = 0x4204
NT_X86_XSTATE = 0x202

libc = ctypes.CDLL(None, use_errno=True)
libc.ptrace.restype = ctypes.c_long
libc.ptrace.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]


class iovec(ctypes.Structure):
    _fields_ = [("base", ctypes.c_void_p), ("len", ctypes.c_size_t)]


pid = os.fork()
if pid == 0:
    libc.ptrace(PTRACE_TRACEME, 0, None, None)
    os.kill(os.getpid(), 19)  # SIGSTOP: wait for the parent to read the regset
    os._exit(0)
os.waitpid(pid, 0)
buf = ctypes.create_string_buffer(1 << 16)
iov = iovec(ctypes.cast(buf, ctypes.c_void_p), len(buf))
r = libc.ptrace(PTRACE_GETREGSET, pid, NT_X86_XSTATE, ctypes.byref(iov))
os.kill(pid, 9)
os.waitpid(pid, 0)
print(iov.len if r == 0 else 0)
