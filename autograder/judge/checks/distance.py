"""distance: Euclidean, symmetric, zero between equal states.

Expected lengths are written by hand from Pythagoras (Ch. 2: a diagonal step
across a unit cell is sqrt(2) long).
"""

from __future__ import annotations

import math

from ..misconceptions import Named
from ..misconceptions import name as name_misconception
from ..problems import rect_spec
from ..rubric import Case, Test
from ..verdict import failed, passed
from ..worlds import FREE_CHECKS, Worlds
from .common import fmt_state, fmt_value, listing, not_run, raised_message

GROUP = "distance"
TOLERANCE = 1e-9

FIXED_PAIRS = (
    ((0, 0), (3, 4), 5.0),
    ((1, 1), (4, 5), 5.0),
    ((0, 0), (1, 1), math.sqrt(2)),
    ((2, 3), (3, 3), 1.0),
    ((0.5, 0.25), (1.7, -0.3), math.sqrt(1.2**2 + 0.55**2)),
    ((2.5, 7.1), (2.6, 7.2), math.sqrt(0.1**2 + 0.1**2)),
    ((-1, 2), (3, -1), 5.0),
)
EQUAL_STATES = ((0, 0), (3, 4), (0.33, 0.47), (-2.5, 7.25))


def _case(w: Worlds, name: str, pairs) -> Case:
    return Case(f"distance.{name}.case", GROUP, {
        "kind": "call", "method": "distance", "world": rect_spec(w[FREE_CHECKS]),
        "calls": [[list(a), list(b)] for a, b in pairs]}, world=FREE_CHECKS.name)


def _moved_pairs(w: Worlds, pairs):
    """``pairs`` (with or without expected lengths) where ``w`` puts FREE_CHECKS."""
    return tuple((w.move(FREE_CHECKS, a), w.move(FREE_CHECKS, b), *rest)
                 for a, b, *rest in pairs)


def _values(observation, pairs) -> tuple[list, list[str]]:
    """The returned numbers (None where unusable) and the problems seen."""
    values, problems = [], []
    for (a, b), result in zip(pairs, observation["results"], strict=True):
        if "raised" in result:
            problems.append(raised_message("distance", [a, b], result["raised"]))
            values.append(None)
        elif not isinstance(result.get("value"), float):
            problems.append(f"`distance({fmt_state(a)}, {fmt_state(b)})` returned "
                            f"{fmt_value(result.get('value'))}, not a number")
            values.append(None)
        else:
            values.append(result["value"])
    return values, problems


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= TOLERANCE * max(1.0, abs(b))


def _check_fixed(fixed, observations):
    observation = observations[0]
    blocked = not_run(observation, "distance")
    if blocked:
        return blocked
    pairs = [(a, b) for a, b, _ in fixed]
    values, problems = _values(observation, pairs)
    wrong = []
    for (a, b, expected), value in zip(fixed, values, strict=True):
        if value is not None and not _close(value, expected):
            wrong.append({"a": list(a), "b": list(b), "value": value, "expected": expected})
            problems.append(f"`distance({fmt_state(a)}, {fmt_state(b)})` returned "
                            f"{value:.10g}, expected {expected:.10g}")
    if problems:
        verdict = failed("distance must be the Euclidean length sqrt(dx^2 + dy^2).\n\n"
                         + listing(problems), wrong_pairs=wrong)
        return verdict.naming(_length_form(values))
    return passed(f"Euclidean on all {len(pairs)} pairs.")


# Other lengths a distance can mistakenly compute, with the misconception each shows.
LENGTH_FORMS = (
    ("diagonal_cost_one", "max(|dx|, |dy|): a diagonal step costs 1",
     lambda dx, dy: max(abs(dx), abs(dy))),
    ("squared_distance", "dx^2 + dy^2, without the square root", lambda dx, dy: dx * dx + dy * dy),
    ("manhattan_distance", "|dx| + |dy|", lambda dx, dy: abs(dx) + abs(dy)),
)


def _length_form(values: list) -> Named | None:
    """The misconception whose length formula fits every returned value, if one does."""
    if any(v is None for v in values):
        return None
    for misconception, text, length in LENGTH_FORMS:
        if all(_close(v, length(b[0] - a[0], b[1] - a[1]))
               for (a, b, _), v in zip(FIXED_PAIRS, values, strict=True)):
            return name_misconception(misconception,
                                      f"Every value you returned equals {text}, for example "
                                      f"distance((0, 0), (1, 1)) = {values[2]:g}.")
    return None


def _check_symmetric(fixed, observations):
    forward, backward = observations
    for observation in observations:
        blocked = not_run(observation, "distance")
        if blocked:
            return blocked
    pairs = [(a, b) for a, b, _ in fixed]
    there, problems = _values(forward, pairs)
    back, more = _values(backward, [(b, a) for a, b in pairs])
    problems += more
    for (a, b), x, y in zip(pairs, there, back, strict=True):
        if x is not None and y is not None and not _close(x, y):
            problems.append(f"`distance({fmt_state(a)}, {fmt_state(b)})` = {x:.10g} but "
                            f"`distance({fmt_state(b)}, {fmt_state(a)})` = {y:.10g}")
    if problems:
        return failed("distance(a, b) must equal distance(b, a).\n\n" + listing(problems))
    return passed("Symmetric on all pairs.")


def _check_zero(equal, observations):
    observation = observations[0]
    blocked = not_run(observation, "distance")
    if blocked:
        return blocked
    pairs = [(x, x) for x in equal]
    values, problems = _values(observation, pairs)
    for (a, _), value in zip(pairs, values, strict=True):
        if value is not None and value != 0:
            problems.append(f"`distance({fmt_state(a)}, {fmt_state(a)})` returned {value:.10g}")
    if problems:
        return failed("The distance from a state to itself must be 0.\n\n" + listing(problems))
    return passed("Zero between equal states.")


def tests(w: Worlds) -> tuple[Test, ...]:
    """The tests of distance, with the pairs where ``w`` puts them."""
    fixed = _moved_pairs(w, FIXED_PAIRS)
    equal = tuple(w.move(FREE_CHECKS, x) for x in EQUAL_STATES)
    forward = _case(w, "fixed_pairs", [(a, b) for a, b, _ in fixed])
    backward = _case(w, "reversed_pairs", [(b, a) for a, b, _ in fixed])
    return (
        Test("distance.fixed_pairs", GROUP, (forward,),
             lambda observations: _check_fixed(fixed, observations)),
        Test("distance.symmetric", GROUP, (forward, backward),
             lambda observations: _check_symmetric(fixed, observations)),
        Test("distance.zero_for_equal", GROUP, (_case(w, "zero", [(x, x) for x in equal]),),
             lambda observations: _check_zero(equal, observations)),
    )
