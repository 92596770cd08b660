"""is_free: bounds inclusive, obstacles grown by 1% of the world's size.

The world is 10 x 8, so the margin is 0.1 in x and 0.08 in y. Expected
values are written by hand for each point (the kit's tests confirm them
against the oracle's geometry).
"""

from __future__ import annotations

from ..misconceptions import name as name_misconception
from ..problems import rect_spec
from ..rubric import Case, Test, summary_of
from ..verdict import failed, passed
from ..worlds import FREE_CHECKS, OWN_ENDS, Worlds
from .common import fmt_state, fmt_value, listing, not_run, raised_message

GROUP = "is_free"


def _points_test(w: Worlds, name: str, states: tuple, expected: bool, why: str,
                 misconception: str | None = None, controls: tuple = ()) -> Test:
    """A test of is_free on ``states``, all expected to be ``expected``.

    The states are given in FREE_CHECKS's own frame and asked where ``w``
    puts that world. ``misconception`` is named only when *every* state of
    the set comes back wrong and every control state (not graded;
    ``(state, expected)`` pairs) comes back right: then the run shows that
    one rule is missing, not a slip and not a broader failure.
    """
    summary = summary_of(f"is_free.{name}")
    states = tuple(w.move(FREE_CHECKS, s) for s in states)
    controls = tuple((w.move(FREE_CHECKS, c), truth) for c, truth in controls)
    case = Case(f"{name}.case", GROUP, {
        "kind": "call", "method": "is_free", "world": rect_spec(w[FREE_CHECKS]),
        "calls": [[list(s)] for s in states + tuple(c for c, _ in controls)]},
        world=FREE_CHECKS.name)

    def check(observations):
        observation = observations[0]
        blocked = not_run(observation, "is_free")
        if blocked:
            return blocked
        results = observation["results"]
        graded, control_results = results[:len(states)], results[len(states):]
        if len(control_results) != len(controls):
            raise ValueError("the observation does not answer every call")
        wrong = []
        for state, result in zip(states, graded, strict=True):
            if "raised" in result:
                wrong.append(raised_message("is_free", [state], result["raised"]))
            elif result.get("value") is not expected:
                wrong.append(f"`is_free({fmt_state(state)})` returned "
                             f"{fmt_value(result.get('value'))}, expected {expected}")
        if wrong:
            verdict = failed(f"{summary} {why}\n\n{listing(wrong)}", wrong=len(wrong),
                             expected=expected)
            all_wrong = len(wrong) == len(states) and not any("raised" in r for r in results)
            controls_right = all(r.get("value") is truth for (_, truth), r in
                                 zip(controls, control_results, strict=True))
            if misconception and all_wrong and controls_right:
                verdict.naming(name_misconception(
                    misconception, f"All {len(states)} such states came back {not expected}."))
            return verdict
        return passed(f"{summary} All {len(states)} states right.")

    return Test(f"is_free.{name}", GROUP, (case,), check)


# Each end of the planner is asked beside a twin: a state that is not free for
# the same reason (the same obstacle, the same side of the bounds). Judged is
# only that the ends get their twins' answers, so a rule missing elsewhere (the
# bounds, say) costs its own test, not this one.
OWN_END_TWINS = {"own_ends_a": ((4.5, 3.5), (12, 5)), "own_ends_b": ((-1, 3), (7.5, 4.5))}


def _own_ends_case(w: Worlds, base) -> Case:
    world = w[base]
    calls = (world.start, world.goal, *(w.move(base, t) for t in OWN_END_TWINS[base.name]))
    return Case(f"is_free.{world.name}.case", GROUP, {
        "kind": "call", "method": "is_free", "world": rect_spec(world),
        "calls": [[list(s)] for s in calls]}, world=base.name)


def _own_ends_test(w: Worlds) -> Test:
    return Test("is_free.own_start_goal", GROUP,
                tuple(_own_ends_case(w, base) for base in OWN_ENDS),
                lambda observations: _check_own_ends(w, observations))


def _check_own_ends(w: Worlds, observations):
    wrong, special = [], 0
    for observation, base in zip(observations, OWN_ENDS, strict=True):
        blocked = not_run(observation, "is_free")
        if blocked:
            return blocked
        results, world = observation["results"], w[base]
        twins = [w.move(base, t) for t in OWN_END_TWINS[base.name]]
        for label, state, twin, mine, theirs in (
                ("x_init", world.start, twins[0], results[0], results[2]),
                ("x_goal", world.goal, twins[1], results[1], results[3])):
            if "raised" in mine:
                wrong.append(raised_message("is_free", [state], mine["raised"]))
            elif mine.get("value") != theirs.get("value"):
                special += mine.get("value") is True and theirs.get("value") is False
                wrong.append(f"with {label} = {fmt_state(state)}, `is_free({fmt_state(state)})` "
                             f"returned {fmt_value(mine.get('value'))}, but "
                             f"`is_free({fmt_state(twin)})`, a state like it (neither is "
                             f"free), returned {fmt_value(theirs.get('value'))}")
    if not wrong:
        return passed("The planner's own x_init and x_goal are judged like any other state.")
    verdict = failed("is_free must judge the planner's own start and goal like any other "
                     "state: one inside an obstacle or outside the bounds is not free, and "
                     f"solve() relies on that to report failure.\n\n{listing(wrong)}",
                     wrong=len(wrong))
    if special == len(wrong) == 2 * len(OWN_ENDS):
        verdict.naming(name_misconception("start_goal_special", "Your is_free returned True for "
                                          "x_init and x_goal in both worlds and False for "
                                          "states like them."))
    return verdict


def tests(w: Worlds) -> tuple[Test, ...]:
    """The tests of is_free, with the worlds where ``w`` puts them."""
    return (
        _points_test(
            w, "inside", ((1, 1), (6, 2), (9.5, 7.5), (2.5, 6.0), (6.0, 7.0), (8.6, 0.5)), True,
            "These states are inside the state space and outside every obstacle."),
        _points_test(
            w, "bounds_inclusive",
            ((0, 0), (10, 0), (0, 8), (10, 8), (0, 4), (10, 4), (5, 0), (5, 8)), True,
            "The bounds are inclusive: `statespace_lo <= x <= statespace_hi` on each axis "
            "(Ch. 1: the free space includes its boundary here).", "exclusive_bounds"),
        _points_test(
            w, "outside_bounds",
            ((-0.01, 4), (10.01, 4), (5, -0.01), (5, 8.01), (-3, -3), (20, 4), (5, 100),
             (10.01, 8.01)), False,
            "A state beyond either bound on either axis is not in the free space, even where "
            "no obstacle is (Ch. 1: C_free is part of the map).", "bounds_ignored"),
        _points_test(
            w, "obstacle_interior", ((4, 4), (3, 3), (5, 5), (7.5, 3.5), (7, 1), (8, 6)), False,
            "Use `self.occupancy.is_free(x)`: it knows the obstacles.", "obstacles_ignored"),
        _points_test(
            w, "margin_band",
            ((2.95, 4), (5.05, 4), (4, 2.95), (4, 5.05), (6.95, 3), (7.5, 6.05)), False,
            "Each obstacle is grown by 1% of the world's width (x) and height (y), as "
            "`DetOccupancyGrid2D.is_free` does; use it rather than your own rectangle test.",
            "margin_ignored", controls=(((4, 4), False), ((7.5, 3.5), False))),
        _points_test(
            w, "next_to_obstacle",
            ((2.85, 4), (5.15, 4), (4, 2.9), (4, 5.1), (6.85, 3), (8.15, 3)), True,
            "The margin is 1% of the world's size, no more: these states are clear of it."),
        _own_ends_test(w),
    )
