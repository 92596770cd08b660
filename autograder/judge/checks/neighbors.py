"""get_neighbors: the free 8-connected states at +-resolution, snapped.

Graded with the kit's is_free, so only the neighbour rule itself is judged.
Expected neighbourhoods come from the judge's own grid geometry.
"""

from __future__ import annotations

from collections import Counter

from ..misconceptions import Named
from ..misconceptions import name as name_misconception
from ..problems import rect_spec
from ..rubric import Case, Test, summary_of
from ..verdict import failed, passed
from ..worlds import FINE_GRID, NEIGHBOR_CHECKS, Worlds
from .common import fmt_state, listing, not_run, raised_message

GROUP = "get_neighbors"
CARDINAL = ((1, 0), (0, 1), (-1, 0), (0, -1))
ALL_STEPS = tuple((dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if (dx, dy) != (0, 0))


def _grid_state(world, i: int, j: int) -> tuple[float, float]:
    """The state at grid index (i, j), computed as snap_to_grid computes it."""
    return world.snap((world.start[0] + i * world.resolution,
                       world.start[1] + j * world.resolution))


def _around(world, x, steps) -> list[tuple[float, float]]:
    return [world.snap((x[0] + dx * world.resolution, x[1] + dy * world.resolution))
            for dx, dy in steps]


def _case(name: str, world, states) -> Case:
    return Case(f"get_neighbors.{name}.case", GROUP, {
        "kind": "call", "method": "get_neighbors", "world": rect_spec(world),
        "calls": [[list(x)] for x in states]}, world=world.name)


def _returned(observation, states):
    """Yield (x, returned states or None, problem or None) for each call."""
    for x, result in zip(states, observation["results"], strict=True):
        if "raised" in result:
            yield x, None, raised_message("get_neighbors", [x], result["raised"])
            continue
        value = result.get("value")
        if not isinstance(value, list) or not all(
                isinstance(s, list) and len(s) == 2 and all(isinstance(c, float) for c in s)
                for s in value):
            yield x, None, (f"`get_neighbors({fmt_state(x)})` did not return a list of "
                            "states (tuples of two numbers)")
            continue
        yield x, [tuple(s) for s in value], None


def _neighbor_test(name, world, states, judge_call, diagnose=None, where="") -> Test:
    """A test that applies ``judge_call(world, x, returned) -> list[str]`` to each call.

    Its messages open with the table's summary, then ``where`` (what of the
    world the student needs to know, as this submission's world lies).

    ``diagnose(world, calls) -> misconception | None`` looks at every
    ``(x, returned)`` pair of a failed test for a misconception's signature.
    """
    case = _case(name, world, states)
    summary = " ".join(filter(None, (summary_of(f"get_neighbors.{name}"), where)))

    def check(observations):
        observation = observations[0]
        blocked = not_run(observation, "get_neighbors")
        if blocked:
            return blocked
        problems, calls = [], []
        for x, returned, problem in _returned(observation, states):
            problems += [problem] if problem else judge_call(world, x, returned)
            calls.append((tuple(x), returned))
        if problems:
            verdict = failed(f"{summary}\n\n{listing(problems)}", problems=len(problems))
            if diagnose and all(r is not None for _, r in calls):
                verdict.naming(diagnose(world, calls))
            return verdict
        return passed(summary)

    return Test(f"get_neighbors.{name}", GROUP, (case,), check)


def _all_eight(world, x, returned) -> list[str]:
    expected = set(_around(world, x, ALL_STEPS))
    got = set(returned) - {tuple(x)}
    missing, extra = expected - got, got - expected
    problems = []
    if missing:
        problems.append(f"`get_neighbors({fmt_state(x)})` misses "
                        f"{', '.join(map(fmt_state, sorted(missing)))}: in open space all 8 "
                        "neighbours (4 along the axes, 4 diagonals) are free (Ch. 2)")
    if extra:
        problems.append(f"`get_neighbors({fmt_state(x)})` returns "
                        f"{', '.join(map(fmt_state, sorted(extra)))}, which are not one step "
                        "away")
    return problems


def _no_unfree(world, x, returned) -> list[str]:
    problems = [f"`get_neighbors({fmt_state(x)})` returns {fmt_state(s)}, which is not free "
                "(inside an obstacle or its margin): filter with `self.is_free`"
                for s in returned if not world.is_free(s)]
    return problems + _cardinals_present(world, x, returned)


def _in_bounds(world, x, returned) -> list[str]:
    problems = [f"`get_neighbors({fmt_state(x)})` returns {fmt_state(s)}, which is outside "
                "the state space: filter with `self.is_free`"
                for s in returned if not world.in_bounds(s)]
    return problems + _cardinals_present(world, x, returned)


def _cardinals_present(world, x, returned) -> list[str]:
    got = set(returned)
    return [f"`get_neighbors({fmt_state(x)})` misses the free neighbour {fmt_state(c)}"
            for c in _around(world, x, CARDINAL) if world.is_free(c) and c not in got]


def _snapped(world, x, returned) -> list[str]:
    problems = []
    one_step = set(_around(world, x, ALL_STEPS))
    for s in returned:
        snapped = world.snap(s)
        if s != snapped:
            problems.append(
                f"`get_neighbors({fmt_state(x)})` returns ({s[0]!r}, {s[1]!r}), which is off "
                f"the grid: snap_to_grid gives ({snapped[0]!r}, {snapped[1]!r}). Adding the "
                "resolution to a float drifts; pass every neighbour through "
                "`self.snap_to_grid` (Ch. 2)")
        elif s not in one_step and s != tuple(x):
            problems.append(f"`get_neighbors({fmt_state(x)})` returns {fmt_state(s)}, which is "
                            "not one grid step away")
    if not problems:
        problems = _cardinals_present(world, x, returned)
    return problems


def _no_self_no_duplicates(world, x, returned) -> list[str]:
    problems = []
    if tuple(x) in returned:
        problems.append(f"`get_neighbors({fmt_state(x)})` returns the state itself: a state "
                        "is not its own neighbour")
    repeated = sorted(s for s, count in Counter(returned).items() if count > 1)
    if repeated:
        problems.append(f"`get_neighbors({fmt_state(x)})` returns "
                        f"{', '.join(map(fmt_state, repeated))} more than once")
    return problems


def _four_connected(world, calls) -> Named | None:
    """Every call returned exactly the axis neighbours, never a diagonal."""
    for x, returned in calls:
        if set(returned) - {x} != set(_around(world, x, CARDINAL)):
            return None
    return name_misconception("four_connected", "Every call returned exactly the 4 axis "
                              "neighbours and none of the 4 diagonals.")


def _unfree(world, calls) -> Named | None:
    for x, returned in calls:
        bad = [s for s in returned if not world.is_free(s)]
        if bad:
            return name_misconception(
                "unfree_neighbors", f"`get_neighbors({fmt_state(x)})` returned "
                f"{fmt_state(bad[0])}, which is not free.")
    return None


def _drift(world, calls) -> Named | None:
    for x, returned in calls:
        for s in returned:
            snapped = world.snap(s)
            if s != snapped and max(abs(s[0] - snapped[0]), abs(s[1] - snapped[1])) < 1e-9:
                return name_misconception(
                    "float_drift", f"`get_neighbors({fmt_state(x)})` returned ({s[0]!r}, "
                    f"{s[1]!r}), a rounding error away from the grid state "
                    f"({snapped[0]!r}, {snapped[1]!r}).")
    return None


def _off_grid(world, calls) -> Named | None:
    """float_drift for rounding errors, resolution_ignored for steps of exactly 1."""
    return _drift(world, calls) or _unit_steps(world, calls)


def _unit_steps(world, calls) -> Named | None:
    """Every neighbour off the grid lies a whole unit away: the step ignores the resolution."""
    resolution = world.resolution
    off = [(x, s) for x, returned in calls for s in returned if s not in set(
        _around(world, x, ALL_STEPS)) and s != x]
    if resolution == 1 or not off:
        return None
    for x, s in off:
        if {abs(round(s[0] - x[0], 9)), abs(round(s[1] - x[1], 9))} - {0.0, 1.0}:
            return None
    x, s = off[0]
    return name_misconception("resolution_ignored", f"`get_neighbors({fmt_state(x)})` returned "
                              f"{fmt_state(s)}: every neighbour off the grid is a whole unit "
                              f"away, on a grid of resolution {resolution:g}.")


def _itself(world, calls) -> Named | None:
    for x, returned in calls:
        if x in returned:
            return name_misconception("self_neighbor", f"`get_neighbors({fmt_state(x)})` "
                                      f"returned {fmt_state(x)} itself.")
    return None


def _check_tuples(observations):
    """Every answer is a list of tuples, as the handout's docstring asks."""
    observation = observations[0]
    blocked = not_run(observation, "get_neighbors")
    if blocked:
        return blocked
    answered = [r for r in observation["results"] if "kind" in r]
    off = sorted({r["kind"] for r in answered if r["kind"] not in ("list of tuple",
                                                                     "empty list")})
    if not answered:
        return failed("get_neighbors answered none of its calls, so what it returns could not "
                      "be judged.")
    if off:
        return failed(f"get_neighbors returned a {off[0]}; the handout asks for a list of "
                      "TUPLES. solve() keeps states in sets and dicts, which need tuples "
                      "(a numpy array or a list cannot be a key): build each neighbour as "
                      "`(x, y)`.", kinds=off)
    return passed("Every answer is a list of tuples.")


FINE_INDICES = ((7, 3), (13, 9), (21, 2), (4, 17))
OPEN_SPACE = ((1, 1), (4, 1), (1, 4))


def tests(w: Worlds) -> tuple[Test, ...]:
    """The tests of get_neighbors, with the worlds where ``w`` puts them."""
    grid, fine = w[NEIGHBOR_CHECKS], w[FINE_GRID]

    def at(*states):
        return tuple(w.move(NEIGHBOR_CHECKS, x) for x in states)

    fine_states = tuple(_grid_state(fine, i, j) for i, j in FINE_INDICES)
    return (
        _neighbor_test("open_space", grid, at(*OPEN_SPACE), _all_eight, _four_connected),
        _neighbor_test("obstacles_excluded", grid, at((2, 3), (5, 4), (2, 2)), _no_unfree,
                       _unfree),
        _neighbor_test("bounds_excluded", grid, at((0, 0), (6, 6), (0, 3), (3, 6)), _in_bounds,
                       _unfree),
        _neighbor_test("snapped_fine_grid", fine, fine_states, _snapped, _off_grid,
                       where=f"Here the grid is anchored at {fmt_state(fine.start)}."),
        _neighbor_test("no_self_no_duplicates", grid, at((1, 1), (2, 3), (0, 0)),
                       _no_self_no_duplicates, _itself),
        Test("get_neighbors.returns_tuples", GROUP,
             (_case("open_space", grid, at(*OPEN_SPACE)),), _check_tuples),
    )
