"""nbgrader preprocessors of the course: feedback filters, and a quieter OverwriteCells.

nbgrader's own feedback shows the autograded notebook as it ran: the full
source of hidden tests (restored at autograde) and their outputs, whose
tracebacks quote hidden lines. Its ``ClearHiddenTests`` removes the
source only. The course config therefore runs, after ``GetGrades`` (which
reads the scores from the gradebook first, so nothing here changes a
score):

1. :class:`HideHiddenTests`: hidden regions out of every cell; in the
   kit's graded cells, only the report of :mod:`.summary`, rebuilt from
   its numbers, survives of the outputs;
2. :class:`ClearStudentOutputs`: no outputs of ungraded code cells, because
   during autograde a student's cell runs next to the kit and could print
   the hidden tests' sources into its own output;
3. :class:`KitFeedback`: in each of the kit's graded cells, between the
   report and the score, the stub's section of the kit's feedback, rendered
   from a grading the instructor's process made or trusts
   (:mod:`.cell_feedback`), never from what the cell printed.

Autograde's sanitizing step uses :class:`QuietOverwriteCells` in place of
nbgrader's ``OverwriteCells``: the same restoring of every locked cell, but
no "checksum has changed" warning for a cell handed in exactly as it was
released (its hidden tests are missing by design), so the warnings that
remain are the cells a student did change.
"""

from __future__ import annotations

import nbformat
from nbgrader import utils
from nbgrader.preprocessors import ClearHiddenTests, NbGraderPreprocessor, OverwriteCells
from traitlets import Enum, List

from autograder.feedback import VISIBILITIES

from . import summary
from .cells import cell_of

# The HTML exporter configures display_data_priority for every nbconvert
# class; nbgrader's preprocessors declare the trait without config=True, so
# traitlets warns "not recognized" for each one that lacks it (nbgrader's
# GetGrades declares it configurable for the same reason). Unused here.
_DISPLAY_PRIORITY = ["text/html", "application/pdf", "text/latex", "image/svg+xml",
                     "image/png", "image/jpeg", "text/plain"]


class HideHiddenTests(ClearHiddenTests):
    """Remove hidden test regions, and what the kit's graded cells printed beyond their report.

    Unlike ``ClearHiddenTests`` it never raises for a hidden region in an
    ungraded cell: in feedback such a region was written by the student,
    and failing would cost them their feedback.
    """

    display_data_priority = List(_DISPLAY_PRIORITY).tag(config=True)

    def preprocess_cell(self, cell, resources, cell_index):
        if cell.cell_type not in ("code", "markdown"):
            return cell, resources
        try:
            had_hidden = self._remove_hidden_test_region(cell)
        except RuntimeError:  # an unbalanced or nested marker: keep none of the text
            cell.source, had_hidden = "", True
        if cell.cell_type == "code" and (had_hidden or _kit_cell(cell)):
            cell.outputs = sanitized_outputs(cell)
        return cell, resources


def _kit_cell(cell):
    """Return the kit's graded cell that ``cell`` is, or None."""
    if not utils.is_grade(cell):
        return None
    return cell_of(cell.metadata["nbgrader"].get("grade_id", ""))


def sanitized_outputs(cell) -> list:
    """Return the outputs of a graded cell that may reach the student.

    The report of the kit's cell (parsed and rebuilt), then, in place of
    an error, a fixed sentence, then the score (a plain float). Any other
    output is dropped: stderr, rich displays, tracebacks (they quote hidden
    lines). The stdout chunks are joined before parsing, because the kernel
    may split a line between two of them.
    """
    kit_cell = _kit_cell(cell)
    outputs = cell.get("outputs", [])
    stdout = "".join(_text(o.get("text", "")) for o in outputs
                     if o.output_type == "stream" and o.get("name") == "stdout")
    kept = []
    report = summary.sanitize(stdout, kit_cell.stub, kit_cell.tests) if kit_cell else ""
    if report:
        kept.append(nbformat.v4.new_output("stream", name="stdout", text=report))
    if any(o.output_type == "error" for o in outputs):
        kept.append(nbformat.v4.new_output(
            "error", ename="Error", evalue="",
            traceback=["This autograded cell failed while it ran, so it scored 0 "
                       "(the details belong to hidden tests)."]))
    for output in outputs:
        score = _score(output) if output.output_type == "execute_result" else None
        if score is not None:
            kept.append(nbformat.v4.new_output(
                "execute_result", data={"text/plain": summary.number(score)},
                execution_count=output.get("execution_count")))
    return kept


def _text(value) -> str:
    return "".join(value) if isinstance(value, list) else value


def _score(output) -> float | None:
    text = _text(output.get("data", {}).get("text/plain", ""))
    try:
        value = float(text)
    except ValueError:
        return None
    return value if value == value else None  # NaN is not a score


class ClearStudentOutputs(NbGraderPreprocessor):
    """Clear the outputs of every ungraded code cell.

    Students saw those outputs when they ran their notebook; in feedback
    they would also be a channel out of the grading machine, where a cell
    can import the kit and print its hidden tests.
    """

    display_data_priority = List(_DISPLAY_PRIORITY).tag(config=True)

    def preprocess_cell(self, cell, resources, cell_index):
        if cell.cell_type == "code" and not utils.is_grade(cell):
            cell.outputs = []
            cell.execution_count = None
        return cell, resources


class KitFeedback(NbGraderPreprocessor):
    """Explain each of the kit's graded cells as feedback.md explains its stub.

    Runs after :class:`HideHiddenTests`, which has left each kit cell its
    report and score only. Each gets the stub's section of the kit's
    feedback as an HTML output, just before its score; the first also gets
    the notes on the whole submission (a supplied notebook, a constructor
    that changed given state). The section comes from a trusted grading of
    the student's ``P1_astar.py`` (:func:`.cell_feedback.trusted_record`):
    the record of ``astar-kit nbgrader autograde`` for that very file, or a
    grading made now, so each student costs one grading unless the kit
    graded them.
    """

    display_data_priority = List(_DISPLAY_PRIORITY).tag(config=True)
    visibility = Enum(VISIBILITIES, default_value="visible", help=(
        "Hidden tests in the feedback: 'visible' shows their messages, as "
        "`astar-kit grade` does by default; 'after_published' shows them "
        "by name, points and pass/fail only, until you regenerate the "
        "feedback with 'visible'.")).tag(config=True)

    def preprocess(self, nb, resources):
        # Imported here: the course config imports this module for every
        # nbgrader command, and the feedback's pictures need matplotlib.
        from nbgrader.coursedir import CourseDirectory

        from . import cell_feedback
        from .autograde import course_rubric_problem

        grading = resources["nbgrader"]
        who = f"{grading['student']}, {grading['assignment']}"
        coursedir = CourseDirectory(parent=self)
        problem = course_rubric_problem(coursedir, grading["assignment"])
        if problem:
            # The cells were scored under other points than a grading now
            # would give: explaining them from it would contradict the score.
            self.log.error("%s: the kit's cells are not explained: %s", who, problem)
            self._basis = cell_feedback.Basis(
                None, "the course's rubric changed after this assignment was made "
                      "(the course staff is told)")
        else:
            self._basis = cell_feedback.trusted_record(coursedir, grading["assignment"],
                                                       grading["student"])
        record, origin = self._basis
        if record is None and not problem:
            self.log.warning("%s: the kit's cells are not explained: %s", who, origin)
        else:
            self.log.info("%s: the kit's cells explained from %s", who, origin)
        self._notes = list(record.notes) if record else []
        return super().preprocess(nb, resources)

    def preprocess_cell(self, cell, resources, cell_index):
        from . import cell_feedback

        kit_cell = _kit_cell(cell) if cell.cell_type == "code" else None
        if kit_cell is None:
            return cell, resources
        output = cell_feedback.explanation(self._basis, kit_cell.stub, self.visibility,
                                           cell.metadata["nbgrader"].get("score"), self._notes)
        self._notes = []  # the submission's notes go with the first kit cell only
        outputs = cell.get("outputs", [])
        at = next((i for i, o in enumerate(outputs) if o.output_type == "execute_result"),
                  len(outputs))
        cell.outputs = [*outputs[:at], output, *outputs[at:]]
        return cell, resources


class QuietOverwriteCells(OverwriteCells):
    """nbgrader's OverwriteCells, silent about the checksum of a cell handed in as released.

    Every released graded cell lacks its hidden tests, so nbgrader reports
    its checksum as changed for every student and every cell: noise that
    hides the one warning worth reading, a cell the student edited. That
    report is kept (and the cell restored, as before); only a cell whose
    source is the released one, the source cell with its hidden tests
    removed, is logged at debug level instead.
    """

    def preprocess_cell(self, cell, resources, cell_index):
        self._handed_in = cell.source  # what report_change compares, before it is restored
        return super().preprocess_cell(cell, resources, cell_index)

    def report_change(self, name, attr, old, new) -> None:
        if attr == "checksum" and self._as_released(name):
            self.log.debug("Cell %s is as released (without its hidden tests)", name)
            return
        super().report_change(name, attr, old, new)

    def _as_released(self, grade_id: str) -> bool:
        source = self.gradebook.find_source_cell(grade_id, self.notebook_id, self.assignment_id)
        released = nbformat.v4.new_code_cell(source.source)
        try:
            ClearHiddenTests(parent=self)._remove_hidden_test_region(released)
        except RuntimeError:  # unbalanced markers in the source: not ours to judge
            return False
        return released.source == self._handed_in
