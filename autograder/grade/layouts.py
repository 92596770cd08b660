"""The folder layouts discovery understands, one function each.

- a student folder: ``P1_astar.py`` anywhere inside (the shallowest wins);
- an nbgrader tree: ``submitted/<student>/<assignment>/P1_astar.py`` (or the
  course folder that holds ``submitted/``); the student id is the nbgrader
  student folder;
- a class folder: student folders, LMS-renamed files (:mod:`.lms`) and single
  ``.py`` files side by side.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

from autograder.late import parse_time

from .lms import LmsName, split_name
from .submission import (
    FILENAME,
    IGNORED_DIRS,
    MAX_SOURCE_BYTES,
    InputError,
    Submission,
    is_submission_name,
)
from .submission import safe_id as _safe_id

TIMESTAMP = "timestamp.txt"  # nbgrader's collect writes the submission time here
SHOWN_FILES = 6  # how many of a student's files a "no P1_astar.py" message lists
DEFINES_ASTAR = re.compile(rb"^class[ \t]+AStar\b", re.MULTILINE)


@dataclass
class Layout:
    """The options that steer discovery, and what it had to skip.

    Attributes
    ----------
    patterns : tuple of re.Pattern
        LMS file-name patterns.
    assignment : str or None
        The nbgrader assignment to grade; None picks the only one there is.
    warnings : list of str
        Skipped files and members, for the instructor.
    """

    patterns: tuple[re.Pattern, ...]
    assignment: str | None = None
    warnings: list[str] = field(default_factory=list)


def single_file(path: Path, layout: Layout) -> Submission:
    """A ``.py`` given by itself: the LMS login, the folder name or the stem is the id."""
    lms = split_name(path.name, layout.patterns)
    if lms is not None:
        return _from_lms(Submission(_safe_id(lms.student), path, str(path)), lms)
    name = path.parent.resolve().name if is_submission_name(path.name) else path.stem
    return Submission(_safe_id(name or path.stem), path, str(path))


def from_folder(path: Path, layout: Layout, top: bool = False,
                label: str | None = None) -> list[Submission]:
    """Every submission in the folder ``path``, whichever layout it has.

    ``label`` names the folder when its own name means nothing (a zip's
    scratch folder): a lone student folder is then named after the label.
    """
    if _files(path, is_submission_name):
        return [student_folder(path, _safe_id(Path(label).stem if label else
                                              path.resolve().name))]
    if _is_nbgrader_course(path, layout):
        return nbgrader_tree(path / "submitted", layout)
    if _is_nbgrader_tree(path, layout):
        return nbgrader_tree(path, layout)
    found = class_folder(path, layout)
    if not found and top:
        raise InputError(f"{label or path}: empty folder, no submissions in it")
    return found


def student_folder(folder: Path, student: str) -> Submission:
    """One student's folder: the shallowest ``P1_astar.py`` in it, or why there is none."""
    candidates = sorted(_walk(folder, is_submission_name),
                        key=lambda p: (len(p.parts), p.name != FILENAME, str(p)))
    if not candidates:
        return _defining_astar(folder, student)
    chosen, others = candidates[0], candidates[1:]
    note = None
    if others:
        note = (f"graded {chosen.relative_to(folder)}; also found "
                f"{', '.join(str(p.relative_to(folder)) for p in others)}")
    return Submission(student, chosen, str(chosen), note=note)


def _defining_astar(folder: Path, student: str) -> Submission:
    """A folder without P1_astar.py: the .py file that defines ``class AStar``, if any.

    Students rename the file (``P1_astar_final.py``, ``astar.py``, a hidden
    ``.py.py``); the code is what counts. Among several, a name that says
    astar wins, then the shallowest. The file is only read, never run.
    """
    found = [p for p in _walk(folder, lambda name: name.lower().endswith(".py"))
             if _defines_astar(p)]
    if not found:
        return Submission(student, None, str(folder), _why_nothing(folder))
    found.sort(key=lambda p: ("astar" not in p.name.lower(), len(p.parts), str(p)))
    chosen, others = found[0], found[1:]
    note = (f"no {FILENAME} in the folder; graded {chosen.relative_to(folder)}, which "
            "defines class AStar")
    if others:
        note += f" (so do {', '.join(str(p.relative_to(folder)) for p in others)})"
    return Submission(student, chosen, str(chosen), note=note)


def _defines_astar(path: Path) -> bool:
    try:
        if path.stat().st_size > MAX_SOURCE_BYTES:
            return False
        return DEFINES_ASTAR.search(path.read_bytes()) is not None
    except OSError:
        return False


def nbgrader_tree(submitted: Path, layout: Layout) -> list[Submission]:
    """``submitted/<student>/<assignment>/``: one row per nbgrader student."""
    students = _dirs(submitted)
    if not students:
        raise InputError(f"{submitted}: an nbgrader submitted/ folder with no student in it")
    assignment = layout.assignment or _only_assignment(submitted, students)
    found = []
    for folder in students:
        student = _safe_id(folder.name)
        target = folder / assignment
        if target.is_dir():
            found.append(_with_timestamp(student_folder(target, student), target, layout))
        else:
            has = ", ".join(p.name for p in _dirs(folder)) or "nothing"
            found.append(Submission(student, None, str(folder),
                                    f"no submission of {assignment} (the nbgrader folder "
                                    f"{folder.name}/ holds: {has})"))
    return found


def class_folder(path: Path, layout: Layout) -> list[Submission]:
    """Student folders, LMS-renamed files and single ``.py`` files side by side."""
    found = [student_folder(child, _safe_id(child.name)) for child in _dirs(path)]
    lms: dict[str, list[tuple[Path, LmsName]]] = {}
    for file in _files(path, lambda name: True):
        name = split_name(file.name, layout.patterns)
        if name is not None:
            lms.setdefault(_safe_id(name.student), []).append((file, name))
        elif file.suffix == ".py":
            found.append(single_file(file, layout))
        else:
            layout.warnings.append(f"ignored {file}: not a submission")
    for student, entries in lms.items():
        found.extend(_lms_student(student, entries))
    return found


def _lms_student(student: str, entries: list[tuple[Path, LmsName]]) -> list[Submission]:
    graded = [(file, name) for file, name in entries if is_submission_name(name.uploaded)]
    if graded:
        return [_from_lms(Submission(student, file, str(file)), name) for file, name in graded]
    uploaded = ", ".join(sorted(name.uploaded for _, name in entries))
    return [Submission(student, None, str(entries[0][0].parent),
                       f"no {FILENAME} among the files of {student} in the download "
                       f"(uploaded: {uploaded})")]


def _from_lms(submission: Submission, name: LmsName) -> Submission:
    """``submission`` with what its LMS file name says about when it came."""
    return replace(submission, submitted_at=name.submitted_at,
                   time_source="the time in its file name" if name.submitted_at else None,
                   late_mark=name.late_mark)


def _with_timestamp(submission: Submission, folder: Path, layout: Layout) -> Submission:
    """``submission`` with the time nbgrader's collect wrote next to it, if any."""
    stamp = folder / TIMESTAMP
    if not stamp.is_file():
        return submission
    try:
        moment = parse_time(stamp.read_text(encoding="utf-8", errors="replace"))
    except (OSError, ValueError) as error:
        layout.warnings.append(f"ignored {stamp}: {error}")
        return submission
    return replace(submission, submitted_at=moment, time_source=f"nbgrader's {TIMESTAMP}")


def _only_assignment(submitted: Path, students: list[Path]) -> str:
    names = sorted({child.name for folder in students for child in _dirs(folder)})
    if len(names) == 1:
        return names[0]
    if not names:
        raise InputError(f"{submitted}: no assignment folder under any student")
    raise InputError(f"{submitted} holds several assignments ({', '.join(names)}): "
                     f"pick one with --assignment NAME")


def _is_nbgrader_course(path: Path, layout: Layout) -> bool:
    return (path / "submitted").is_dir() and (
        (path / "nbgrader_config.py").is_file() or layout.assignment is not None)


def _is_nbgrader_tree(path: Path, layout: Layout) -> bool:
    """``submitted/``, or student folders holding nbgrader's timestamp.txt files."""
    if path.name == "submitted" or layout.assignment is not None:
        return True
    return any((sub / TIMESTAMP).is_file()
               for student in _dirs(path) for sub in _dirs(student))


def _why_nothing(folder: Path) -> str:
    files = sorted(str(p.relative_to(folder)) for p in _walk(folder, lambda name: True))
    if not files:
        return f"the folder {folder.name}/ is empty"
    shown = ", ".join(files[:SHOWN_FILES]) + (", ..." if len(files) > SHOWN_FILES else "")
    return f"no {FILENAME} in the folder {folder.name}/ (it holds: {shown})"


def _walk(folder: Path, keep) -> list[Path]:
    """Files under ``folder`` whose name passes ``keep``, outside ignored folders."""
    return [p for p in folder.rglob("*")
            if p.is_file() and keep(p.name) and not _ignored(p.relative_to(folder))]


def _ignored(relative: Path) -> bool:
    # Dot-files (.DS_Store, ._* AppleDouble twins) are the OS's, not the student's.
    return any(part in IGNORED_DIRS or part.startswith(".") for part in relative.parts)


def _dirs(path: Path) -> list[Path]:
    return sorted(p for p in path.iterdir() if p.is_dir() and p.name not in IGNORED_DIRS
                  and not p.name.startswith("."))


def _files(path: Path, keep) -> list[Path]:
    return sorted(p for p in path.iterdir() if p.is_file() and keep(p.name)
                  and not p.name.startswith("."))
