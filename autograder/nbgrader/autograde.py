"""``astar-kit nbgrader autograde``: grade a course's submissions in parallel with the kit.

nbgrader's autograde executes each student's notebook, one after another.
This command grades what matters, each ``submitted/<student>/<assignment>/
P1_astar.py``, with the kit's batch grader (parallel, sandboxed, resumable),
then hands the scores to nbgrader, in steps:

0. :func:`use_course_rubric`: the course's ``rubric.toml`` in force, and
   the source notebook's graded cells checked against it;
1. :func:`find_submissions`: one Submission per student folder of the
   assignment (a folder without ``P1_astar.py`` still gets a row, at 0),
   noting a notebook the course config supplied (:mod:`.drivers`) and how
   late each is by the gradebook's due date (:func:`.late.lateness`);
2. :func:`autograder.grade.batch.run_batch` into
   ``<course>/astar-kit/<assignment>/`` (per-student records, results.json
   and feedback, grades.csv), plus the class summary, as ``astar-kit grade``
   writes them;
3. :func:`autograder.nbgrader.gradebook.write_scores`: the scores into the
   gradebook;
4. :func:`write_report_notebooks`: for a student nbgrader has not
   autograded, the released notebook with the kit's report in each graded
   cell, at ``autograded/<student>/<assignment>/``, where formgrader looks
   for it and ``nbgrader generate_feedback`` reads it;
5. :func:`autograder.nbgrader.gradebook.gradebook_entries`: what each
   student ended with, so that one without a grade is reported.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import nbformat

from . import summary
from .cells import COURSE_RUBRIC, NOTEBOOK, cell_of, stale_cells
from .drivers import supplied_reason
from .gradebook import (
    GradebookEntry,
    GradebookError,
    course_directory,
    gradebook_entries,
    open_gradebook,
    require_assignment,
    write_scores,
)

if TYPE_CHECKING:
    from autograder.record import GradingRecord

OUTPUT = "astar-kit"


@dataclass
class Autograded:
    """What :func:`autograde` did.

    Attributes
    ----------
    records : list of GradingRecord
        The kit's record of each student.
    reports : list of str
        The students who got a report notebook.
    out : Path
        Where the kit's results went.
    entries : dict
        Student -> what the gradebook holds for them now.
    students : list of str
        Every student with a submission folder of the assignment.
    """

    records: list[GradingRecord]
    reports: list[str]
    out: Path
    entries: dict[str, GradebookEntry]
    students: list[str]

    @property
    def ungraded(self) -> list[str]:
        """The students who handed something in but hold no full grade in the gradebook."""
        return sorted(s for s in self.students
                      if s not in self.entries or not self.entries[s].scored)


def submission_folders(coursedir, assignment: str) -> dict[str, Path]:
    """Student -> their ``submitted/<student>/<assignment>/`` folder, for those who have one."""
    submitted = Path(coursedir.root) / coursedir.submitted_directory
    students = sorted(p.name for p in submitted.iterdir() if p.is_dir()) \
        if submitted.is_dir() else []
    folders = {student: Path(coursedir.format_path(coursedir.submitted_directory, student,
                                                   assignment)) for student in students}
    return {student: folder for student, folder in folders.items() if folder.is_dir()}


def course_rubric_problem(coursedir, assignment: str) -> str | None:
    """Put the course's ``rubric.toml`` in force if it has one; return why it cannot grade, or None.

    It cannot when the file is not a usable rubric, or when the source
    notebook's graded cells were written under another rubric (their points
    would not be the ones the kit records).
    """
    from autograder.judge.rubric_file import RubricError, use_rubric

    rubric = Path(coursedir.root) / COURSE_RUBRIC
    if rubric.is_file():
        try:
            use_rubric(rubric)
        except RubricError as error:
            return str(error)
    source = Path(coursedir.format_path(coursedir.source_directory, ".", assignment)) / NOTEBOOK
    stale = stale_cells(nbformat.read(source, as_version=4)) if source.is_file() else []
    if not stale:
        return None
    which = str(rubric) if rubric.is_file() else \
        f"the kit's rubric (the course has no {COURSE_RUBRIC})"
    return (f"the graded cells of {source} were not written with {which}: "
            f"{'; '.join(stale)}. Rewrite them with `astar-kit nbgrader init --force"
            f"{' --rubric ' + str(rubric) if rubric.is_file() else ''}`, then `nbgrader "
            f"generate_assignment {assignment} --force`")


def use_course_rubric(coursedir, assignment: str) -> None:
    """Grade with the course's ``rubric.toml`` if it has one, and check its cells agree.

    Raises
    ------
    GradebookError
        With :func:`course_rubric_problem`'s reason, when there is one.
    """
    problem = course_rubric_problem(coursedir, assignment)
    if problem:
        raise GradebookError(problem)


def find_submissions(coursedir, assignment: str, late: dict | None = None) -> list:
    """Return a Submission for each student folder of ``assignment`` under ``submitted/``.

    ``late`` maps a student to their lateness (:func:`.late.lateness`).
    """
    from autograder.grade.layouts import student_folder

    late = late or {}
    found = []
    for student, folder in submission_folders(coursedir, assignment).items():
        # The same rule as astar-kit grade and Gradescope: the shallowest
        # P1_astar.py (or a renamed file that defines class AStar).
        submission = student_folder(folder, student)
        supplied = supplied_reason(folder) if submission.path is not None else None
        notes = [n for n in (submission.note, supplied) if n]
        found.append(replace(submission, note="; ".join(notes) or None,
                             late=late.get(student)))
    return found


def read_lateness(coursedir, assignment: str) -> dict:
    """Student -> how late, for each late submission of ``assignment`` (gradebook's due date)."""
    from .late import lateness

    students = list(submission_folders(coursedir, assignment))
    with open_gradebook(coursedir) as gradebook:
        return lateness(coursedir, gradebook, assignment, students)


def report_notebook(released: nbformat.NotebookNode,
                    record: GradingRecord) -> nbformat.NotebookNode:
    """Return the released notebook with the kit's report of ``record`` in each graded cell."""
    notebook = nbformat.from_dict(released)
    tests = {test.name: test for test in record.tests}
    for index, cell in enumerate(notebook.cells, start=1):
        kit = cell_of(cell.get("metadata", {}).get("nbgrader", {}).get("grade_id", ""))
        if kit is None or cell.cell_type != "code":
            continue
        lines = [summary.Line(name, float(tests[name].score), float(tests[name].max_score))
                 for name in kit.tests if name in tests]
        score = round(sum(line.score for line in lines), 4)
        report = "\n".join(summary.render(kit.stub, lines, record.status)) + "\n"
        cell.outputs = [
            nbformat.v4.new_output("stream", name="stdout", text=report),
            nbformat.v4.new_output("execute_result", data={"text/plain": repr(score)},
                                   execution_count=index),
        ]
        cell.execution_count = index
    return notebook


def write_report_notebooks(coursedir, assignment: str,
                           records: list[GradingRecord]) -> list[str]:
    """Write a report notebook for each student nbgrader has not autograded; return them.

    A notebook nbgrader already wrote is kept: it is the record of what
    nbgrader ran.
    """
    released_path = Path(coursedir.format_path(coursedir.release_directory, ".", assignment))
    released_path = released_path / NOTEBOOK
    if not released_path.is_file():
        return []
    released = nbformat.read(released_path, as_version=4)
    written = []
    for record in records:
        folder = Path(coursedir.format_path(coursedir.autograded_directory, record.student,
                                            assignment))
        target = folder / NOTEBOOK
        if target.exists():
            continue
        folder.mkdir(parents=True, exist_ok=True)
        nbformat.write(report_notebook(released, record), str(target))
        os.chmod(target, 0o644)
        written.append(record.student)
    return written


def autograde(course_dir: Path, assignment: str, jobs: int, force: bool = False,
              progress=None) -> Autograded:
    """Grade every submission of ``assignment`` and write the gradebook.

    Raises
    ------
    GradebookError
        Before anything is graded, if the gradebook cannot take the scores
        or the course's rubric cannot be used.
    """
    from autograder.grade.batch import run_batch
    from autograder.grade.report import write_summary

    coursedir = course_directory(course_dir)
    root = Path(coursedir.root)
    use_course_rubric(coursedir, assignment)
    require_assignment(root, assignment)
    submissions = find_submissions(coursedir, assignment, read_lateness(coursedir, assignment))
    out = root / OUTPUT / assignment
    records = run_batch(submissions, out, jobs, force, progress=progress)
    write_summary(out, records)
    write_scores(root, assignment, records)
    reports = write_report_notebooks(coursedir, assignment, records)
    students = [s.student for s in submissions]
    return Autograded(records, reports, out, gradebook_entries(root, assignment, students),
                      students)
