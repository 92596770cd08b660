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


def check_path(problem: Problem, raw, optimal: float | None) -> Verdict:
    """Judge a path: right ends, grid neighbours, free, and optimal.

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
    show = problem.label
    start, goal = problem.start, problem.goal
    if not path:
        return failed("solve() returned True but `path` is empty.", path_problem="empty")
    if path[0] != start:
        if path[0] == goal and path[-1] == start:
            return failed(
                f"The path runs from the goal {show(goal)} to the start {show(start)}: it is "
                "reversed. `reconstruct_path` already returns it start-first.",
                path_problem="reversed")
        if any(n == path[0] for n, _ in problem.neighbors(start)):
            return failed(
                f"The path starts at {show(path[0])}, a neighbour of the start "
                f"{show(start)}: the start state itself is missing.", path_problem="start_missing")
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
            path_problem="off_grid", state=list(off_grid))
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
