"""Submissions without the driver notebook: give them the released one, so nbgrader grades them.

nbgrader's autograde only grades what it finds as ``submitted/<student>/
<assignment>/*.ipynb``. A student who deletes ``sim_astar.ipynb``, or an
LMS upload of ``P1_astar.py`` alone, is skipped with one WARNING line and
the command still exits 0: no grade, no feedback, 0 in the export. Yet the
notebook is only a driver; the work is ``P1_astar.py``, and the graded
cells grade that file whatever notebook runs them (nbgrader restores the
cells from the gradebook before it runs them).

So the course config calls :func:`supply_missing_notebooks` each time
nbgrader loads it (every instructor command, ``nbgrader autograde``
included): each submission of an assignment that lacks the notebook gets a
copy of the released one, marked in its metadata (:func:`supplied_reason`),
and the instructor is told on stderr. ``astar-kit nbgrader autograde``
reads the mark and lists the student on its summary.
"""

from __future__ import annotations

import glob
import os
import re
import sys
import tempfile
from pathlib import Path

import nbformat

from .cells import NOTEBOOK, SUBMISSION

MARK = "astar_kit_supplied"  # notebook metadata key of a supplied notebook


def supplied_reason(folder: Path) -> str | None:
    """Why the notebook in the submission ``folder`` was supplied by the kit, or None."""
    try:
        notebook = nbformat.read(Path(folder) / NOTEBOOK, as_version=4)
    except (OSError, ValueError):
        return None
    reason = notebook.metadata.get(MARK)
    return reason if isinstance(reason, str) else None


def supply_missing_notebooks(config) -> list[Path]:
    """Copy the released notebook into each submission that lacks it; return the folders.

    Parameters
    ----------
    config : traitlets.config.Config
        The course's config, as far as nbgrader has read it (its
        ``CourseDirectory`` settings say where the folders are).

    Never raises: a submission it cannot complete is reported on stderr, so
    that loading the config (which every nbgrader command does) never fails
    because of one student's folder.
    """
    from nbgrader.coursedir import CourseDirectory

    coursedir = CourseDirectory(config=config)
    done = []
    for assignment, released in _released_notebooks(coursedir).items():
        for student, folder in _submissions(coursedir, assignment):
            if (folder / NOTEBOOK).exists():
                continue
            reason = _reason(folder)
            try:
                _write_supplied(released, folder, reason)
            except (OSError, ValueError) as error:
                print(f"astar-kit: ERROR: {folder}/ has no {NOTEBOOK} and the released one "
                      f"could not be added ({error}): nbgrader autograde will skip {student}",
                      file=sys.stderr)
                continue
            print(f"astar-kit: {student}, {assignment}: {reason} (in {folder}/; "
                  "docs/nbgrader.md)", file=sys.stderr)
            done.append(folder)
    return done


def _released_notebooks(coursedir) -> dict[str, Path]:
    """Assignment -> its released driver notebook, for each assignment under source/."""
    sources = glob.glob(coursedir.format_path(coursedir.source_directory, ".", "*"))
    found = {}
    for source in sorted(sources):
        assignment = os.path.basename(os.path.normpath(source))
        released = Path(coursedir.format_path(coursedir.release_directory, ".",
                                              assignment)) / NOTEBOOK
        if released.is_file():
            found[assignment] = released
    return found


def _submissions(coursedir, assignment: str) -> list[tuple[str, Path]]:
    """(student, folder) of every submission of ``assignment``."""
    pattern = coursedir.format_path(coursedir.submitted_directory, "*", glob.escape(assignment))
    # nbgrader's own way to read the student back out of a path
    student_of = re.compile(coursedir.format_path(
        coursedir.submitted_directory, "(?P<student>[^/]+)", re.escape(assignment),
        escape=True) + "$")
    found = []
    for folder in sorted(glob.glob(pattern)):
        match = student_of.match(folder)
        if os.path.isdir(folder) and match:
            found.append((match["student"], Path(folder)))
    return found


def _reason(folder: Path) -> str:
    """Why the notebook is supplied, in words for the instructor and the student.

    The file named is the one every path grades (the kit's discovery rule:
    a renamed or nested file counts), so the sentence is true of the grade.
    """
    from autograder.grade.layouts import student_folder

    found = student_folder(folder, folder.name).path
    if found is not None:
        return (f"no {NOTEBOOK} was handed in: the released one was added so that "
                f"{found.relative_to(folder).as_posix()} is graded")
    return (f"neither {NOTEBOOK} nor {SUBMISSION} was handed in: the released notebook "
            "was added so that the submission is graded (0) and gets feedback")


def _write_supplied(released: Path, folder: Path, reason: str) -> None:
    """Write the released notebook, marked with ``reason``, into ``folder`` atomically."""
    notebook = nbformat.read(released, as_version=4)
    notebook.metadata[MARK] = reason
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{NOTEBOOK}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            nbformat.write(notebook, handle)
        os.chmod(tmp, 0o644)
        os.replace(tmp, folder / NOTEBOOK)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
