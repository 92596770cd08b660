"""Find the submissions in what the instructor points the grader at.

Accepted, per argument (see ``docs/instructor-grading.md``):

- a ``.py`` file: one submission; the student id is the LMS login when the
  file name matches an LMS pattern, else the folder name when the file is a
  ``P1_astar.py``, else the file's stem;
- a ``.zip``: read safely (:mod:`.archive`), then treated as the folder it holds;
- a folder holding a ``P1_astar.py``: one student, named after the folder;
- an nbgrader ``submitted/`` tree or course folder (:mod:`.layouts`);
- a folder of student folders and/or LMS-renamed files (:mod:`.layouts`).

Nothing is dropped: a student without a gradable file still yields a
:class:`Submission` (``path=None`` and a ``problem``), and two submissions
that map to the same id both get a row, the second flagged as a duplicate.
Each submission's lateness is judged (:mod:`.late`) from what the input
says: an LMS late mark, or a time (nbgrader's ``timestamp.txt``, a
Blackboard stamp) after the due date, when one is given.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field, replace
from datetime import datetime
from pathlib import Path

from autograder import late

from .archive import extract_zip
from .layouts import Layout, from_folder, single_file
from .lms import compile_patterns
from .submission import InputError, Submission

__all__ = ["Discovery", "InputError", "Submission", "discover"]


@dataclass
class Discovery:
    """What :func:`discover` found.

    Attributes
    ----------
    submissions : list of Submission
        One per row of grades.csv, ids unique.
    warnings : list of str
        Things skipped on the way (unsafe zip members, stray files).
    """

    submissions: list[Submission]
    warnings: list[str] = field(default_factory=list)


def discover(arguments: list[str], assignment: str | None = None,
             lms_patterns: list[str] | None = None,
             workspace: Path | None = None, due: datetime | None = None) -> Discovery:
    """Return every submission found under ``arguments``, ids made unique.

    Parameters
    ----------
    arguments : list of str
        Files, folders and zips, as given on the command line.
    assignment : str, optional
        The nbgrader assignment to grade (needed when a tree holds several).
    lms_patterns : list of str, optional
        Regexes with a ``student`` group, replacing the default LMS patterns.
    workspace : Path, optional
        Where zips are extracted; a temporary folder if not given (then the
        caller must keep the returned paths alive no longer than that folder).
    due : datetime, optional
        The due date (naive UTC): a submission whose time is after it is late.
        Without it only LMS late marks say a submission is late.

    Raises
    ------
    InputError
        When an argument cannot be read at all.
    """
    layout = Layout(patterns=compile_patterns(lms_patterns), assignment=assignment)
    workspace = Path(workspace or tempfile.mkdtemp(prefix="astar-kit-inputs-"))
    found: list[Submission] = []
    for index, argument in enumerate(arguments):
        found.extend(_from_argument(Path(argument), layout, workspace / f"zip{index}"))
    judged = [late.judge(submission, due) for submission in _unique(found)]
    return Discovery(judged, layout.warnings)


def _from_argument(path: Path, layout: Layout, scratch: Path) -> list[Submission]:
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    if path.is_dir():
        return from_folder(path, layout, top=True)
    if path.suffix.lower() == ".zip":
        return _from_zip(path, layout, scratch)
    if path.suffix == ".py":
        return [single_file(path, layout)]
    raise InputError(f"{path}: not a .py file, a .zip or a folder")


def _from_zip(path: Path, layout: Layout, scratch: Path) -> list[Submission]:
    root = extract_zip(path, scratch, layout.warnings)
    # A zip of one student's files is named after the zip, not the scratch folder.
    found = from_folder(root, layout, top=True, label=path.name if root == scratch else None)
    # Origins name the zip and the member, not the scratch folder.
    prefix = str(scratch) + "/"
    return [replace(s, origin=s.origin.replace(prefix, f"{path}:", 1)) for s in found]


def _unique(found: list[Submission]) -> list[Submission]:
    """Keep the first submission of each id; flag the others ``id~2``, ``id~3``.

    Every duplicate is still graded (so nothing is lost) under its own row,
    with status ``duplicate`` and a message naming both files, and the first
    one carries a note, so the instructor decides which counts.
    """
    groups: dict[str, list[Submission]] = {}
    for submission in found:
        groups.setdefault(submission.student, []).append(submission)
    result = []
    for student, group in groups.items():
        first = group[0]
        if len(group) > 1:
            others = ", ".join(f"{s.origin} (graded as {student}~{n})"
                               for n, s in enumerate(group[1:], start=2))
            first = replace(first, note=_join(first.note, f"the id {student!r} has other "
                                                          f"submissions too: {others}"))
        result.append(first)
        for n, other in enumerate(group[1:], start=2):
            result.append(replace(other, student=f"{student}~{n}", duplicate_of=student,
                                  note=_join(other.note, f"duplicate: {other.origin} maps to "
                                                         f"the id {student!r} like "
                                                         f"{first.origin}")))
    return result


def _join(note: str | None, more: str) -> str:
    return more if not note else f"{note}; {more}"
