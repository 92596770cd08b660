"""What the kit's graded cells explain in nbgrader's feedback: the same as feedback.md.

``nbgrader generate_feedback`` renders the autograded notebook, and in the
kit's cells that is only the score report (:mod:`.summary`). This module
gives each such cell its stub's section of the kit's feedback
(:func:`autograder.feedback.report.stub_section`: the "Fix first" entries,
each test's message with the named misconception and its chapter, the
trace tables, the pictures as embedded PNGs) as an HTML output, added by
the feedback preprocessor :class:`.preprocessors.KitFeedback`.

Where the explanation comes from matters. A graded cell's outputs were
written while the student's notebook ran in the same kernel, so a notebook
cell can make them say anything (the judge's source, say): they are never
copied into feedback. The explanation is rendered from a grading the
instructor's own process trusts: the record ``astar-kit nbgrader
autograde`` wrote for this very file (no grading needed), or else a
grading of the submitted ``P1_astar.py`` made now, in the kit's sandbox,
exactly as the cell grades it (no course secret, so the hidden worlds lie
where the cell's do).
"""

from __future__ import annotations

import atexit
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import NamedTuple

import nbformat

from autograder.feedback.report import stub_section
from autograder.grade.batch import is_done
from autograder.grade.outputs import read_record
from autograder.grade.submission import Submission
from autograder.limits import Limits
from autograder.record import GradingRecord

from .autograde import OUTPUT
from .cells import SUBMISSION
from .drivers import supplied_reason

# Records whose tests say nothing about the submission: the grader failed.
UNEXPLAINED = ("grader_error", "judge_budget")
KIT_RECORD = "the record of astar-kit nbgrader autograde"
GRADED_NOW = "a grading made now"
Grader = Callable[[Submission], GradingRecord]


def submitted_module(coursedir, assignment: str, student: str) -> Path | None:
    """Return the student's ``P1_astar.py`` as handed in, or None if there is none.

    The copy under ``submitted/`` is what the student handed in and what
    ``astar-kit nbgrader autograde`` grades; the one under ``autograded/``
    (the copy the cells graded) is the fallback, as the only one left if
    ``submitted/`` was cleared.
    """
    for directory in (coursedir.submitted_directory, coursedir.autograded_directory):
        path = Path(coursedir.format_path(directory, student, assignment)) / SUBMISSION
        if path.is_file():
            return path
    return None


def kit_record(root: Path, assignment: str, submission: Submission) -> GradingRecord | None:
    """Return the record ``astar-kit nbgrader autograde`` wrote for this very file, or None.

    Only a record of the same bytes, graded by the same rubric without a
    course secret counts: it is then the grading the gradebook holds.
    """
    out = Path(root) / OUTPUT / assignment
    if not is_done(out, submission):
        return None
    return read_record(out, submission.student)


@cache
def _workers():
    # One grading worker (with its warm probe server) for the whole
    # generate_feedback run, started on the first student who needs it.
    from autograder.grade.workers import WorkerPool

    pool = WorkerPool(1)
    atexit.register(pool.close)
    return pool


def grade_now(submission: Submission) -> GradingRecord:
    """Grade ``submission`` in a grading worker, as ``astar-kit grade`` does; return its record.

    The worker process has the batch's CPU and memory budgets, so a
    submission that makes judging expensive costs this command nothing but
    its own explanation.
    """
    record, _ = _workers().grade(submission, Limits(), "visible")
    return record


class Basis(NamedTuple):
    """What a student's cells are explained with.

    Attributes
    ----------
    record : GradingRecord or None
        The grading record; None when there is none to use.
    origin : str
        Where it came from, for the instructor's log (``KIT_RECORD`` or
        ``GRADED_NOW``), or why there is no record, in words for the student.
    """

    record: GradingRecord | None
    origin: str


def trusted_record(coursedir, assignment: str, student: str,
                   grade: Grader = grade_now) -> Basis:
    """Return the grading to explain ``student``'s cells with, or why there is none.

    Parameters
    ----------
    coursedir : nbgrader.coursedir.CourseDirectory
        The course's folders.
    assignment, student : str
        Whose feedback is being written.
    grade : callable
        Grades a Submission into a record, used when the kit wrote none for
        this file (:func:`grade_now`).
    """
    path = submitted_module(coursedir, assignment, student)
    if path is None:
        return Basis(None, f"no {SUBMISSION} of yours was found to explain")
    submission = Submission(student, path, str(path), note=supplied_reason(path.parent))
    record, origin = kit_record(Path(coursedir.root), assignment, submission), KIT_RECORD
    if record is None:
        record, origin = grade(submission), GRADED_NOW
    if record.status in UNEXPLAINED:
        return Basis(None, f"the grader could not explain it ({record.message})")
    return Basis(record, origin)


def score_note(record: GradingRecord, stub: str, score: float | None) -> str | None:
    """Say so when the cell's score differs from the grading the explanation comes from.

    The cell's score is the gradebook's (after any manual grade); a case
    that ran near its time limit can also end differently in two gradings.
    """
    graded = record.subtotal(stub)
    if score is None or abs(float(score) - graded) <= 1e-6:
        return None
    return (f"This cell's score is {float(score):g}; the grading of your `{SUBMISSION}` that "
            f"this explanation comes from gave {graded:g}. The details below are of that "
            "grading.")


def explanation(basis: Basis, stub: str, visibility: str, score: float | None,
                notes: list[str]) -> nbformat.NotebookNode:
    """Return the display output that explains the kit's cell of ``stub``.

    Parameters
    ----------
    basis : Basis
        The trusted record (:func:`trusted_record`), or why there is none;
        then the output says only that.
    stub : str
        The rubric group the cell grades.
    visibility : str
        ``"visible"`` or ``"after_published"``, as for ``astar-kit grade``.
    score : float or None
        The cell's score in the gradebook.
    notes : list of str
        Markdown notes on the whole submission, for the first of the kit's cells.
    """
    if basis.record is None:  # nothing to explain with: say why, and nothing else
        record = GradingRecord(student="")
        notes = [*notes, f"The details of this cell are missing: {basis.origin}."]
    else:
        record = basis.record
        notes = [*notes, *filter(None, [score_note(record, stub, score)])]
    return nbformat.v4.new_output("display_data", data={
        "text/html": stub_section(record, stub, visibility, notes),
        "text/plain": f"The kit's feedback on {stub}: open the HTML feedback to read it."})
