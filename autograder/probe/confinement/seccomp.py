"""A seccomp filter: the system calls the homework never needs are refused.

Installed last in ``confine``, after the namespaces are joined and the
privileges dropped, so that it holds with the audit hook gone (numpy can
write any address from pure Python, and then ctypes is back). It refuses,
with EPERM: System V IPC (the kernel objects Landlock does not cover, which
would cross runs and students), writing or reading another process's memory,
tracing, performance counters, BPF, new namespaces and joining others,
mounts, keyrings, kernel modules, userfaultfd and io_uring. ``clone`` with a
namespace flag is refused; ``clone3``, whose flags a filter cannot read,
answers ENOSYS, so the C library falls back to ``clone``.

It is built with libseccomp (Debian's ``libseccomp2``, loaded with ctypes).
Without the library, or on a kernel without seccomp, the layer is skipped
and left out of the layers the probe reports.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import errno

REFUSED = (
    "shmget", "shmat", "shmctl", "semget", "semop", "semtimedop", "semctl", "msgget",
    "msgsnd", "msgrcv", "msgctl", "mq_open", "process_vm_readv", "process_vm_writev",
    "ptrace", "perf_event_open", "bpf", "unshare", "setns", "mount", "umount2",
    "pivot_root", "chroot", "move_mount", "open_tree", "fsopen", "fsmount", "keyctl",
    "add_key", "request_key", "init_module", "finit_module", "delete_module", "kexec_load",
    "kexec_file_load", "userfaultfd", "io_uring_setup", "open_by_handle_at", "acct",
    "swapon", "swapoff", "reboot", "quotactl",
)
# The namespace flags of clone(2) (CLONE_NEWNS ... CLONE_NEWNET, CLONE_NEWTIME).
CLONE_NAMESPACES = 0x00020000 | 0x02000000 | 0x04000000 | 0x08000000 | 0x10000000 \
    | 0x20000000 | 0x40000000 | 0x00000080
SCMP_ACT_ALLOW = 0x7FFF0000
SCMP_CMP_MASKED_EQ = 7


def _errno_action(code: int) -> int:
    return 0x00050000 | (code & 0xFFFF)


class _ArgCmp(ctypes.Structure):
    _fields_ = [("arg", ctypes.c_uint), ("op", ctypes.c_int),
                ("datum_a", ctypes.c_uint64), ("datum_b", ctypes.c_uint64)]


def _library():
    name = ctypes.util.find_library("seccomp") or "libseccomp.so.2"
    try:
        lib = ctypes.CDLL(name, use_errno=True)
    except OSError:
        return None
    lib.seccomp_init.restype = ctypes.c_void_p
    lib.seccomp_init.argtypes = [ctypes.c_uint32]
    lib.seccomp_rule_add_array.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_int,
                                           ctypes.c_uint, ctypes.POINTER(_ArgCmp)]
    lib.seccomp_syscall_resolve_name.argtypes = [ctypes.c_char_p]
    lib.seccomp_load.argtypes = [ctypes.c_void_p]
    lib.seccomp_release.argtypes = [ctypes.c_void_p]
    return lib


def available() -> bool:
    """True if libseccomp can be loaded here."""
    return _library() is not None


def install() -> bool:
    """Load the filter into this process (and its future children); False if impossible.

    Raises OSError when the library is there but refuses the filter, so a
    probe never runs a submission with a filter half made.
    """
    lib = _library()
    if lib is None:
        return False
    context = lib.seccomp_init(SCMP_ACT_ALLOW)
    if not context:
        return False
    try:
        refuse = _errno_action(errno.EPERM)

        def add(name: str, action: int, *conditions: _ArgCmp) -> None:
            number = lib.seccomp_syscall_resolve_name(name.encode())
            if number < 0:
                return  # not a system call of this architecture
            array = (_ArgCmp * max(1, len(conditions)))(*conditions)
            _check(lib.seccomp_rule_add_array(context, action, number, len(conditions),
                                              array), name)

        for name in REFUSED:
            add(name, refuse)
        add("clone3", _errno_action(errno.ENOSYS))
        # A masked comparison matches one value, so one rule per namespace bit.
        for bit in _bits(CLONE_NAMESPACES):
            add("clone", refuse, _ArgCmp(0, SCMP_CMP_MASKED_EQ, bit, bit))
        _check(lib.seccomp_load(context), "load")
    finally:
        lib.seccomp_release(context)
    return True


def _bits(mask: int) -> list[int]:
    return [1 << i for i in range(64) if mask >> i & 1]


def _check(result: int, what: str) -> None:
    if result < 0:
        raise OSError(-result, f"seccomp {what}: {errno.errorcode.get(-result, result)}")
