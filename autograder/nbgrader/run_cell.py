"""What an autograded cell runs: ``python -I -m autograder.nbgrader.run_cell STUB FILE [WEIGHTS]``.

Grades the rubric tests of one group (``STUB``: a stub or ``integration``)
on ``FILE`` with the kit's engine, exactly as ``astar-kit grade`` grades
them, and prints the cell's report (:mod:`.summary`) followed by the
group's score alone on the last line. The cell reads only that last line
as its score, so the report is for people.

Exit status 0 whenever the submission was graded (whatever it did), 2 for
a usage error (a bad WEIGHTS too); any other failure is the grader's own and propagates (the
cell then shows it and scores 0).
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

from autograder.assignment import GROUPS
from autograder.grade.layouts import student_folder
from autograder.grade.records import empty_result
from autograder.grade.submission import NO_SOURCE, read_source
from autograder.judge.engine import SubmissionResult, grade_source
from autograder.judge.rubric import Test, all_tests
from autograder.judge.rubric_file import valid_points

from . import summary


def tests_of(group: str, weights: dict[str, float] | None = None) -> tuple[Test, ...]:
    """Return the rubric tests of ``group``, in rubric order.

    ``weights`` (test name -> points, as the cell wrote them: ``GradeCell.weights_text``)
    keeps only the tests it names, at its points; None keeps the kit's.

    Raises
    ------
    ValueError
        If ``weights`` names a test that is not one of ``group``'s or gives
        points that are not a number >= 0.
    """
    mine = tuple(test for test in all_tests() if test.stub == group)
    if weights is None:
        return mine
    if not weights:
        raise ValueError(f"WEIGHTS names none of the tests of {group}")
    names = {test.name for test in mine}
    for name, points in weights.items():
        if name not in names:
            raise ValueError(f"{name!r} is not a test of {group}")
        if not valid_points(points):
            raise ValueError(f"the points of {name} must be a number >= 0, not {points!r}")
    return tuple(replace(test, points=weights[test.name]) for test in mine
                 if test.name in weights)


def submitted_source(path: Path) -> tuple[bytes | None, str | None]:
    """The bytes the cell grades, or None and why there are none.

    The cell names ``P1_astar.py`` beside the notebook; a student who handed
    it in renamed or in a subfolder is found by the rule ``astar-kit grade``
    and ``astar-kit nbgrader autograde`` use (``layouts.student_folder``), and
    the file is read by the batch's reader (``grade.submission.read_source``),
    so every path gives a file the same status and message.
    """
    if not path.exists() and path.parent.is_dir():
        found = student_folder(path.parent, "notebook")
        if found.path is None:
            return None, found.problem
        path = found.path
    return read_source(path)


def grade_group(group: str, path: Path, weights: dict[str, float] | None = None
                ) -> SubmissionResult:
    """Grade ``group``'s tests on the file at ``path``; never raises for what the file does."""
    tests = tests_of(group, weights)
    source, problem = submitted_source(path)
    if source is None:
        return empty_result("notebook", NO_SOURCE, problem, tests)
    return grade_source("notebook", source, tests=tests)


def report(group: str, result: SubmissionResult) -> list[str]:
    """Return the cell's report of ``result``, then its score, one string per line."""
    lines = [summary.Line(t.name, t.score, t.max_score) for t in result.tests]
    return [*summary.render(group, lines, result.status), repr(round(result.total, 4))]


def main(argv: list[str] | None = None) -> int:
    """Run the cell's grading; return the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (2, 3) or argv[0] not in GROUPS:
        print(f"usage: python -m autograder.nbgrader.run_cell {{{','.join(GROUPS)}}} FILE "
              "[WEIGHTS]", file=sys.stderr)
        return 2
    group, path = argv[:2]
    try:
        weights = json.loads(argv[2]) if len(argv) == 3 else None
        if weights is not None and not isinstance(weights, dict):
            raise ValueError("WEIGHTS must be a JSON object of test name -> points")
        tests_of(group, weights)
    except ValueError as error:
        print(f"run_cell: bad WEIGHTS: {error}", file=sys.stderr)
        return 2
    print("\n".join(report(group, grade_group(group, Path(path), weights))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
