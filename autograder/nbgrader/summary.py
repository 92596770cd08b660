"""The one text format a graded cell prints: a score line per rubric test.

The cell's report is the only output of a graded cell that reaches a
student's feedback, so its format is fixed and parsed back strictly:
:func:`render` writes it (in the cell's grading process), :func:`sanitize`
keeps only the lines that parse, rebuilt from their numbers and the rubric's
names (in the feedback preprocessor). Nothing else can travel this way:
not the judge's messages, and not text a notebook cell slipped into the
output. The messages reach the feedback by another road, rendered from a
grading the instructor's process trusts (:mod:`.cell_feedback`).

Example::

    is_free: 13 / 15
      passed   is_free.inside: 2 / 2
      failed   is_free.margin_band: 0 / 2
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass

_NUMBER = r"\d+(?:\.\d+)?(?:e-?\d+)?"
_HEADER = re.compile(rf"(?P<stub>[a-z_]+): (?P<score>{_NUMBER}) / (?P<max>{_NUMBER})")
_TEST = re.compile(rf"  (?P<verdict>passed|partial|failed) +(?P<name>[A-Za-z0-9_.]+): "
                   rf"(?P<score>{_NUMBER}) / (?P<max>{_NUMBER})")
_STATUS = re.compile(r"status: (?P<status>[a-z_]{1,32})")


@dataclass(frozen=True)
class Line:
    """One test's score, as the report shows it."""

    name: str
    score: float
    max_score: float

    @property
    def verdict(self) -> str:
        if self.score >= self.max_score:
            return "passed"
        return "failed" if self.score <= 0 else "partial"


def number(value: float) -> str:
    """A score as the report writes it: short, and parseable by ``float``."""
    return f"{value:g}"


def render(stub: str, lines: Iterable[Line], status: str) -> list[str]:
    """Return the report of one graded cell, one string per line."""
    lines = list(lines)
    total = sum(line.score for line in lines)
    maximum = sum(line.max_score for line in lines)
    report = [f"{stub}: {number(total)} / {number(maximum)}"]
    report += [render_line(line) for line in lines]
    if status != "ok":  # why nothing ran (syntax_error, no_submission ...)
        report.append(f"status: {status}")
    return report


def sanitize(text: str, stub: str, names: Iterable[str]) -> str:
    """Return the lines of ``text`` that are the report of ``stub``'s cell.

    A line is kept only if it parses as a header of ``stub``, a score line
    of one of ``names`` with finite numbers, or a status line; it is then
    written anew from the parsed values, so that no other character of the
    input survives. Everything else is dropped.
    """
    known = set(names)
    kept = []
    for raw in text.splitlines():
        line = _clean(raw.rstrip(), stub, known)
        if line is not None:
            kept.append(line)
    return "\n".join(kept) + "\n" if kept else ""


def _clean(line: str, stub: str, known: set[str]) -> str | None:
    header = _HEADER.fullmatch(line)
    if header and header["stub"] == stub and _finite(header["score"], header["max"]):
        return f"{stub}: {number(float(header['score']))} / {number(float(header['max']))}"
    test = _TEST.fullmatch(line)
    if test and test["name"] in known and _finite(test["score"], test["max"]):
        return render_line(Line(test["name"], float(test["score"]), float(test["max"])))
    status = _STATUS.fullmatch(line)
    if status:
        return f"status: {status['status']}"
    return None


def render_line(line: Line) -> str:
    """One score line of the report."""
    return (f"  {line.verdict:<8} {line.name}: {number(line.score)} / "
            f"{number(line.max_score)}")


def _finite(*values: str) -> bool:
    return all(math.isfinite(float(value)) for value in values)
