"""Find and kill the processes a run left behind, even outside its group.

Killing the probe's process group misses a process that called ``setsid``
(or ``setpgid``) and whose parent has exited. The serving process makes
itself a *child subreaper* (``prctl(PR_SET_CHILD_SUBREAPER)``): every orphan
among its descendants is re-parented to it instead of to init, so after a
run every leftover process is, or will become, its child.
``reap_children`` kills and reaps them until none is left. And each serving
process and probe asks to die with its parent (``die_with_parent``, on the
probe's side: ``autograder.probe.confinement.confine``), so killing the
grader ends every process below it at once.

A probe or a server that overruns or answers badly is ended with its whole
process group (``kill_group``): each is the leader of a session of its own.

When a batch is interrupted, ``kill_tree`` ends everything the grader
started: the warm servers run in sessions of their own (a Ctrl-C at the
terminal does not reach them) and fork their probes into further sessions,
so it walks the process tree below the grader (Linux ``/proc``), stops the
whole tree first so that nothing forks meanwhile, then kills it.
"""

from __future__ import annotations

import ctypes
import os
import signal
from pathlib import Path

_PR_SET_CHILD_SUBREAPER = 36
MAX_ROUNDS = 1000
PROC = Path("/proc")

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


def is_subreaper() -> bool:
    """True if ``become_subreaper`` succeeded in this process."""
    return _state["subreaper"]


def children(root: int | None = None) -> list[int]:
    """The pids of the children of ``root`` (default: this process), zombies included."""
    root = os.getpid() if root is None else root
    try:
        tasks = os.listdir(f"/proc/{root}/task")
        pids: set[int] = set()
        for task in tasks:
            with open(f"/proc/{root}/task/{task}/children") as handle:
                pids.update(int(p) for p in handle.read().split())
        return sorted(pids)
    except OSError:  # kernels without /proc/.../children: read every stat
        return sorted(pid for pid, ppid in _parents().items() if ppid == root)


def kill_group(leader: int) -> None:
    """SIGKILL the whole process group of ``leader`` (a probe or a server: session leaders)."""
    try:
        os.killpg(leader, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def reap_children() -> int:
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
            _signal(pid, signal.SIGKILL)
        for pid in pids:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
        killed += len(pids)
    return killed


def descendants(root: int, spare: frozenset[int] = frozenset()) -> list[int]:
    """Pids below ``root``, parents before children, without the subtrees of ``spare``."""
    below: dict[int, list[int]] = {}
    for pid, ppid in _parents().items():
        below.setdefault(ppid, []).append(pid)
    order, frontier = [], [root]
    while frontier:
        pid = frontier.pop(0)
        for child in sorted(below.get(pid, ())):
            if child not in spare:
                order.append(child)
                frontier.append(child)
    return order


def kill_tree(spare: frozenset[int] = frozenset()) -> int:
    """SIGKILL every process below this one, except the subtrees of ``spare``.

    ``spare`` holds the children that existed before the batch began, so a
    host process (a test runner, a notebook) keeps its own. Returns how many
    processes were killed.
    """
    root = os.getpid()
    tree = descendants(root, spare)
    for pid in tree:  # freeze first: a stopped server cannot fork a new child
        _signal(pid, signal.SIGSTOP)
    tree += [pid for pid in descendants(root, spare) if pid not in tree]
    for pid in reversed(tree):
        _signal(pid, signal.SIGKILL)
    return len(tree)


def _signal(pid: int, sig: int) -> None:
    try:
        os.kill(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _parents() -> dict[int, int]:
    """pid -> parent pid of every process, read from /proc (empty elsewhere)."""
    parents = {}
    for entry in PROC.glob("[0-9]*"):
        try:
            stat_line = (entry / "stat").read_text()
        except OSError:
            continue  # it exited meanwhile
        # The command name (field 2) is in parentheses and may hold spaces.
        fields = stat_line.rsplit(")", 1)[1].split()
        parents[int(entry.name)] = int(fields[1])
    return parents
