"""Check a returned path against the world, with the judge's own geometry."""

from __future__ import annotations

from .problems import Problem, State
from .verdict import Verdict, failed, passed

TOLERANCE = 1e-6


def decode_path(raw) -> list[State] | str:
    """Return the path as states, or a sentence saying why it is not one."""
    if raw is None:
        return "`path` is None"
    if not isinstance(raw, list):
        return f"`path` is not a list of states ({_describe(raw)})"
    states = []
    for i, item in enumerate(raw):
        if not (isinstance(item, list) and len(item) == 2
                and all(isinstance(c, float) for c in item)):
            return f"`path[{i}]` is not a state ({_describe(item)})"
        states.append((item[0], item[1]))
    return states


# How a returned path can be written out wrong while the route in it is right.
SLIPS = {
    "reversed": "runs from x_goal to x_init: it is reversed (`reconstruct_path` already "
                "returns it start-first)",
    "start_missing": "leaves out x_init, the first state",
    "goal_missing": "leaves out x_goal, the last state",
    "ends_missing": "leaves out both x_init and x_goal",
}


def route_of(problem: Problem, path: list[State]) -> tuple[list[State], str | None]:
    """The route a path describes, and the slip in how it was written out.

    A path that is reversed, or lacks its first or last state (where the
    missing end is a grid neighbour of the one given), still shows which
    route the search found; its cost is judged on that route, and the slip
    by ``solve.path_order`` alone.
    """
    start, goal = problem.start, problem.goal
    if path and path[0] != start and path[0] == goal and path[-1] == start:
        return path[::-1], "reversed"
    if not path:
        return ([start], "start_missing") if start == goal else (path, None)
    head = [start] if path[0] != start and _adjacent(problem, start, path[0]) else []
    tail = [goal] if path[-1] != goal and _adjacent(problem, path[-1], goal) else []
    slip = {(True, False): "start_missing", (False, True): "goal_missing",
            (True, True): "ends_missing"}.get((bool(head), bool(tail)))
    return head + path + tail, slip


def _adjacent(problem: Problem, a: State, b: State) -> bool:
    return any(n == b for n, _ in problem.neighbors(a))


def check_path(problem: Problem, raw, optimal: float | None) -> Verdict:
    """Judge the route of a path: right ends, grid neighbours, free, and optimal.

    A slip in how the path is written out (see :func:`route_of`) is noted in
    the message and the evidence (``slip``), not failed here.

    Parameters
    ----------
    problem : Problem
        The world.
    raw : object
        The observed path.
    optimal : float or None
        The oracle's optimal cost; None skips the optimality check.
    """
    path = decode_path(raw)
    if isinstance(path, str):
        return failed(f"solve() returned True but {path}.", path_problem="not_a_path")
    path, slip = route_of(problem, path)
    verdict = _check_route(problem, path, optimal)
    if slip:
        verdict.evidence["slip"] = slip
        verdict.message += (f" The path was judged as the route it describes, though "
                            f"the path {SLIPS[slip]}; `solve.path_order` judges that.")
    return verdict


def _check_route(problem: Problem, path: list[State], optimal: float | None) -> Verdict:
    show = problem.label
    start, goal = problem.start, problem.goal
    if not path:
        return failed("solve() returned True but `path` is empty.", path_problem="empty")
    if path[0] != start:
        return failed(f"The path starts at {show(path[0])}, not at x_init {show(start)}.",
                      path_problem="wrong_start")
    if path[-1] != goal:
        return failed(f"The path ends at {show(path[-1])}, not at x_goal {show(goal)}.",
                      path_problem="wrong_end")
    off_grid = next((s for s in path if not problem.on_grid(s)), None)
    if off_grid is not None:
        return failed(
            f"The path visits {off_grid!r}, which is not a grid state: it differs from its "
            "snapped value (float drift, or a state that is not free).",
            path_problem="off_grid", state=list(off_grid),
            near_grid=_rounding_away(problem, off_grid))
    cost = 0.0
    for a, b in zip(path, path[1:], strict=False):
        step = next((c for n, c in problem.neighbors(a) if n == b), None)
        if step is None:
            return failed(
                f"The path steps from {show(a)} to {show(b)}, which are not neighbours on the "
                "grid (or the second is not a free grid state).", path_problem="bad_step",
                step=[list(a), list(b)])
        cost += step
    evidence = {"cost": cost, "optimal": optimal, "length": len(path)}
    if optimal is not None and cost > optimal + TOLERANCE * max(1.0, optimal):
        return failed(
            f"The path is valid but costs {cost:.4f}; the optimal cost is {optimal:.4f}.",
            path_problem="suboptimal", **evidence)
    return passed(f"Valid path of cost {cost:.4f} (optimal {optimal:.4f})." if optimal is not None
                  else f"Valid path of cost {cost:.4f}.", **evidence)


def _describe(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:80] + "..."


def _rounding_away(problem: Problem, state: State) -> bool:
    """True if ``state`` is a rounding error away from a grid state (float drift)."""
    if problem.snap is None:
        return False
    near = problem.snap(state)
    gap = max(abs(a - b) for a, b in zip(state, near, strict=True))
    return problem.on_grid(near) and gap < 1e-9
