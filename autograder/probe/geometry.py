"""Geometry of the lesson's toy worlds, as method overrides.

The lesson's point is that only the neighbour rule and the cost change
between a weighted graph, a 4-connected grid and the HW2 world; the search
loop does not. So the 5-node graph and the 4x4 grid are run through the
student's own ``solve()`` with ``is_free``, ``distance`` and
``get_neighbors`` replaced by the world's. The description arrives as plain
data in the request; nothing here knows what the run should produce.
"""

from __future__ import annotations

import math


def graph_overrides(spec: dict) -> dict:
    """Methods for a weighted graph searched with h = 0.

    ``spec`` holds ``nodes`` (name -> [x, y] state), ``edges``
    ([name, name, weight]), ``goal`` and ``virtual_goal`` (a state). The
    handout's ``solve()`` uses ``distance(x, x_goal)`` as its heuristic, so
    the search aims at a virtual goal joined to the real goal by a zero-cost
    edge: every heuristic value is then 0 and the real edge costs stay intact.
    """
    state_of = {name: tuple(xy) for name, xy in spec["nodes"].items()}
    virtual = tuple(spec["virtual_goal"])
    goal = state_of[spec["goal"]]
    adjacency: dict[tuple, list[tuple]] = {s: [] for s in state_of.values()}
    weight: dict[tuple[tuple, tuple], float] = {}
    for a, b, w in spec["edges"]:
        sa, sb = state_of[a], state_of[b]
        adjacency[sa].append(sb)
        adjacency[sb].append(sa)
        weight[sa, sb] = weight[sb, sa] = float(w)
    adjacency[goal].append(virtual)
    adjacency[virtual] = [goal]
    weight[goal, virtual] = weight[virtual, goal] = 0.0

    def is_free(self, x):
        return tuple(x) in adjacency

    def distance(self, x1, x2):
        if tuple(x2) == virtual or tuple(x1) == virtual:
            return weight.get((tuple(x1), tuple(x2)), 0.0)
        return weight.get((tuple(x1), tuple(x2)), math.inf)

    def get_neighbors(self, x):
        return list(adjacency.get(tuple(x), []))

    return {"is_free": is_free, "distance": distance, "get_neighbors": get_neighbors}


def grid4_overrides(spec: dict) -> dict:
    """Methods for a 4-connected unit grid with the Manhattan heuristic.

    ``spec`` holds ``width``, ``height`` (cells 0..width-1, 0..height-1) and
    ``blocked`` (a list of [x, y] cells). Neighbours come in the lesson's
    order: +x, +y, -x, -y.
    """
    width, height = spec["width"], spec["height"]
    blocked = {tuple(cell) for cell in spec["blocked"]}

    def is_free(self, x):
        return 0 <= x[0] < width and 0 <= x[1] < height and (x[0], x[1]) not in blocked

    def distance(self, x1, x2):
        return abs(x1[0] - x2[0]) + abs(x1[1] - x2[1])

    def get_neighbors(self, x):
        steps = ((1, 0), (0, 1), (-1, 0), (0, -1))
        candidates = [(x[0] + dx, x[1] + dy) for dx, dy in steps]
        return [c for c in candidates if is_free(self, c)]

    return {"is_free": is_free, "distance": distance, "get_neighbors": get_neighbors}


OVERRIDES = {"graph": graph_overrides, "grid4": grid4_overrides}
