"""File names of LMS bulk downloads: whose file it is, what it was called, whether it was late.

This module owns the LMS file-name rule for the whole kit: ``astar-kit
grade`` splits names with it (:mod:`.layouts`), and so does the nbgrader
course's ``zip_collect`` (:mod:`autograder.nbgrader.collector`), so both
give a file the same student id.

An LMS "download all submissions" renames every file after its student. A
pattern is a regex matched at the start of the file name, with a named group
``student``; what follows the match is the name the student uploaded (which
must then be ``P1_astar.py``, or ``P1_astar-1.py`` and the like, to be graded).
Two optional groups carry more: ``late`` (the LMS's late mark, never part of
the id) and ``stamp`` (when the file was handed in). The defaults
(``--lms-pattern`` replaces them):

=============  ====================================================================
Canvas         ``<login>_<id>_<subid>_P1_astar.py``
Canvas, late   ``<login>_late_<id>_<subid>_P1_astar.py`` (``_LATE_`` too)
Moodle         ``<Full Name>_<id>_assignsubmission_file_P1_astar.py``
Blackboard     ``<Assignment>_<login>_attempt_<YYYY-MM-DD-hh-mm-ss>_P1_astar.py``
=============  ====================================================================
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime

from autograder.late import parse_time

from .submission import FILENAME, InputError, is_submission_name

CANVAS = r"(?P<student>.+?)_(?:(?P<late>(?i:late))_)?(?P<id>\d+)_(?P<subid>\d+)_"
MOODLE = r"(?P<student>.+?)_(?P<id>\d+)_assignsubmission_file_"
BLACKBOARD = r".+?_(?P<student>[^_]+)_attempt_(?P<stamp>\d{4}(?:-\d\d){5})_"
DEFAULT_PATTERNS = (CANVAS, MOODLE, BLACKBOARD)
# What an LMS or a browser appends to a name on a re-upload: -1, (2), " (2)".
REUPLOAD = re.compile(r"(?P<stem>.+?)(?:-\d+| ?\(\d+\))(?P<ext>\.[A-Za-z0-9]+)")
BLACKBOARD_STAMP = re.compile(r"(\d{4}-\d\d-\d\d)-(\d\d)-(\d\d)-(\d\d)")


@dataclass(frozen=True)
class LmsName:
    """A file name split by an LMS pattern.

    Attributes
    ----------
    student : str
        The login (or name) the pattern's ``student`` group matched.
    uploaded : str
        The file name as the student uploaded it (the rest of the name).
    late_mark : str or None
        Why the name says the file is late, when it does.
    submitted_at : datetime or None
        When the name says the file was handed in (naive UTC, as nbgrader
        reads times without a zone).
    """

    student: str
    uploaded: str
    late_mark: str | None = None
    submitted_at: datetime | None = None


def compile_patterns(patterns: list[str] | None) -> tuple[re.Pattern, ...]:
    """Compile ``patterns`` (or the defaults); each must have a ``student`` group."""
    compiled = []
    for text in patterns or DEFAULT_PATTERNS:
        try:
            pattern = re.compile(text)
        except re.error as error:
            raise InputError(f"--lms-pattern {text!r} is not a valid regex: {error}") from None
        if "student" not in pattern.groupindex:
            raise InputError(f"--lms-pattern {text!r} has no named group (?P<student>...)")
        compiled.append(pattern)
    return tuple(compiled)


def split_name(name: str, patterns: tuple[re.Pattern, ...]) -> LmsName | None:
    """The student, uploaded name, late mark and time of ``name``; None if no pattern matches."""
    for pattern in patterns:
        match = pattern.match(name)
        if match and match.group("student"):
            groups = match.groupdict()
            mark = groups.get("late")
            return LmsName(match.group("student"), name[match.end():] or name,
                           f"the LMS marked the file late ({mark!r} in its name)"
                           if mark else None,
                           stamp_time(groups.get("stamp")))
    return None


def stamp_time(stamp: str | None) -> datetime | None:
    """The time in a file name's stamp (Blackboard's ``2024-02-01-23-59-59``), or None."""
    if not stamp:
        return None
    text = BLACKBOARD_STAMP.sub(r"\1 \2:\3:\4", stamp)
    try:
        return parse_time(text)
    except ValueError:
        return None  # a stamp that is not a time decides nothing


def canonical_upload(uploaded: str) -> str:
    """The name a re-uploaded file stands for: ``P1_astar-1.py`` -> ``P1_astar.py``.

    Any spelling of the module the grader accepts becomes ``P1_astar.py``;
    another file loses the suffix a re-upload added (``sim_astar-2.ipynb``
    -> ``sim_astar.ipynb``).
    """
    if is_submission_name(uploaded):
        return FILENAME
    again = REUPLOAD.fullmatch(uploaded)
    return again["stem"] + again["ext"] if again else uploaded
