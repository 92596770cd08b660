"""``docs/rubric.md`` from the rubric itself, with real failure messages.

The table (name, points, what it checks) is rendered from the rubric in force
(``rubric_file.tests_in_force``: the kit's, or an instructor's rubric file),
so it cannot drift from what is graded. The example failure messages come
from graded submissions (a folder written by ``astar-kit grade``): the text
a student really sees when that test fails.
"""

from __future__ import annotations

import json
from pathlib import Path

from autograder.assignment import GROUPS
from autograder.judge.rubric_file import tests_in_force
from autograder.record import GradingRecord

MAX_EXAMPLE = 700


def graded_records(graded: Path) -> list[GradingRecord]:
    """The grading records of an ``astar-kit grade`` output folder, by student.

    Raises
    ------
    ValueError
        If a ``grading.json`` is not a record of this kit (``RecordError``).
    """
    return [GradingRecord.from_json(json.loads(p.read_text()))
            for p in sorted(graded.glob("*/grading.json"))]


def example_messages(records: list[GradingRecord]) -> dict[str, tuple[str, str]]:
    """Test name -> (student, output) of one failure among ``records``.

    A failure from a real bug is preferred to one from an unwritten stub.
    """
    examples: dict[str, tuple[str, str]] = {}
    for record in records:
        if record.status != "ok":
            continue  # a load failure says nothing about one test
        for test in record.tests:
            if test.passed:
                continue
            known = examples.get(test.name)
            if known is None or (_unwritten(known[1]) and not _unwritten(test.output)):
                examples[test.name] = (record.student, test.output)
    return examples


def _unwritten(output: str) -> bool:
    return "NotImplementedError" in output


def mechanism() -> list[str]:
    """How points are earned: the gates and the one-place rule, for people."""
    return [
        "## How a point is earned", "",
        "- **A constant earns nothing.** If every call of `is_free`, `distance` or "
        "`get_neighbors` over the rubric's cases returns the same value (of any type), every "
        "test of that stub scores 0, though some of their answers happen to be that value "
        "(`judge/gates.py`). A real attempt that is wrong somewhere (a Manhattan `distance` is "
        "still symmetric) keeps the tests it passes.",
        "- **Returning False counts beside a found path.** `solve.unreachable_goal` and "
        "`solve.goal_blocked` also read two worlds where a path exists; they pass only if "
        "solve() found a valid path on one of them.",
        "- **One root cause, one place.** The path tests judge the route the path describes: "
        "a reversed path, or one missing x_init or x_goal, still has its cost, and only "
        "`solve.path_order` judges how it is written out. `solve.heuristic_admissible` reads "
        "the labels even of a run that was stopped, so a loop that never ends says nothing "
        "against a heuristic. `is_free.own_start_goal` judges only that the planner's own "
        "ends are answered like states of the same kind.",
        "- **The contract is judged in the stub that breaks it.** `get_neighbors` must "
        "return a list of tuples (`get_neighbors.returns_tuples`); when solve() then fails "
        "in integration, the message names get_neighbors. `distance` must return a number. "
        "`is_free` and `solve` are judged by the truth of what they return, with a note.",
        "- **A kit bug is never the student's failure.** A check that raises gives the "
        "submission the status `grader_error`, keeps every other verdict, and puts the "
        "student on the summary's attention list with the exception.",
        "",
    ]


def worlds_of(test) -> list[str]:
    """The worlds ``test``'s cases run in, in first-use order (hidden ones move per student)."""
    return list(dict.fromkeys(case.world for case in test.cases))


def table() -> str:
    """The rubric as a markdown table, grouped by stub."""
    lines = []
    for group in GROUPS:
        tests = [t for t in tests_in_force() if t.stub == group]
        lines += [f"### {group} ({sum(t.points for t in tests):g} points)", "",
                  "| test | points | hidden | what it checks | worlds |", "|---|---|---|---|---|"]
        lines += [f"| `{t.name}` | {t.points:g} | {'yes' if t.hidden else 'no'} | {t.summary} | "
                  f"{', '.join(worlds_of(t))} |" for t in tests]
        lines.append("")
    return "\n".join(lines)


def bug_costs(records: list[GradingRecord]) -> str:
    """What each graded bug costs: a markdown table, dearest first.

    Every record graded normally that lost points is a row: the points it
    lost, the tests it failed and the misconceptions named. Made from real
    gradings (of the sample corpus, for docs/rubric.md), never typed.
    """
    rows = []
    for record in records:
        lost = round(record.max_total - record.total, 4)
        if record.status != "ok" or lost <= 0:
            continue
        failed = [t.name for t in record.tests if not t.passed]
        named = sorted({t.misconception.title for t in record.tests if t.misconception})
        if len(failed) == len(record.tests):
            failed = [f"all {len(failed)} tests"]
        rows.append((-lost, record.student, failed, named))
    lines = ["| sample | points lost | tests failed | misconception named |", "|---|---|---|---|"]
    lines += [f"| `{student}` | {-minus:g} | {', '.join(_code(t) for t in failed)} | "
              f"{'; '.join(named) or '-'} |" for minus, student, failed, named in sorted(rows)]
    return "\n".join(lines) + "\n"


def _code(test: str) -> str:
    return test if test.startswith("all ") else f"`{test}`"


def render(records: list[GradingRecord]) -> str:
    """The whole page, with examples and costs taken from ``records``."""
    examples = example_messages(records)
    total = sum(t.points for t in tests_in_force())
    parts = [
        "# Grading rubric", "",
        f"{len(tests_in_force())} tests, {total:g} points. Each stub is graded on its own with the "
        "kit's versions of the other stubs (so one broken stub costs only its own points); "
        "`integration` runs the student's four stubs together. Hidden tests show only "
        "pass/fail until grades are published when the feedback visibility is "
        "`after_published`.", "",
        "This page is generated: `astar-kit rubric --examples DIR > docs/rubric.md`, where "
        "DIR is the output of `astar-kit grade` on the sample-submission corpus.", "",
        table(), *mechanism(), "## What each common bug costs", "",
        "Each sample submission of the kit's corpus (`tests/corpus/`) has one bug, or a "
        "few constant stubs; this is what the grader takes for it. A search that is not A* "
        "(breadth-first, Dijkstra, greedy, weighted) costs more than a slip in how the path "
        "is written out. Generated from a grading of the corpus, and checked against a "
        "fresh one by the kit's tests.", "", bug_costs(records), "## The message on failure",
        "",
        "One real message per test, from a sample submission with the bug it targets.", ""]
    for test in tests_in_force():
        if test.name in examples:
            student, output = examples[test.name]
            text = output if len(output) <= MAX_EXAMPLE else output[:MAX_EXAMPLE] + " ..."
            quoted = "\n".join("> " + line if line else ">" for line in text.splitlines())
            parts += [f"### `{test.name}` (sample `{student}`)", "", quoted, ""]
    return "\n".join(parts)
