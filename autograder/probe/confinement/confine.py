"""Kernel-enforced confinement of a probe, applied before any student code.

In order, in the probe process itself (forked or fresh):

1. as root, enter a network namespace of its own (no interface but a downed
   loopback: no connection leaves the process) and, when the privilege drop
   needs it, a private mount namespace;
2. as root, drop to the unprivileged sandbox user. The interpreter may live
   where that user cannot go (pyenv under ``/root``, mode 0700): in the
   private mount namespace an empty tmpfs covers the closed directory and
   only the library trees are bound back, so the probe still imports lazily
   and sees nothing else there;
3. Landlock: reading the library trees (minus the kit), reading and writing
   the working directory, nothing else; no execve, no TCP, no signals out;
4. seccomp: the system calls the homework never needs are refused
   (``seccomp.py``), namespaces and System V IPC among them.

Each probe also gets IPC and UTS namespaces of its own (as root): unlike the
network and mount namespaces they are never shared between runs, so nothing
a run leaves in System V shared memory outlives it.

As an ordinary user the probe first makes a user namespace of its own, with
its own uid and gid mapped to themselves, where the kernel allows that
(unprivileged user namespaces): in it the probe may make its network, IPC and
UTS namespaces too, then gives up the capabilities the new namespace granted
it. Only the privilege drop stays root's (an ordinary user has no one to drop
to, and is not root to begin with).

A probe server makes the two namespaces once (``prepare_namespaces``) and
each probe joins them with ``setns``, which costs far less than making and
tearing down a namespace per run; a probe without a server makes its own.
A server runs one probe at a time and kills whatever a run leaves behind,
so successive runs sharing the namespaces cannot meet.

A layer the platform lacks (not root, no Landlock) is skipped and left out
of the list ``confine`` returns, which the probe reports to the runner.
Anything else going wrong raises: the probe then never runs the submission.

Once confined, the probe asks the kernel to kill it when the process serving
it ends (``die_with_parent``: the privilege drop would clear an earlier
request); a warm server asks the same for itself at its start.
"""

from __future__ import annotations

import ctypes
import errno
import os
import signal
import stat
from functools import cache

from autograder.limits import Limits

from . import landlock, seccomp
from .fsview import carve, interpreter_view

_CLONE_NEWNS, _CLONE_NEWNET, _CLONE_NEWUSER = 0x00020000, 0x40000000, 0x10000000
_CLONE_NEWIPC, _CLONE_NEWUTS = 0x08000000, 0x04000000
_PR_SET_PDEATHSIG = 1
_MS_NOSUID, _MS_NODEV, _MS_BIND, _MS_REC, _MS_PRIVATE = 2, 4, 0x1000, 0x4000, 1 << 18
# Shared libraries an extension module imported late may still need.
SYSTEM_LIBRARIES = ("/lib", "/lib64", "/usr/lib", "/usr/lib64", "/usr/local/lib",
                    "/etc/ld.so.cache")


def _libc():
    # Not cached: a resolved ctypes function left reachable after the probe
    # is confined would let student code make system calls without an audit
    # event. The handle and its functions go away with the call.
    return ctypes.CDLL(None, use_errno=True)


def _call(result: int, what: str) -> None:
    if result != 0:
        code = ctypes.get_errno()
        raise OSError(code, f"{what}: {os.strerror(code)}")


# Namespaces made once by a probe server: kind -> (fd, what it was made for).
_prepared: dict[str, tuple[int, object]] = {}


def prepare_namespaces(parent: str) -> None:
    """In a probe server run as root: make the probes' namespaces once.

    ``parent`` is the server's parent of working directories. The server
    unshares each namespace, keeps a descriptor of it, and goes back to its
    own; the descriptors are inherited by the forked probes.
    """
    if os.geteuid() != 0:
        _user_namespaces_work()  # asked once here, so the forked probes need not fork
        return
    covers = _covers(interpreter_view().library, parent)
    for kind, flag, extra in (("net", _CLONE_NEWNET, None), ("mnt", _CLONE_NEWNS, covers)):
        if kind == "mnt" and not covers:
            continue
        home = os.open(f"/proc/self/ns/{kind}", os.O_RDONLY | os.O_CLOEXEC)
        try:
            if not _unshare(flag):
                continue
            try:
                if kind == "mnt":
                    _keep_reachable(covers)
                made = os.open(f"/proc/self/ns/{kind}", os.O_RDONLY)
            finally:
                _call(_libc().setns(home, flag), f"setns back to the server's {kind}")
            _prepared[kind] = (made, extra)
        finally:
            os.close(home)


def inherited_fds() -> tuple[int, ...]:
    """The descriptors a forked probe must keep open until ``confine``."""
    return tuple(fd for fd, _ in _prepared.values())


def confine(limits: Limits, workdir: str) -> list[str]:
    """Apply the kernel layers ``limits`` asks for; return those in force."""
    active: list[str] = []
    root = os.geteuid() == 0
    view = interpreter_view()
    wanted = limits.layer("private_network") or limits.layer("private_ipc")
    own_user = not root and wanted and _enter_user_namespace()
    may = root or own_user
    if may and limits.layer("private_network") and _enter("net", _CLONE_NEWNET, None):
        active.append("private_network")
    if may and limits.layer("private_ipc") and _unshare(_CLONE_NEWIPC | _CLONE_NEWUTS):
        active.append("private_ipc")
    if own_user:
        _drop_capabilities()
    drop = root and limits.layer("drop_privileges")
    covers = _covers(view.library, os.path.dirname(workdir)) if drop else {}
    if covers and not _enter("mnt", _CLONE_NEWNS, covers):
        drop = False  # no mount namespace: the dropped user could not import
    elif covers:
        os.chdir(workdir)  # joining a mount namespace resets the working directory
    for fd, _ in _prepared.values():
        os.close(fd)
    _prepared.clear()
    if drop:
        os.setgroups([])
        os.setgid(limits.sandbox_gid)
        os.setuid(limits.sandbox_uid)
        active.append("drop_privileges")
    if limits.layer("landlock") and landlock.abi_version() > 0:
        landlock.restrict(landlock_readable(), [workdir])
        active.append("landlock")
    if limits.layer("seccomp") and seccomp.install():
        active.append("seccomp")
    return active


def die_with_parent() -> bool:
    """Have the kernel SIGKILL this process when the thread that started it ends.

    A change of user clears the request: a probe makes it after dropping
    privileges. False if the kernel refuses.
    """
    try:
        return _libc().prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


@cache
def landlock_readable() -> list[str]:
    """What Landlock leaves readable: the library minus the kit, system libraries."""
    view = interpreter_view()
    return carve(view.library, view.hidden) + [p for p in SYSTEM_LIBRARIES
                                                if os.path.exists(p)]


def _enter(kind: str, flag: int, covers) -> bool:
    """Join the server's namespace of ``kind``, or make one; False if refused."""
    prepared = _prepared.get(kind)
    if prepared is not None and prepared[1] == covers:
        _call(_libc().setns(prepared[0], flag), f"setns {kind}")
        return True
    if not _unshare(flag):
        return False
    if covers:
        _keep_reachable(covers)
    return True


def user_namespaces_allowed() -> bool:
    """True if this (unprivileged) process could make a user namespace of its own.

    Tried in a forked child, since a process cannot leave a user namespace
    once in it; some kernels refuse outright, some (AppArmor) only later.
    """
    pid = os.fork()
    if pid == 0:  # the child tries the whole sequence and reports by exit code
        try:
            ok = _make_user_namespace() and _unshare(_CLONE_NEWNET)
        except BaseException:  # noqa: BLE001 - any failure means "no"
            ok = False
        os._exit(0 if ok else 1)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status) == 0


@cache
def _user_namespaces_work() -> bool:
    return user_namespaces_allowed()


def _enter_user_namespace() -> bool:
    """Make a user namespace with this process's uid and gid mapped to themselves.

    False, with nothing changed, where the kernel refuses it. The mapping
    keeps files in the working directory owned by the user who grades.
    """
    return _user_namespaces_work() and _make_user_namespace()


def _make_user_namespace() -> bool:
    uid, gid = os.geteuid(), os.getegid()
    if not _unshare(_CLONE_NEWUSER):
        return False
    for name, text in (("setgroups", "deny"), ("uid_map", f"{uid} {uid} 1"),
                       ("gid_map", f"{gid} {gid} 1")):
        with open(f"/proc/self/{name}", "w") as handle:
            handle.write(text)
    return True


def _drop_capabilities() -> None:
    """Give up every capability (those a new user namespace grants inside it)."""
    header = (ctypes.c_uint32 * 2)(0x20080522, 0)  # _LINUX_CAPABILITY_VERSION_3, this pid
    data = (ctypes.c_uint32 * 6)()  # effective, permitted, inheritable: twice 32 bits, empty
    _call(_libc().capset(header, data), "capset")


def _unshare(flags: int) -> bool:
    """unshare(2); False if the platform refuses it (no privilege, no support)."""
    if _libc().unshare(flags) == 0:
        return True
    if ctypes.get_errno() in (errno.EPERM, errno.EINVAL, errno.ENOSYS, errno.EUSERS):
        return False
    _call(-1, "unshare")
    return False


def _covers(library: tuple[str, ...], parent: str) -> dict[str, list[str]]:
    """The closed directories to cover, each with the paths to bind back.

    The library trees must be readable by others, the parent of the working
    directory only traversable (the working directory is the sandbox user's).
    """
    covers: dict[str, list[str]] = {}
    for path, listable in [*((p, True) for p in library), (parent, False)]:
        top = closed_ancestor(path, listable)
        if top is not None:
            covers.setdefault(top, []).append(path)
    return covers


def closed_ancestor(path: str, listable: bool) -> str | None:
    """The highest directory on the way to ``path`` that others cannot pass.

    None if others can reach ``path`` (and list it, if ``listable``).
    """
    parts = path.strip("/").split("/")
    for depth in range(1, len(parts) + 1):
        current = "/" + "/".join(parts[:depth])
        try:
            mode = os.stat(current).st_mode
        except OSError:
            return None
        needs = stat.S_IXOTH | (stat.S_IROTH if listable and depth == len(parts) else 0)
        if mode & needs != needs:
            return current
    return None


def _keep_reachable(covers: dict[str, list[str]]) -> None:
    """Cover each closed directory with a tmpfs and bind the kept paths back."""
    libc = _libc()
    _call(libc.mount(b"none", b"/", None, _MS_REC | _MS_PRIVATE, None), "mount private /")
    for top, kept in covers.items():
        fds = {path: os.open(path, os.O_PATH | os.O_CLOEXEC) for path in kept}
        try:
            _call(libc.mount(b"tmpfs", top.encode(), b"tmpfs", _MS_NOSUID | _MS_NODEV,
                             b"mode=0755,size=64k"), f"mount tmpfs on {top}")
            for path, fd in fds.items():
                os.makedirs(path, mode=0o755, exist_ok=True)
                _call(libc.mount(f"/proc/self/fd/{fd}".encode(), path.encode(), None,
                                 _MS_BIND | _MS_REC, None), f"bind {path}")
        finally:
            for fd in fds.values():
                os.close(fd)
