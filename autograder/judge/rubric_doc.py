"""``docs/rubric.md`` from the rubric itself, with real failure messages.

The table (name, points, what it checks) is rendered from ``all_tests()``,
so it cannot drift from what is graded. The example failure messages come
from graded submissions (a folder written by ``astar-kit grade``): the text
a student really sees when that test fails.
"""

from __future__ import annotations

import json
from pathlib import Path

from .rubric import GROUPS, all_tests

MAX_EXAMPLE = 700


def example_messages(graded: Path) -> dict[str, tuple[str, str]]:
    """Test name -> (student, output) of one failure found under ``graded``.

    A failure from a real bug is preferred to one from an unwritten stub.
    """
    examples: dict[str, tuple[str, str]] = {}
    for record_path in sorted(graded.glob("*/grading.json")):
        record = json.loads(record_path.read_text())
        if record.get("status") != "ok":
            continue  # a load failure says nothing about one test
        for test in record["tests"]:
            if test["score"] >= test["max_score"]:
                continue
            known = examples.get(test["name"])
            if known is None or (_unwritten(known[1]) and not _unwritten(test["output"])):
                examples[test["name"]] = (record["student"], test["output"])
    return examples


def _unwritten(output: str) -> bool:
    return "NotImplementedError" in output


def table() -> str:
    """The rubric as a markdown table, grouped by stub."""
    lines = []
    for group in GROUPS:
        tests = [t for t in all_tests() if t.stub == group]
        lines += [f"### {group} ({sum(t.points for t in tests):g} points)", "",
                  "| test | points | hidden | what it checks |", "|---|---|---|---|"]
        lines += [f"| `{t.name}` | {t.points:g} | {'yes' if t.hidden else 'no'} | {t.summary} |"
                  for t in tests]
        lines.append("")
    return "\n".join(lines)


def render(examples: dict[str, tuple[str, str]]) -> str:
    """The whole page."""
    total = sum(t.points for t in all_tests())
    parts = [
        "# Grading rubric", "",
        f"{len(all_tests())} tests, {total:g} points. Each stub is graded on its own with the "
        "kit's versions of the other stubs (so one broken stub costs only its own points); "
        "`integration` runs the student's four stubs together. Hidden tests show only "
        "pass/fail until grades are published when the feedback visibility is "
        "`after_published`.", "",
        "This page is generated: `astar-kit rubric --examples DIR > docs/rubric.md`, where "
        "DIR is the output of `astar-kit grade` on the sample-submission corpus.", "",
        table(), "## The message on failure", "",
        "One real message per test, from a sample submission with the bug it targets.", ""]
    for test in all_tests():
        if test.name in examples:
            student, output = examples[test.name]
            text = output if len(output) <= MAX_EXAMPLE else output[:MAX_EXAMPLE] + " ..."
            quoted = "\n".join("> " + line if line else ">" for line in text.splitlines())
            parts += [f"### `{test.name}` (sample `{student}`)", "", quoted, ""]
    return "\n".join(parts)
