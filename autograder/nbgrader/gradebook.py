"""Write the kit's scores into an nbgrader course's gradebook, with nbgrader's own API.

nbgrader's autograde runs one notebook at a time; the kit grades a class in
parallel. :func:`write_scores` puts the kit's per-test results into the
gradebook so that formgrader, ``nbgrader generate_feedback`` and
``nbgrader export`` show them as if nbgrader had autograded:

1. :func:`course_directory` reads the course's ``nbgrader_config.py`` for
   its database and course id (whatever the instructor configured);
2. :func:`kit_cells` finds the kit's graded cells of the assignment in the
   gradebook (put there by ``nbgrader generate_assignment``) and checks
   their points against the rubric;
3. :func:`cell_scores` takes a record's subtotal per cell;
4. :func:`ensure_submission` creates the student and the submission if
   needed (``add_submission`` mirrors every notebook and grade cell, so no
   nbgrader autograde has to run first);
5. each grade gets ``auto_score`` and ``needs_manual_grade = False`` (a new
   Grade row needs manual grading by default);
6. each notebook gets the late penalty of the course's late plugin
   (:func:`autograder.nbgrader.late.assign_late_penalties`), as nbgrader's
   autograde would give it.

:func:`gradebook_entries` reads back what a student ended with, so the
command can say who has no grade.

``nbgrader autograde --force`` run later replaces these ``auto_score`` values
with its own; run ``astar-kit nbgrader autograde`` again after it.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .cells import cell_of

if TYPE_CHECKING:
    from autograder.record import GradingRecord
from .course import CONFIG


class GradebookError(Exception):
    """The gradebook cannot take the kit's scores."""


@dataclass(frozen=True)
class KitCell:
    """A graded cell of the kit as the gradebook knows it."""

    grade_id: str
    stub: str
    notebook: str
    max_score: float


def course_config(course_dir: Path):
    """Return the course's config, read from its ``nbgrader_config.py`` as nbgrader reads it.

    Raises
    ------
    GradebookError
        If the course has no ``nbgrader_config.py``.
    """
    from traitlets.config.loader import PyFileConfigLoader

    course_dir = Path(course_dir).resolve()
    if not (course_dir / CONFIG).is_file():
        raise GradebookError(f"{course_dir / CONFIG} is missing: not an nbgrader course "
                             "(write one with `astar-kit nbgrader init`)")
    config = PyFileConfigLoader(CONFIG, path=str(course_dir)).load_config()
    if "root" not in config.get("CourseDirectory", {}):
        config.CourseDirectory.root = str(course_dir)
    return config


def course_directory(course_dir: Path, config=None):
    """Return nbgrader's ``CourseDirectory`` of the course, configured by its config file.

    ``config`` is the course's config when the caller has read it already.

    Raises
    ------
    GradebookError
        If the course has no ``nbgrader_config.py``.
    """
    from nbgrader.coursedir import CourseDirectory

    return CourseDirectory(config=config or course_config(course_dir))


def kit_cells(gradebook, assignment: str) -> list[KitCell]:
    """Return the kit's graded cells of ``assignment`` in the gradebook.

    Raises
    ------
    GradebookError
        If the assignment is not in the gradebook, holds none of the kit's
        cells, or a cell's points differ from the rubric's.
    """
    from nbgrader.api import MissingEntry

    try:
        found = gradebook.find_assignment(assignment)
    except MissingEntry:
        raise GradebookError(f"the gradebook has no assignment {assignment!r}: run "
                             f"`nbgrader generate_assignment {assignment}` first") from None
    cells = []
    for notebook in found.notebooks:
        for grade_cell in notebook.grade_cells:
            kit = cell_of(grade_cell.name)
            if kit is None:
                continue
            if abs(grade_cell.max_score - kit.points) > 1e-9:
                raise GradebookError(
                    f"cell {grade_cell.name} of {notebook.name} is worth "
                    f"{grade_cell.max_score:g} points in the gradebook but {kit.points:g} in "
                    "the rubric in force (the course's rubric.toml, or the kit's without "
                    "one): it changed since the assignment was generated. Rewrite the "
                    "course with `astar-kit nbgrader init --force --rubric rubric.toml` "
                    "(no --rubric for the kit's), then `nbgrader generate_assignment "
                    f"{assignment} --force`")
            cells.append(KitCell(grade_cell.name, kit.stub, notebook.name, grade_cell.max_score))
    if not cells:
        raise GradebookError(f"assignment {assignment!r} has none of the kit's graded cells")
    return cells


def cell_scores(record: GradingRecord, cells: Iterable[KitCell]) -> dict[str, float]:
    """Return grade id -> the record's subtotal of that cell's stub, clamped to its points.

    Raises
    ------
    GradebookError
        If the record's tests of a cell are worth other points than the cell.
    """
    scores = {}
    for cell in cells:
        score, maximum = float(record.subtotal(cell.stub)), float(record.max_of(cell.stub))
        if abs(maximum - cell.max_score) > 1e-9:
            raise GradebookError(f"{record.student}: the tests of {cell.stub} are worth "
                                 f"{maximum:g} points in the record but the cell "
                                 f"{cell.grade_id} is worth {cell.max_score:g}")
        scores[cell.grade_id] = round(min(max(score, 0.0), cell.max_score), 4)
    return scores


def ensure_submission(gradebook, assignment: str, student: str, timestamp=None):
    """Return the student's submission of ``assignment``, creating student and submission."""
    from nbgrader.api import MissingEntry
    from sqlalchemy.exc import SAWarning

    gradebook.update_or_create_student(student)
    try:
        submission = gradebook.find_submission(assignment, student)
    except MissingEntry:
        extra = {"timestamp": timestamp} if timestamp is not None else {}
        # add_submission builds its rows before adding them to the session,
        # and SQLAlchemy warns about it (nbgrader's own autograde too):
        # noise, not a problem of this course.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SAWarning)
            return gradebook.add_submission(assignment, student, **extra)
    if timestamp is not None:
        submission.timestamp = timestamp
    return submission


def write_scores(course_dir: Path, assignment: str,
                 records: Iterable[GradingRecord]) -> list[str]:
    """Write the kit's scores of ``records`` into the course's gradebook.

    Parameters
    ----------
    course_dir : Path
        The nbgrader course (holding ``nbgrader_config.py``).
    assignment : str
        The assignment id.
    records : iterable of GradingRecord
        The batch's records (``<student>/grading.json``).

    Returns
    -------
    list of str
        The students written, in order.

    Raises
    ------
    GradebookError
        If the gradebook does not hold the assignment's kit cells, or a
        record does not fit them; nothing is written then.
    """
    from .late import assign_late_penalties

    config = course_config(course_dir)
    coursedir = course_directory(course_dir, config)
    with open_gradebook(coursedir) as gradebook:
        cells = kit_cells(gradebook, assignment)
        # Every record is checked before the first write (nbgrader's API
        # commits as it creates students and submissions).
        scores = {record.student: cell_scores(record, cells) for record in records}
        for student, cell_score in scores.items():
            ensure_submission(gradebook, assignment, student,
                              _submitted_timestamp(coursedir, assignment, student))
            for cell in cells:
                grade = gradebook.find_grade(cell.grade_id, cell.notebook, assignment, student)
                grade.auto_score = cell_score[cell.grade_id]
                grade.needs_manual_grade = False
        gradebook.db.commit()  # the penalties are a share of the scores just written
        for student in scores:
            assign_late_penalties(config, gradebook, assignment, student)
        gradebook.db.commit()
    return list(scores)


@dataclass(frozen=True)
class GradebookEntry:
    """What the gradebook holds for one student's submission of an assignment.

    Attributes
    ----------
    scored : bool
        Whether every one of the kit's cells has a score.
    score : float
        The total before any penalty.
    penalty : float
        The late penalty.
    seconds_late : float
        nbgrader's ``total_seconds_late``.
    """

    scored: bool
    score: float
    penalty: float
    seconds_late: float


def gradebook_entries(course_dir: Path, assignment: str,
                      students: Iterable[str]) -> dict[str, GradebookEntry]:
    """Student -> their entry, for each of ``students`` the gradebook has a submission of."""
    from nbgrader.api import MissingEntry

    entries = {}
    with open_gradebook(course_directory(course_dir)) as gradebook:
        cells = kit_cells(gradebook, assignment)
        for student in students:
            try:
                submission = gradebook.find_submission(assignment, student)
            except MissingEntry:
                continue
            scored = all(_has_score(gradebook, cell, assignment, student) for cell in cells)
            entries[student] = GradebookEntry(scored, submission.score,
                                              submission.late_submission_penalty,
                                              submission.total_seconds_late)
    return entries


def _has_score(gradebook, cell: KitCell, assignment: str, student: str) -> bool:
    from nbgrader.api import MissingEntry

    try:
        grade = gradebook.find_grade(cell.grade_id, cell.notebook, assignment, student)
    except MissingEntry:
        return False
    return grade.score is not None


def require_assignment(course_dir: Path, assignment: str) -> list[KitCell]:
    """Return the kit's cells of ``assignment``, checking the gradebook can take scores.

    Called before grading, so that a course nbgrader has not generated
    fails in a second, not after the whole class was graded.

    Raises
    ------
    GradebookError
        As :func:`kit_cells`, or if there is no gradebook yet.
    """
    with open_gradebook(course_directory(course_dir)) as gradebook:
        return kit_cells(gradebook, assignment)


@contextmanager
def open_gradebook(coursedir):
    """Open the course's gradebook, which ``nbgrader generate_assignment`` created.

    Raises
    ------
    GradebookError
        If the gradebook is an SQLite file that does not exist yet.
    """
    from nbgrader.api import Gradebook

    prefix = "sqlite:///"
    if coursedir.db_url.startswith(prefix) and not Path(coursedir.db_url[len(prefix):]).exists():
        raise GradebookError(f"no gradebook at {coursedir.db_url[len(prefix):]}: run "
                             "`nbgrader generate_assignment` first")
    # Checked here because opening a missing SQLite gradebook would create
    # an empty one (running the `alembic` command, which may not be on PATH)
    # only to find no assignment in it.
    with Gradebook(coursedir.db_url, coursedir.course_id) as gradebook:
        yield gradebook


def _submitted_timestamp(coursedir, assignment: str, student: str):
    # collect writes the submission time next to the files; the gradebook
    # needs it for late penalties and shows it in formgrader.
    folder = coursedir.format_path(coursedir.submitted_directory, student, assignment)
    return coursedir.get_existing_timestamp(folder)
