"""The rubric: every graded test, its points and the cases it reads.

A :class:`Case` is what the probe runs (plain data); a :class:`Test` reads
the observations of its cases and returns a Verdict. Tests are grouped by
the stub they grade; ``integration`` runs the student's four stubs together.
``docs/rubric.md`` lists the same tests for people.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

from autograder.assignment import GROUPS  # noqa: F401 - the rubric's groups, for its readers

from .verdict import Verdict


@dataclass(frozen=True)
class Case:
    """One unit of work for the probe.

    Attributes
    ----------
    id : str
        Unique within the rubric.
    group : str
        The run it belongs to: the stub under test, or ``integration``.
    payload : dict
        What the probe needs (``kind``, ``world``, ``calls`` ...).
    budget : float
        Wall-clock seconds the case may take.
    facts : dict
        What the judge knows about the case and the probe must not (e.g.
        whether the goal is reachable); never sent.
    """

    id: str
    group: str
    payload: dict = field(hash=False, compare=False)
    budget: float = 5.0
    facts: dict = field(default_factory=dict, hash=False, compare=False)

    def request(self) -> dict:
        """The case as sent to the probe."""
        return {"id": self.id, "budget": self.budget, **self.payload}


@dataclass(frozen=True)
class Test:
    """One graded test.

    Attributes
    ----------
    name : str
        ``<stub>.<what>``, stable across versions (results and reports key on it).
    stub : str
        The group it is tagged with.
    points : float
        Its weight.
    cases : tuple of Case
        The observations it reads, in this order.
    check : callable
        ``check(observations) -> Verdict``.
    summary : str
        What it checks, in one sentence (for docs and reports).
    hidden : bool
        Hidden tests show only pass/fail until grades are published.
    """

    name: str
    stub: str
    points: float
    cases: tuple[Case, ...]
    check: Callable[[list[dict]], Verdict] = field(compare=False)
    summary: str = ""
    hidden: bool = True


@lru_cache(maxsize=16)
def all_tests(seed: int | None = None) -> tuple[Test, ...]:
    """Every test of the rubric, grouped by stub in the order of GROUPS.

    ``seed`` places the hidden worlds (``worlds.hidden_worlds``); None keeps
    them where ``judge/worlds.py`` defines them.
    """
    from .checks import distance, integration, is_free, neighbors, solve
    from .worlds import hidden_worlds

    w = hidden_worlds(seed)
    return tuple(test for module in (is_free, distance, neighbors, solve, integration)
                 for test in module.tests(w))


def cases_of(tests, group: str) -> list[Case]:
    """The distinct cases of ``group`` that ``tests`` read, in first-use order."""
    seen: dict[str, Case] = {}
    for test in tests:
        for case in test.cases:
            if case.group == group:
                seen.setdefault(case.id, case)
    return list(seen.values())
