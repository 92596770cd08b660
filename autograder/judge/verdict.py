"""What a check says about one test."""

from __future__ import annotations

from dataclasses import dataclass, field

from .misconceptions import Named


@dataclass
class Verdict:
    """The outcome of one rubric test.

    Attributes
    ----------
    fraction : float
        Share of the test's points earned, 0 to 1 (most tests are all or
        nothing).
    message : str
        Markdown for the student: what was expected and what happened.
    evidence : dict
        Plain facts from the run (for misconception diagnosis and reports).
    misconception : Named or None
        The misconception the evidence singles out, if one does.
    """

    fraction: float
    message: str
    evidence: dict = field(default_factory=dict)
    misconception: Named | None = None

    def naming(self, named: Named | None) -> Verdict:
        """This verdict with ``named`` as its misconception (None: unchanged)."""
        if named is not None and not self.passed:
            self.misconception = named
        return self

    @property
    def passed(self) -> bool:
        return self.fraction >= 1.0


def passed(message: str, **evidence) -> Verdict:
    """A full-marks verdict."""
    return Verdict(1.0, message, evidence)


def failed(message: str, **evidence) -> Verdict:
    """A zero-marks verdict."""
    return Verdict(0.0, message, evidence)
