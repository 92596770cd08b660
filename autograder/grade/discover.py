"""Find the submissions in what the instructor points the grader at.

Accepted, per argument:

- a ``.py`` file: one submission; the student id is the file's folder name
  when the file is called ``P1_astar.py``, else the file's stem;
- a folder that holds a ``P1_astar.py`` (at any depth): one student, named
  after the folder;
- a folder of such folders: one student per subfolder.

Nothing is dropped: a student folder without a ``P1_astar.py`` still yields
a :class:`Submission` (with ``path=None`` and a ``problem``), so it gets a
row in grades.csv.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path

FILENAME = "P1_astar.py"
IGNORED_DIRS = {"__MACOSX", ".ipynb_checkpoints", "__pycache__", ".git"}


class InputError(Exception):
    """An argument the grader cannot read at all (the run stops)."""


@dataclass(frozen=True)
class Submission:
    """One student's hand-in.

    Attributes
    ----------
    student : str
        The id shown in every report (safe as a folder name).
    path : Path or None
        The ``P1_astar.py`` to grade; None when there is none.
    origin : str
        Where it was found, for the instructor.
    problem : str or None
        Why it cannot be graded, when it cannot.
    note : str or None
        Something the instructor should know (a renamed duplicate id).
    """

    student: str
    path: Path | None
    origin: str
    problem: str | None = None
    note: str | None = None


def safe_id(name: str) -> str:
    """A student id usable as a folder name: keep letters, digits, . _ -"""
    cleaned = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._")
    return cleaned or "student"


def discover(arguments: list[str]) -> list[Submission]:
    """Return every submission found under ``arguments``, ids made unique."""
    found: list[Submission] = []
    for argument in arguments:
        found.extend(_from_argument(Path(argument)))
    return _unique(found)


def _from_argument(path: Path) -> list[Submission]:
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    if path.is_file():
        if path.suffix != ".py":
            raise InputError(f"{path}: not a Python file (expected a P1_astar.py)")
        name = path.parent.name if path.name == FILENAME else path.stem
        return [Submission(safe_id(name or path.stem), path, str(path))]
    if not path.is_dir():
        raise InputError(f"{path}: neither a file nor a folder")
    if (path / FILENAME).is_file():
        return [_student_folder(path)]
    children = sorted(p for p in path.iterdir() if p.is_dir() and p.name not in IGNORED_DIRS)
    files = sorted(p for p in path.iterdir() if p.is_file() and p.suffix == ".py")
    if not children and not files:
        raise InputError(f"{path}: empty folder, no submissions in it")
    return [_student_folder(child) for child in children] + [
        Submission(safe_id(p.stem), p, str(p)) for p in files]


def _student_folder(folder: Path) -> Submission:
    student = safe_id(folder.name)
    candidates = sorted(
        (p for p in folder.rglob(FILENAME) if not IGNORED_DIRS & set(p.parts)),
        key=lambda p: (len(p.parts), str(p)))
    if not candidates:
        return Submission(student, None, str(folder),
                          f"no {FILENAME} in the folder {folder.name}/")
    return Submission(student, candidates[0], str(candidates[0]))


def _unique(found: list[Submission]) -> list[Submission]:
    """Rename clashing ids ``id~2``, ``id~3`` and say so in ``note``."""
    seen: dict[str, int] = {}
    result = []
    for submission in found:
        count = seen.get(submission.student, 0) + 1
        seen[submission.student] = count
        if count > 1:
            renamed = f"{submission.student}~{count}"
            submission = replace(submission, student=renamed, note=(
                f"another submission already had the id {submission.student!r}; this one "
                f"({submission.origin}) is graded as {renamed}"))
        result.append(submission)
    return result
