"""Find and kill the processes a run left behind, even outside its group.

Killing the probe's process group misses a process that called ``setsid``
(or ``setpgid``) and whose parent has exited. The serving process makes
itself a *child subreaper* (``prctl(PR_SET_CHILD_SUBREAPER)``): every orphan
among its descendants is re-parented to it instead of to init, so after a
run every leftover process is, or will become, its child. ``kill_descendants``
kills and reaps them until none is left. And each serving process and probe
asks to die with its parent (``die_with_parent``), so killing the grader
ends every process below it at once.
"""

from __future__ import annotations

import ctypes
import os
import signal

_PR_SET_PDEATHSIG, _PR_SET_CHILD_SUBREAPER = 1, 36
MAX_ROUNDS = 1000

_state = {"subreaper": False}


def become_subreaper() -> bool:
    """Make this process a child subreaper; False if the kernel refuses."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        ok = libc.prctl(_PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        ok = False
    _state["subreaper"] = ok
    return ok


def die_with_parent() -> bool:
    """Have the kernel SIGKILL this process when the thread that started it ends.

    A change of user clears the request: a probe makes it after dropping
    privileges. False if the kernel refuses.
    """
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def is_subreaper() -> bool:
    """True if ``become_subreaper`` succeeded in this process."""
    return _state["subreaper"]


def children() -> list[int]:
    """The pids of this process's children (zombies included)."""
    me = os.getpid()
    try:
        tasks = os.listdir(f"/proc/{me}/task")
    except OSError:
        tasks = []
    pids: set[int] = set()
    try:
        for task in tasks:
            with open(f"/proc/{me}/task/{task}/children") as handle:
                pids.update(int(p) for p in handle.read().split())
        return sorted(pids)
    except OSError:
        return _children_by_scan(me)


def _children_by_scan(me: int) -> list[int]:
    """The slow way (kernels without /proc/.../children): read every stat."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as handle:
                fields = handle.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == me:
            found.append(int(entry))
    return found


def kill_descendants() -> int:
    """Kill and reap every child until none is left; return how many.

    A child killed here may leave children of its own: they re-parent to
    this subreaper and are found in the next round. Reaping ourselves means
    no pid is reused while we look at it.
    """
    killed = 0
    for _ in range(MAX_ROUNDS):
        pids = children()
        if not pids:
            break
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for pid in pids:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
        killed += len(pids)
    return killed
