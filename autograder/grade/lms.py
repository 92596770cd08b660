"""File names of LMS bulk downloads: which student a renamed file belongs to.

An LMS "download all submissions" renames every file after its student. A
pattern is a regex matched at the start of the file name, with a named group
``student``; what follows the match is the name the student uploaded (which
must then be ``P1_astar.py``, or ``P1_astar-1.py`` and the like, to be graded).
The defaults (``--lms-pattern`` replaces them):

=============  ====================================================================
Canvas         ``<login>_<id>_<subid>_P1_astar.py``, ``<login>_LATE_<id>_<subid>_...``
Moodle         ``<Full Name>_<id>_assignsubmission_file_P1_astar.py``
Blackboard     ``<Assignment>_<login>_attempt_<YYYY-MM-DD-hh-mm-ss>_P1_astar.py``
=============  ====================================================================
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .submission import InputError

DEFAULT_PATTERNS = (
    r"(?P<student>.+?)_(?:LATE_)?(?P<id>\d+)_(?P<subid>\d+)_",
    r"(?P<student>.+?)_(?P<id>\d+)_assignsubmission_file_",
    r".+?_(?P<student>[^_]+)_attempt_(?P<stamp>\d{4}(?:-\d\d){5})_",
)


@dataclass(frozen=True)
class LmsName:
    """A file name split by an LMS pattern.

    Attributes
    ----------
    student : str
        The login (or name) the pattern's ``student`` group matched.
    uploaded : str
        The file name as the student uploaded it (the rest of the name).
    """

    student: str
    uploaded: str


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
    """The student and uploaded name of ``name``, or None if no pattern matches."""
    for pattern in patterns:
        match = pattern.match(name)
        if match and match.group("student"):
            return LmsName(match.group("student"), name[match.end():] or name)
    return None
