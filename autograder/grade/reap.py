"""Kill every process the grader started, when a batch is interrupted.

The warm probe servers run in their own sessions (so a Ctrl-C at the
terminal does not reach them), and each forks its probe children into
sessions of their own: killing one process group does not reach the rest.
This walks the process tree below the grader instead (Linux ``/proc``),
stops the whole tree first so that nothing forks while it is being killed,
then kills it.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

PROC = Path("/proc")


def children(root: int | None = None) -> set[int]:
    """The direct children of ``root`` (default: this process)."""
    root = os.getpid() if root is None else root
    return {pid for pid, ppid in _parents().items() if ppid == root}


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


def kill_descendants(spare: frozenset[int] = frozenset()) -> int:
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
