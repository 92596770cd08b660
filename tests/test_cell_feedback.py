"""The explanation of the kit's graded cells in nbgrader's feedback (fast: no nbgrader command).

``stub_section`` renders one stub's part of feedback.md as HTML;
``KitFeedback`` puts it into the graded cells, from a grading it trusts,
never from what the cell printed. The real ``nbgrader generate_feedback``
is run in test_nbgrader_cycle.py.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import io
import json
import re
from pathlib import Path

import nbformat
import pytest
from corpus.materialize import source_of
from PIL import Image
from traitlets.config import Config

from autograder.feedback.report import stub_section
from autograder.grade.outputs import RECORD, dumps
from autograder.grade.records import grade_one
from autograder.grade.submission import Submission
from autograder.judge.result import TestResult
from autograder.limits import Limits
from autograder.nbgrader import cell_feedback, cells
from autograder.nbgrader.autograde import OUTPUT
from autograder.nbgrader.cells import SUBMISSION, cell_of
from autograder.nbgrader.preprocessors import ClearStudentOutputs, HideHiddenTests, KitFeedback
from autograder.record import GradingRecord
from autograder.sandbox.pool import ServerPool

ASSIGNMENT = "hw2"
MISCONCEPTION = "came_from not updated when g improves"
FORGED = "<b>def _points_test(</b>"  # what a notebook cell could make a graded cell show


@pytest.fixture(scope="module")
def records(tmp_path_factory) -> dict[str, dict]:
    """Real records of a bug with a named misconception and of a file that does not parse."""
    folder = tmp_path_factory.mktemp("submissions")
    graded = {}
    with ServerPool(1) as pool:
        for name in ("parent_not_updated", "syntax_error"):
            path = folder / name / SUBMISSION
            path.parent.mkdir()
            path.write_text(source_of(name))
            graded[name] = grade_one(Submission(name, path, str(path)), Limits(), pool.run)
    return graded


def visible_text(fragment: str) -> str:
    """What a reader sees of ``fragment``: no style, no tags, entities decoded."""
    fragment = re.sub(r"<style>.*?</style>", " ", fragment, flags=re.S)
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", fragment)).split())


def pictures(fragment: str) -> list[Image.Image]:
    """The images embedded in ``fragment``, decoded (a broken one raises)."""
    decoded = []
    for data in re.findall(r'<img [^>]*src="data:image/png;base64,([^"]+)"', fragment):
        image = Image.open(io.BytesIO(base64.b64decode(data)))
        image.load()
        decoded.append(image)
    return decoded


def failing(record: GradingRecord, stub: str) -> list[TestResult]:
    return [t for t in record.tests if t.stub == stub and t.score < t.max_score]


# -- stub_section ------------------------------------------------------------------------

def test_a_stub_section_explains_each_failure_as_the_feedback_page_does(records):
    record = records["parent_not_updated"]
    section = stub_section(record, "solve")
    text = visible_text(section)
    assert f"{MISCONCEPTION} (Ch. 3)" in text  # in the Fix-first entry
    assert f"Likely misconception: {MISCONCEPTION} (Ch. 3 of the lesson" in text
    # the trace table, with the row where the search departs from the lesson's
    assert re.search(r"<tr>\s*<td>-&gt;</td>\s*<td>2</td>\s*<td>A</td>", section)
    for test in failing(record, "solve"):
        assert f'id="{test.name}" open' in section
        assert visible_text(test.output.split("\n\n")[0]) in text
    shots = pictures(section)
    assert shots and all(image.format == "PNG" and image.size[0] > 100 for image in shots)
    assert "is_free.inside" not in section  # another stub's test


def test_a_passing_stub_says_so_and_folds_its_tests(records):
    section = stub_section(records["parent_not_updated"], "distance")
    assert "Nothing to fix in <code>distance</code>" in section
    assert " open" not in section and section.count('class="test pass"') == 3
    assert pictures(section) == []


def test_after_published_a_hidden_test_is_pass_fail_and_points_only(records):
    record = records["parent_not_updated"]
    section = stub_section(record, "solve", "after_published")
    text = visible_text(section)
    assert MISCONCEPTION not in text and "<table>" not in section
    assert "<img" not in section
    for test in failing(record, "solve"):
        assert test.hidden
        assert visible_text(test.output.split("\n\n")[0]) not in text
        assert f"hidden test {test.name} :" in text  # listed in Fix first
    assert "shown when grades are published" in text


def test_a_syntax_error_shows_its_line(records):
    record = records["syntax_error"]
    assert record.status == "syntax_error"
    line = re.search(r"line \d+", record.message)
    assert line
    text = visible_text(stub_section(record, "is_free"))
    assert "Nothing was graded: P1_astar.py has a syntax error" in text
    assert line[0] in text


def test_a_stub_section_refuses_an_unknown_visibility(records):
    with pytest.raises(ValueError, match="visibility"):
        stub_section(records["syntax_error"], "solve", "never")


# -- where the explanation comes from ------------------------------------------------------

def course_with(tmp_path: Path, student: str, source: str,
                record: GradingRecord | None = None):
    """A course folder holding a submitted module and, optionally, the kit's record of it."""
    from nbgrader.coursedir import CourseDirectory

    submitted = tmp_path / "submitted" / student / ASSIGNMENT
    submitted.mkdir(parents=True)
    (submitted / SUBMISSION).write_text(source)
    if record is not None:
        folder = tmp_path / OUTPUT / ASSIGNMENT / student
        folder.mkdir(parents=True)
        (folder / RECORD).write_text(dumps(dataclasses.replace(record,
                                                               student=student).to_json()))
    return CourseDirectory(root=str(tmp_path))


def refuse_to_grade(submission):
    raise AssertionError(f"graded {submission.student} although the kit's record was there")


def test_the_kits_record_of_the_same_file_is_used_without_grading(tmp_path, records):
    record = records["parent_not_updated"]
    coursedir = course_with(tmp_path, "pat", source_of("parent_not_updated"), record)
    found, origin = cell_feedback.trusted_record(coursedir, ASSIGNMENT, "pat",
                                                 grade=refuse_to_grade)
    assert origin == cell_feedback.KIT_RECORD and found.tests == record.tests


def test_another_file_is_graded_afresh(tmp_path, records):
    stale = records["parent_not_updated"]  # the kit graded an earlier file
    coursedir = course_with(tmp_path, "pat", source_of("syntax_error"), stale)
    graded = []
    found, origin = cell_feedback.trusted_record(
        coursedir, ASSIGNMENT, "pat", grade=lambda s: graded.append(s) or records["syntax_error"])
    assert [s.path.read_text() for s in graded] == [source_of("syntax_error")]
    assert origin == cell_feedback.GRADED_NOW and found.status == "syntax_error"


def test_no_module_or_a_failed_grader_gives_a_reason_not_a_record(tmp_path, records):
    from nbgrader.coursedir import CourseDirectory

    found, problem = cell_feedback.trusted_record(CourseDirectory(root=str(tmp_path)),
                                                  ASSIGNMENT, "nobody", grade=refuse_to_grade)
    assert found is None and problem == f"no {SUBMISSION} of yours was found to explain"
    coursedir = course_with(tmp_path, "pat", "x = 1\n")
    failed = dataclasses.replace(records["syntax_error"], status="grader_error",
                                 message="worker died")
    found, problem = cell_feedback.trusted_record(coursedir, ASSIGNMENT, "pat",
                                                  grade=lambda s: failed)
    assert found is None and "worker died" in problem


# -- the preprocessor ---------------------------------------------------------------------

def feedback_notebook(score: float, forged: bool = True) -> nbformat.NotebookNode:
    """An autograded notebook with the kit's solve cell, as generate_feedback reads it."""
    cell = nbformat.v4.new_code_cell(
        "print('solve()')\n### BEGIN HIDDEN TESTS\nrun_the_judge()\n### END HIDDEN TESTS")
    cell.metadata["nbgrader"] = {"grade": True, "grade_id": "astar_solve", "locked": True,
                                 "points": 45.0, "schema_version": 3, "solution": False,
                                 "score": score}  # as GetGrades leaves it
    cell.outputs = [
        nbformat.v4.new_output("stream", name="stdout", text="solve: 28 / 45\n"),
        nbformat.v4.new_output("execute_result", data={"text/plain": repr(score)},
                               execution_count=1)]
    if forged:
        cell.outputs.insert(1, nbformat.v4.new_output("display_data",
                                                      data={"text/html": FORGED}))
    return nbformat.v4.new_notebook(cells=[cell])


def explain(notebook, coursedir, visibility: str = "visible") -> nbformat.NotebookNode:
    config = Config({"CourseDirectory": {"root": coursedir.root},
                     "KitFeedback": {"visibility": visibility}})
    resources = {"nbgrader": {"student": "pat", "assignment": ASSIGNMENT}}
    for preprocessor in (HideHiddenTests(), ClearStudentOutputs(), KitFeedback(config=config)):
        notebook, resources = preprocessor.preprocess(notebook, resources)
    return notebook


def test_each_kit_cell_gets_its_explanation_and_nothing_the_cell_printed(tmp_path, records):
    record = records["parent_not_updated"]
    coursedir = course_with(tmp_path, "pat", source_of("parent_not_updated"), record)
    score = record.subtotal("solve")
    (cell,) = explain(feedback_notebook(score), coursedir).cells
    assert [o.output_type for o in cell.outputs] == ["stream", "display_data", "execute_result"]
    shown = cell.outputs[1].data["text/html"]
    assert shown == stub_section(record, "solve")  # no score note: the scores agree
    assert FORGED not in json.dumps(cell.outputs) and "run_the_judge" not in cell.source
    assert cell_of("astar_solve").stub == "solve"


def test_a_score_that_differs_from_the_explained_grading_is_said(tmp_path, records):
    record = records["parent_not_updated"]
    coursedir = course_with(tmp_path, "pat", source_of("parent_not_updated"), record)
    (cell,) = explain(feedback_notebook(45.0, forged=False), coursedir, "after_published").cells
    text = visible_text(cell.outputs[1].data["text/html"])
    assert "This cell's score is 45; the grading of your P1_astar.py" in text
    assert MISCONCEPTION not in text  # and the visibility setting is followed


def test_a_cell_without_a_module_says_why_it_is_not_explained(tmp_path):
    from nbgrader.coursedir import CourseDirectory

    (cell,) = explain(feedback_notebook(0.0), CourseDirectory(root=str(tmp_path))).cells
    text = visible_text(cell.outputs[1].data["text/html"])
    assert text == f"Note: The details of this cell are missing: no {SUBMISSION} of yours " \
                   "was found to explain."


def test_cells_scored_under_another_rubric_are_not_explained_by_this_one(tmp_path, records,
                                                                        caplog):
    # The source notebook's solve cell carries other points than the rubric in
    # force (the course's rubric.toml was edited after init): a grading now
    # would contradict the cell's score, so the student is told the details
    # are missing and the instructor why.
    record = records["parent_not_updated"]
    coursedir = course_with(tmp_path, "pat", source_of("parent_not_updated"), record)
    kit = cells.grade_cells()
    edited = [dataclasses.replace(c, weights=tuple(w + 1 for w in c.weights))
              if c.stub == "solve" else c for c in kit]
    source = tmp_path / "source" / ASSIGNMENT
    source.mkdir(parents=True)
    nbformat.write(nbformat.v4.new_notebook(cells=[cells.notebook_cell(c) for c in edited]),
                   str(source / cells.NOTEBOOK))
    (cell,) = explain(feedback_notebook(record.subtotal("solve")), coursedir).cells
    text = visible_text(cell.outputs[1].data["text/html"])
    assert text == ("Note: The details of this cell are missing: the course's rubric changed "
                    "after this assignment was made (the course staff is told).")
    assert "astar_solve grades other tests or points than the rubric's" in caplog.text
    assert "astar_distance" not in caplog.text  # the cells that agree are not named
