"""The autograded cells of the driver notebook: one per stub, from the rubric.

Why one cell per stub and not one per rubric test: the judge's unit of work
is a group (one stub, or ``integration``), run in its own fresh probe
processes; a cell per test would start 28 such runs per student instead of
5 and make ``nbgrader autograde`` about five times slower, for the same
points. Each cell's points are exactly the sum of its tests' points in the
rubric in force when the course was written (the kit's, or the course's
``rubric.toml``: ``astar-kit nbgrader init --rubric``); the cell carries its
tests and their points to the judge, so what it grades is what its
metadata says it is worth. Its report lists every test with its score, and
the kit's own records (``astar-kit nbgrader autograde``) keep the per-test
detail.
"""

from __future__ import annotations

import ast
import json
from dataclasses import dataclass

import nbformat

from autograder.assignment import FILENAME, GROUPS
from autograder.judge.rubric_file import tests_in_force
from autograder.limits import Limits

from .templating import render

NOTEBOOK = "sim_astar.ipynb"
SUBMISSION = FILENAME
# An instructor's rubric file, copied into the course by `init --rubric`;
# the course's config puts it in force for nbgrader's commands.
COURSE_RUBRIC = "rubric.toml"
GRADE_ID_PREFIX = "astar_"
# The judge of one stub finishes within the submission's run budget plus
# its load budget; the cell's own timeout leaves a margin for the
# interpreter's start, and nbgrader's per-cell timeout (Execute.timeout,
# 30 s by default) must be longer still, so that the judge's clean 0
# always comes before nbgrader interrupts the kernel.
CELL_TIMEOUT = int(Limits().run_seconds + Limits().load_seconds) + 60
EXECUTE_TIMEOUT = CELL_TIMEOUT + 60
# Any other cell of the notebook runs the student's planner in the kernel;
# with a correct planner each takes well under a second, and a planner that
# never ends must not hold every later cell up for EXECUTE_TIMEOUT.
DRIVER_TIMEOUT = 60


@dataclass(frozen=True)
class GradeCell:
    """One autograded cell.

    Attributes
    ----------
    stub : str
        The rubric group it grades (a stub, or ``integration``).
    points : float
        The sum of the points of the group's tests.
    tests : tuple of str
        The names of the group's tests, in rubric order.
    weights : tuple of float
        Each test's points, in the same order.
    """

    stub: str
    points: float
    tests: tuple[str, ...]
    weights: tuple[float, ...] = ()

    @property
    def weights_text(self) -> str:
        """The cell's tests and points as JSON: the judge's WEIGHTS argument (run_cell)."""
        return json.dumps(dict(zip(self.tests, self.weights, strict=True)), sort_keys=True)

    @property
    def label(self) -> str:
        """What the cell grades, in words for the student."""
        if self.stub == "integration":
            return "your four methods together"
        return f"{self.stub}()"

    @property
    def grade_id(self) -> str:
        """The cell's nbgrader ``grade_id``; the gradebook keys its scores on it."""
        return GRADE_ID_PREFIX + self.stub


def grade_cells(tests=None) -> tuple[GradeCell, ...]:
    """Return the autograded cells of ``tests`` (default: the rubric in force), by group."""
    tests = tests_in_force() if tests is None else tests
    cells = []
    for group in GROUPS:
        mine = [test for test in tests if test.stub == group]
        if mine:
            cells.append(GradeCell(group, float(sum(test.points for test in mine)),
                                   tuple(test.name for test in mine),
                                   tuple(test.points for test in mine)))
    return tuple(cells)


def cell_of(grade_id: str) -> GradeCell | None:
    """Return the autograded cell with ``grade_id``, or None if it is not one of the kit's."""
    return next((cell for cell in grade_cells() if cell.grade_id == grade_id), None)


def cell_weights(source: str) -> dict[str, float] | None:
    """The tests and points a graded cell's source passes to the judge, or None.

    Read from the cell's code as data (``ast``): the one string literal that
    is a JSON object, as :func:`cell_source` writes it.
    """
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return None
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and node.value.startswith("{"):
            try:
                weights = json.loads(node.value)
            except ValueError:
                continue
            if isinstance(weights, dict):
                return {name: float(points) for name, points in weights.items()}
    return None


def stale_cells(notebook: nbformat.NotebookNode) -> list[str]:
    """Return the graded cells of ``notebook`` that grade other tests than the rubric in force.

    A cell carries its tests and their points (``GradeCell.weights_text``);
    one written under another rubric would grade them, not what the kit
    records. (A cell's total is checked against the gradebook as well:
    ``gradebook.kit_cells``.)
    """
    sources = {cell.metadata.get("nbgrader", {}).get("grade_id"): cell.source
               for cell in notebook.cells if cell.metadata.get("nbgrader", {}).get("grade")}
    return [f"{kit.grade_id} grades other tests or points than the rubric's"
            for kit in grade_cells()
            if cell_weights(sources.get(kit.grade_id, "")) != dict(
                zip(kit.tests, map(float, kit.weights), strict=True))]


def execute_timeout(cell) -> int:
    """Return nbgrader's time limit for running ``cell`` (``Execute.timeout_func``)."""
    nbgrader = cell.get("metadata", {}).get("nbgrader", {})
    return EXECUTE_TIMEOUT if nbgrader.get("grade") else DRIVER_TIMEOUT


def cell_source(cell: GradeCell) -> str:
    """Return the source of ``cell``: a visible note, then the hidden call to the judge."""
    return render("grade_cell.py.j2", stub=cell.stub, label=cell.label, points=cell.points,
                  points_text=f"{cell.points:g}", count=len(cell.tests),
                  weights=cell.weights_text, submission=SUBMISSION,
                  timeout=CELL_TIMEOUT).rstrip("\n")


def notebook_cell(cell: GradeCell) -> nbformat.NotebookNode:
    """Return ``cell`` as a locked nbgrader autograder-tests code cell."""
    code = nbformat.v4.new_code_cell(cell_source(cell))
    code.id = cell.grade_id
    code.metadata["nbgrader"] = {
        "grade": True, "grade_id": cell.grade_id, "locked": True,
        "points": cell.points, "schema_version": 3, "solution": False, "task": False,
    }
    return code


def section_intro(cells: tuple[GradeCell, ...]) -> nbformat.NotebookNode:
    """Return the markdown cell that opens the autograded section of ``cells``."""
    lines = ["## Autograded checks", "",
             "The cells below are graded when your submission is autograded: each runs the "
             f"hidden tests of one method of `{SUBMISSION}` and shows its score in your feedback. "
             "Running them here only prints what they grade. Leave them as they are "
             "(changes to them are undone when grading).", "",
             "| cell | points |", "|---|---|"]
    lines += [f"| {cell.label} | {cell.points:g} |" for cell in cells]
    lines.append(f"| **total** | {sum(cell.points for cell in cells):g} |")
    intro = nbformat.v4.new_markdown_cell("\n".join(lines))
    intro.id = "astar-autograded-intro"
    return intro
