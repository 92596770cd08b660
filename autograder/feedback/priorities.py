"""The "Fix first" list at the top of a feedback page.

A page lists some thirty tests in rubric order, most of them passing, so a
student's failures end up scattered down it. This list gathers the failing
tests by the misconception the judge named for them, biggest loss first,
so the student starts with the fix worth the most points.

It says no more than the page does: a failing test with no misconception
named is grouped with the other such tests of its stub as "no single cause
named", and a withheld (hidden, not yet published) test appears on its own,
by name and points only, since grouping it would reveal what it found.
When no test could run (a syntax error, no file), the list is that one
cause, in the words of the record's message, shown above it on the page.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from autograder.judge.result import TestResult
    from autograder.record import GradingRecord

NAMED, UNNAMED, HIDDEN, UNGRADED = "misconception", "unnamed", "hidden", "ungraded"
NOT_GRADED = "Not graded:"  # how the judge starts a test it could not run at all


@dataclass(frozen=True)
class Failing:
    """One failing test in the list: its name and the points it lost."""

    name: str
    lost: float


@dataclass(frozen=True)
class Priority:
    """One entry of the fix-first list.

    Attributes
    ----------
    kind : str
        ``"misconception"`` (tests sharing a named misconception),
        ``"unnamed"`` (a stub's failing tests with none named),
        ``"hidden"`` (one withheld test) or ``"ungraded"`` (every test, none
        of which could run).
    title : str
        The misconception's title, the stub's name, the hidden test's name,
        or for ``"ungraded"`` the record's message.
    chapter : str or None
        The lesson chapter of the misconception; None for the other kinds.
    lost : float
        Points lost by the tests of this entry together.
    tests : tuple of Failing
        The failing tests, in rubric order.
    """

    kind: str
    title: str
    chapter: str | None
    lost: float
    tests: tuple[Failing, ...]


def fix_first(record: GradingRecord, withheld: Collection[str]) -> list[Priority]:
    """The failing tests of a record grouped by cause, most points lost first.

    Parameters
    ----------
    record : GradingRecord
        A grading record (``grade.records.grade_one``): its ``message`` and
        its ``tests``.
    withheld : collection of str
        Names of the tests whose details the student may not see yet.

    Returns
    -------
    list of Priority
        Empty when every test passed. Entries that lost as many points keep
        the rubric order of their first test.
    """
    failing = [(test, round(test.max_score - test.score, 4)) for test in record.tests]
    failing = [(test, lost) for test, lost in failing if lost > 0]
    if failing and _nothing_ran(record.tests):
        return [_priority(UNGRADED, failing, record.message.rstrip("."))]
    groups: dict[tuple[str, str], list[tuple[TestResult, float]]] = {}
    for test, lost in failing:
        groups.setdefault(_cause(test, test.name in withheld), []).append((test, lost))
    entries = [_priority(kind, tests) for (kind, _), tests in groups.items()]
    return sorted(entries, key=lambda entry: -entry.lost)  # stable: ties stay in rubric order


def _nothing_ran(tests: Sequence[TestResult]) -> bool:
    """Whether every test failed, unrun, for one and the same reason.

    Then one cause explains all of them, and the record's message names it:
    thirty links saying the same would bury it.
    """
    outputs = {test.output for test in tests}
    return len(outputs) == 1 and outputs.pop().startswith(NOT_GRADED)


def _cause(test: TestResult, withheld: bool) -> tuple[str, str]:
    """The key a failing test is grouped under."""
    if withheld:
        return HIDDEN, test.name
    if test.misconception:
        return NAMED, test.misconception.id
    return UNNAMED, test.stub


def _priority(kind: str, failing: list[tuple[TestResult, float]], message: str = "") -> Priority:
    """The entry of one group of failing tests (all of the same cause)."""
    first = failing[0][0]
    named = first.misconception if kind == NAMED else None
    titles = {UNNAMED: first.stub, HIDDEN: first.name, UNGRADED: message}
    title = named.title if named else titles[kind]
    chapter = named.chapter if named else None
    tests = tuple(Failing(test.name, lost) for test, lost in failing)
    return Priority(kind, title, chapter, round(sum(t.lost for t in tests), 4), tests)
