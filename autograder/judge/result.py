"""What the judge concludes about a submission: one result per test, and the whole.

The grading record (``autograder/record.py``) keeps the same per-test
results, so a test's outcome has one type from the judge to every report.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .misconceptions import Named


@dataclass
class TestResult:
    """One rubric test's outcome for one submission: the judge's verdict, and the record's.

    Attributes
    ----------
    name, stub : str
        The test and the rubric group (stub or ``integration``) it belongs to.
    score, max_score : float
        Points earned and possible.
    output : str
        The message for the student (markdown).
    hidden : bool
        Whether the test is hidden (withheld with ``after_published``).
    evidence : dict
        Plain facts of the run, as the check wrote them.
    misconception : Named or None
        The misconception the judge named for it.
    """

    __test__ = False  # not a pytest test class, whatever its name

    name: str
    stub: str
    score: float
    max_score: float
    output: str
    hidden: bool
    evidence: dict = field(default_factory=dict)
    misconception: Named | None = None

    @property
    def passed(self) -> bool:
        return self.score >= self.max_score


@dataclass
class SubmissionResult:
    """Everything the judge concluded about one submission."""

    student: str
    status: str
    message: str
    tests: list[TestResult]
    notes: list[str] = field(default_factory=list)
    layers: list[str] | None = None  # sandbox layers in force in every probe (None: no probe)

    @property
    def total(self) -> float:
        return sum(t.score for t in self.tests)

    @property
    def max_total(self) -> float:
        return sum(t.max_score for t in self.tests)

    def subtotal(self, stub: str) -> float:
        return sum(t.score for t in self.tests if t.stub == stub)
