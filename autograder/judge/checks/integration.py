"""integration: the student's four stubs together, on full worlds."""

from __future__ import annotations

from ..rubric import Test
from ..worlds import HW2_SIMPLE, INTEGRATION_CLUTTERED, Worlds
from .solve import judge_optimal, solve_case

GROUP = "integration"


def _integration_test(name: str, world) -> Test:
    case = solve_case(name, world, group=GROUP)

    def check(observations):
        return judge_optimal(observations[0], world, own_distance=True)

    return Test(f"integration.{name}", GROUP, (case,), check)


def tests(w: Worlds) -> tuple[Test, ...]:
    """The integration tests, on the worlds where ``w`` puts them."""
    return (
        _integration_test("hw2_simple", w[HW2_SIMPLE]),
        _integration_test("cluttered", w[INTEGRATION_CLUTTERED]),
    )
