"""The kit's own planners: one best-first search, four priority rules.

Chapter 3 of the lesson's point is that Dijkstra, A*, weighted A* and greedy
best-first are one loop with a different "which node next" rule. So there is
one :func:`search`, in the style of networkx's ``astar_path`` (a heap with a
counter for stable ties, a closed set, lazy deletion of stale heap entries),
and a ``priority`` argument:

============  ==================  ==============================
priority      pops lowest         guarantee
============  ==================  ==============================
dijkstra      g                   optimal
astar         g + h               optimal if h is admissible
weighted      g + eps * h         cost <= eps * C* (h consistent)
greedy        h                   none
============  ==================  ==============================

Ties on the priority go to the larger g (the state deeper along its path),
then to the state that entered the open set first, as in the handout's
``find_best_est_cost_through``. The search runs on any
:class:`~autograder.oracle.Oracle`, so it never sees a world's details.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable, Hashable
from dataclasses import dataclass

from autograder.oracle import GridOracle, Oracle

PRIORITIES = ("dijkstra", "astar", "weighted", "greedy")
HEURISTICS = ("euclidean", "manhattan", "zero")


@dataclass(frozen=True)
class SearchResult:
    """What one search found.

    Attributes
    ----------
    path : list of states, or None
        Start to goal inclusive; None if the goal was not reached.
    cost : float or None
        Summed step costs of ``path``; None if there is no path.
    expanded : list of states
        Every state popped from the open set, in order. As in the lesson's
        tables the goal, popped last, is counted; HW2's ``get_neighbors``
        is called for all of them but the goal.
    """

    path: list | None
    cost: float | None
    expanded: list


def natural_heuristic(oracle: Oracle) -> str:
    """The admissible heuristic the lesson pairs with the world.

    Manhattan on a 4-connected grid (exact there), Euclidean on the
    8-connected worlds, zero on a graph (its nodes have no coordinates).
    """
    if oracle.position(oracle.start) is None:
        return "zero"
    if isinstance(oracle, GridOracle) and oracle.world.connectivity == 4:
        return "manhattan"
    return "euclidean"


def heuristic_function(oracle: Oracle, name: str) -> Callable[[Hashable], float]:
    """Return ``h(x)``, the named estimate of the cost from ``x`` to the goal.

    Raises
    ------
    ValueError
        For an unknown name, or a geometric heuristic on a graph world.
    """
    if name not in HEURISTICS:
        raise ValueError(f"unknown heuristic {name!r}; expected one of {', '.join(HEURISTICS)}")
    if name == "zero":
        return lambda x: 0.0
    goal = oracle.position(oracle.goal)
    if goal is None:
        raise ValueError(f"the {name} heuristic needs coordinates; this world has none (use zero)")
    if name == "euclidean":
        return lambda x: math.dist(oracle.position(x), goal)
    return lambda x: sum(abs(a - b) for a, b in zip(oracle.position(x), goal, strict=True))


def search(
    oracle: Oracle,
    priority: str = "astar",
    eps: float = 1.0,
    heuristic: str | None = None,
) -> SearchResult:
    """Best-first search from ``oracle.start`` to ``oracle.goal``.

    Parameters
    ----------
    oracle : Oracle
        The world to search (its ``neighbors`` give the graph).
    priority : {'dijkstra', 'astar', 'weighted', 'greedy'}
        The rule for which open state to pop next (see the module docstring).
    eps : float
        The heuristic's weight; only for ``priority='weighted'``.
    heuristic : {'euclidean', 'manhattan', 'zero'}, optional
        Defaults to :func:`natural_heuristic` of the world.

    Returns
    -------
    SearchResult
    """
    rank = _priority_rule(priority, eps)
    h = heuristic_function(oracle, heuristic or natural_heuristic(oracle))
    start, goal = oracle.start, oracle.goal
    g = {start: 0.0}
    parent: dict = {start: None}
    entered = {start: 0}  # first entry into the open set: the last tie-break
    counter = itertools.count(1)
    heap = [(rank(0.0, h(start)), -0.0, 0, start)]
    closed: set = set()
    expanded: list = []
    while heap:
        _, neg_g, _, x = heapq.heappop(heap)
        if x in closed or -neg_g != g[x]:
            continue  # a stale entry: x was closed, or reached more cheaply since
        closed.add(x)
        expanded.append(x)
        if x == goal:
            return SearchResult(_walk_back(parent, goal), g[goal], expanded)
        for n, step in oracle.neighbors(x):
            if n in closed:
                continue
            candidate = g[x] + step
            if candidate < g.get(n, math.inf):
                g[n], parent[n] = candidate, x
                if n not in entered:
                    entered[n] = next(counter)
                heapq.heappush(heap, (rank(candidate, h(n)), -candidate, entered[n], n))
    return SearchResult(None, None, expanded)


def _priority_rule(priority: str, eps: float) -> Callable[[float, float], float]:
    """Return ``rank(g, h)`` for the named priority."""
    if priority not in PRIORITIES:
        raise ValueError(f"unknown priority {priority!r}; expected one of {', '.join(PRIORITIES)}")
    if not (math.isfinite(eps) and eps >= 0):
        raise ValueError(f"eps must be finite and >= 0, got {eps}")
    if priority != "weighted" and eps != 1.0:
        raise ValueError(f"eps applies to priority='weighted' only, not {priority!r}")
    rules = {
        "dijkstra": lambda g, h: g,
        "astar": lambda g, h: g + h,
        "weighted": lambda g, h: g + eps * h,
        "greedy": lambda g, h: h,
    }
    return rules[priority]


def _walk_back(parent: dict, goal: Hashable) -> list:
    path = [goal]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])
    return path[::-1]
