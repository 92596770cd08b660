"""A fresh working directory for each probe process.

Every working directory of a process lives in one private parent
(``astar-sandbox-*``, mode 0711: a probe can reach its own directory but not
list its neighbours'), removed when the process exits.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
import threading
from pathlib import Path

from autograder.assignment import FILENAME, resource_path

SUBMISSION = FILENAME
GIVEN = "astar_kit_given.py"
PARENT_ENV = "ASTAR_KIT_SANDBOX_PARENT"

_parent: dict[int, Path] = {}
_lock = threading.Lock()


def new_sandbox_parent() -> Path:
    """Create a private parent for working directories (mode 0711)."""
    path = Path(tempfile.mkdtemp(prefix="astar-sandbox-"))
    path.chmod(0o711)
    return path


def sandbox_parent() -> Path:
    """The private parent of this process's working directories.

    A probe server is given one by the pool that started it (``PARENT_ENV``),
    which removes it even if the server is killed; any other process makes
    its own and removes it at exit.
    """
    pid = os.getpid()
    with _lock:
        if pid not in _parent:
            given = os.environ.get(PARENT_ENV)
            _parent[pid] = Path(given) if given else new_sandbox_parent()
            if not given:
                atexit.register(_remove_parent, pid)
        return _parent[pid]


def _remove_parent(pid: int) -> None:
    if os.getpid() == pid and pid in _parent:  # not in a forked child
        shutil.rmtree(_parent.pop(pid), ignore_errors=True)




def make_workdir(submission: bytes, owner: tuple[int, int] | None = None) -> Path:
    """Create a directory holding only the submission and what it needs.

    It holds the student's ``P1_astar.py``, the kit's ``utils.py`` (students
    rarely hand theirs in, and theirs must not change the helpers) and the
    kit's given code under a name the student does not import. With
    ``owner`` (uid, gid), the directory belongs to the sandbox user, who may
    then write in it; the files stay the kit's, readable and not writable.
    """
    path = Path(tempfile.mkdtemp(prefix="run-", dir=sandbox_parent()))
    (path / SUBMISSION).write_bytes(submission)
    shutil.copyfile(resource_path("given", "utils.py"), path / "utils.py")
    shutil.copyfile(resource_path("given", FILENAME), path / GIVEN)
    for name in (SUBMISSION, "utils.py", GIVEN):
        (path / name).chmod(0o644)
    if owner is not None:
        os.chown(path, *owner)
    return path


def remove_workdir(path: Path) -> None:
    """Delete a working directory and everything the run left in it."""
    shutil.rmtree(path, ignore_errors=True)
