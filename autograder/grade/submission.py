"""What one found submission is: the record discovery hands to the grader."""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from autograder.assignment import FILENAME
from autograder.late import Lateness

# The largest file graded (and, in discovery, read to look for a class AStar):
# a homework solution is a few kilobytes; anything near this is not one.
MAX_SOURCE_BYTES = 1024 * 1024
# What an LMS or a browser makes of P1_astar.py on a re-upload or a second
# download: P1_astar-1.py, P1_astar (2).py, p1_astar.py.
RENAMED = re.compile(r"p1_astar(?:-\d+| ?\(\d+\))?\.py", re.IGNORECASE)
IGNORED_DIRS = {"__MACOSX", ".ipynb_checkpoints", "__pycache__", ".git"}
# The status of a student whose file cannot be graded: none, too large, unreadable.
NO_SOURCE = "no_submission"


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
        Why it cannot be graded, when it cannot (its row says ``no_submission``).
    note : str or None
        Something the instructor should know (another file was also found...).
    duplicate_of : str or None
        The id this submission clashed with (its row says ``duplicate``).
    submitted_at : datetime or None
        When it was handed in (naive UTC), if the input says.
    time_source : str or None
        What said so (``timestamp.txt``, a Blackboard file name).
    late_mark : str or None
        Why an LMS file name marks it late, when one does (Canvas's ``_late_``).
    late : Lateness or None
        The verdict of :func:`autograder.late.judge`: None when on
        time or when nothing says.
    """

    student: str
    path: Path | None
    origin: str
    problem: str | None = None
    note: str | None = None
    duplicate_of: str | None = None
    submitted_at: datetime | None = None
    time_source: str | None = None
    late_mark: str | None = None
    late: Lateness | None = None


def read_source(path: Path) -> tuple[bytes | None, str | None]:
    """The bytes of the file to grade, or None and why it cannot be graded.

    The one reader of a submission's file, for the batch, Gradescope and
    nbgrader's cells alike, so an oversized or unreadable file is told the
    same everywhere (status :data:`NO_SOURCE`, this message).

    Parameters
    ----------
    path : Path
        The ``P1_astar.py`` to grade.

    Returns
    -------
    tuple of (bytes or None, str or None)
        The bytes and None, or None and the reason, a sentence without its
        full stop (``P1_astar.py is larger than the 1 MiB limit``).
    """
    try:
        if path.stat().st_size > MAX_SOURCE_BYTES:
            return None, f"{path.name} is larger than the 1 MiB limit"
        return path.read_bytes(), None
    except OSError as error:
        return None, f"cannot read {path}: {error.strerror}"


def safe_id(name: str) -> str:
    """A student id usable as a folder name: keep letters, digits, . _ -"""
    cleaned = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._")
    return cleaned or "student"


def is_submission_name(name: str) -> bool:
    """True for ``P1_astar.py`` and the names an LMS gives it on re-upload."""
    return name == FILENAME or RENAMED.fullmatch(name) is not None
