"""The judge's oracle: ground truth about a world, computed independently.

The judge never trusts a submission's own account of costs or optimality. It
asks an :class:`Oracle` instead, built from a world (see
:mod:`autograder.world`) by :func:`oracle_for`. The oracle turns the world
into a networkx graph and answers with networkx's shortest-path functions,
so it shares no code with ``solutions/`` or the probe: a bug there cannot
hide itself by agreeing with its twin.

The graph follows the HW2 handout:

- RectWorld: nodes are the free states ``res * i + ox`` (per axis, indices
  ``(i, j)`` whose state lies within the inclusive bounds), computed with the
  same float formula as ``snap_to_grid`` so that they compare equal bit for
  bit; edges join free 8-neighbours, with Euclidean cost.
- GridWorld: free cells, 4- or 8-connected, cost 1 or sqrt(2).
- GraphWorld: the given edges.

The start is always a node, even when blocked, because HW2's ``solve()``
expands ``x_init`` without checking it; the goal is a node only when free
(or equal to the start). Nothing is cached globally; each query recomputes,
and the caller keeps what it wants to reuse.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable

import networkx as nx

from autograder.world import GraphWorld, GridWorld, RectWorld, World

# Neighbour order of the lattices: the axis moves counter-clockwise from +x
# (the order of the lesson's 4x4 table), then the diagonals likewise.
AXIS_STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1))
DIAGONAL_STEPS = ((1, 1), (-1, 1), (-1, -1), (1, -1))
# Each undirected lattice edge is added once, from one of its ends.
_FORWARD_STEPS = ((1, 0), (0, 1), (1, 1), (1, -1))

State = Hashable
Index = tuple[int, int]


def oracle_for(world: World) -> Oracle:
    """Build the oracle of ``world``.

    Parameters
    ----------
    world : RectWorld, GridWorld or GraphWorld

    Returns
    -------
    Oracle
    """
    if isinstance(world, RectWorld):
        return RectOracle(world)
    if isinstance(world, GridWorld):
        return GridOracle(world)
    if isinstance(world, GraphWorld):
        return GraphOracle(world)
    raise TypeError(f"not a world: {world!r}")


class Oracle:
    """Ground truth about one world; build it with :func:`oracle_for`.

    Attributes
    ----------
    world : World
        The world the oracle describes.
    graph : networkx.Graph
        The search graph; edge attribute ``weight`` is the step cost.
    start, goal : state
        The start and the (snapped) goal, as states of ``graph``.
    """

    def __init__(self, world: World, graph: nx.Graph, start: State, goal: State) -> None:
        self.world = world
        self.graph = graph
        self.start = start
        self.goal = goal

    # -- geometry: per kind of world ---------------------------------------

    def is_free(self, x) -> bool:
        """Return True if ``x`` is a collision-free state."""
        raise NotImplementedError

    def snap(self, x) -> State:
        """Return the grid state that ``x`` snaps to."""
        raise NotImplementedError

    def on_grid(self, x) -> bool:
        """Return True if ``x`` equals its snapped value exactly."""
        raise NotImplementedError

    def position(self, x) -> tuple[float, float] | None:
        """Return the planar coordinates of ``x``, or None if it has none."""
        raise NotImplementedError

    def neighbors(self, x) -> list[tuple[State, float]]:
        """Return ``[(neighbour, step cost), ...]`` of ``x`` in a fixed order."""
        raise NotImplementedError

    # -- graph queries: shared ---------------------------------------------

    def states(self) -> list[State]:
        """Every node of the search graph (the free states, and the start)."""
        return list(self.graph.nodes)

    def step_cost(self, a, b) -> float | None:
        """Return the cost of the step ``a -> b``, or None if it is no edge."""
        a, b = _key(a), _key(b)
        if a is None or b is None or not self.graph.has_edge(a, b):
            return None
        return self.graph.edges[a, b]["weight"]

    def path_cost(self, path: Iterable) -> float | None:
        """Return the summed step costs of ``path``, or None if a step is no edge.

        A one-state path costs 0 (when the state is a node).
        """
        path = list(path)
        if not path or _key(path[0]) not in self.graph:
            return None
        total = 0.0
        for a, b in zip(path, path[1:], strict=False):  # consecutive pairs
            cost = self.step_cost(a, b)
            if cost is None:
                return None
            total += cost
        return total

    def optimal_cost(self) -> float | None:
        """Return the cost C* of a cheapest start-goal path, or None if unreachable."""
        found = self._shortest()
        return None if found is None else found[0]

    def optimal_path(self) -> list | None:
        """Return one cheapest start-goal path (both ends included), or None."""
        found = self._shortest()
        return None if found is None else found[1]

    def cost_to_arrive(self) -> dict[State, float]:
        """Return g*: the optimal cost from the start to every reachable state."""
        return _lengths(self.graph, self.start)

    def cost_to_go(self) -> dict[State, float]:
        """Return h*: the optimal cost from every state that can reach the goal.

        A blocked start is only ever left, never passed through, so it is
        kept out of the other states' routes and given its own value last.
        """
        if self.goal not in self.graph:
            return {}
        if self.start == self.goal or self.is_free(self.start):
            return _lengths(self.graph, self.goal)
        h = _lengths(nx.restricted_view(self.graph, [self.start], []), self.goal)
        via = [cost + h[n] for n, cost in self.neighbors(self.start) if n in h]
        if via:
            h[self.start] = min(via)
        return h

    def _shortest(self) -> tuple[float, list] | None:
        if self.goal not in self.graph:
            return None
        try:
            cost, path = nx.single_source_dijkstra(
                self.graph, self.start, target=self.goal, weight="weight"
            )
        except nx.NetworkXNoPath:
            return None
        return float(cost), path


class _LatticeOracle(Oracle):
    """Shared machinery of the two grid worlds: states indexed by (i, j)."""

    steps: tuple[Index, ...] = AXIS_STEPS + DIAGONAL_STEPS

    def __init__(self, world: World, free: dict[Index, State], start: State, goal: State):
        self._free = free
        graph = nx.Graph()
        graph.add_nodes_from(free.values())
        graph.add_edges_from(self._edges())
        if start not in graph:
            # A blocked or out-of-bounds start: HW2's solve() still expands it.
            graph.add_node(start)
            around = self._around(self._index(start), start)
            graph.add_edges_from((start, n, {"weight": c}) for n, c in around)
        super().__init__(world, graph, start, goal)

    def _index(self, p: tuple) -> Index:
        raise NotImplementedError

    def _edges(self):
        steps = [s for s in _FORWARD_STEPS if s in self.steps]
        for (i, j), a in self._free.items():
            for di, dj in steps:
                b = self._free.get((i + di, j + dj))
                if b is not None:
                    yield a, b, {"weight": math.dist(a, b)}

    def _around(self, index: Index, p: tuple) -> list[tuple[State, float]]:
        i, j = index
        out = []
        for di, dj in self.steps:
            n = self._free.get((i + di, j + dj))
            if n is not None:
                out.append((n, math.dist(p, n)))
        return out

    def neighbors(self, x) -> list[tuple[State, float]]:
        """Return the free states one step from ``snap(x)``, with Euclidean costs.

        Order: +x, +y, -x, -y, then (for 8-connectivity) the diagonals
        counter-clockwise from (+x, +y). The cost is measured from ``x``
        itself, which for an on-grid ``x`` is the edge weight.
        """
        p = _point(x)
        if p is None:
            return []
        return self._around(self._index(p), p)

    def position(self, x) -> tuple[float, float] | None:
        """Return ``x`` as floats (lattice states are their own coordinates)."""
        p = _point(x)
        return None if p is None else (float(p[0]), float(p[1]))


class RectOracle(_LatticeOracle):
    """Oracle of a :class:`~autograder.world.RectWorld` (HW2 semantics)."""

    def __init__(self, world: RectWorld) -> None:
        self.world = world
        res, (ox, oy) = world.resolution, world.start
        xs = _axis(world.lo[0], world.hi[0], ox, res)
        ys = _axis(world.lo[1], world.hi[1], oy, res)
        free = {}
        for i, x in xs:
            for j, y in ys:
                if world.is_free((x, y)):
                    free[i, j] = (x, y)
        super().__init__(world, free, world.start, world.snap(world.goal))

    def _index(self, p: tuple) -> Index:
        res, (ox, oy) = self.world.resolution, self.world.start
        return (round((p[0] - ox) / res), round((p[1] - oy) / res))

    def is_free(self, x) -> bool:
        """HW2's rule: within the inclusive bounds and outside every grown obstacle."""
        p = _point(x)
        return p is not None and self.world.is_free(p)

    def snap(self, x) -> State:
        """``snap_to_grid``: ``res * round((x - ox) / res) + ox`` per axis."""
        return self.world.snap(x)

    def on_grid(self, x) -> bool:
        """Return True if ``x`` equals ``snap(x)`` bit for bit (up to -0.0 == 0.0)."""
        p = _point(x)
        return p is not None and self.world.snap(p) == p


class GridOracle(_LatticeOracle):
    """Oracle of a :class:`~autograder.world.GridWorld`."""

    def __init__(self, world: GridWorld) -> None:
        self.world = world
        if world.connectivity == 4:
            self.steps = AXIS_STEPS
        free = {
            (x, y): (x, y)
            for y in range(world.height)
            for x in range(world.width)
            if (x, y) not in world.blocked
        }
        super().__init__(world, free, world.start, world.goal)

    def _index(self, p: tuple) -> Index:
        return (round(p[0]), round(p[1]))

    def is_free(self, x) -> bool:
        """Return True if ``x`` is a cell of the board that is not blocked."""
        return self.on_grid(x) and self.world.is_free(self._index(_point(x)))

    def snap(self, x) -> State:
        """Return the cell nearest ``x``."""
        return self._index(x)

    def on_grid(self, x) -> bool:
        """Return True if both coordinates of ``x`` are whole numbers."""
        p = _point(x)
        return p is not None and self._index(p) == p


class GraphOracle(Oracle):
    """Oracle of a :class:`~autograder.world.GraphWorld`."""

    def __init__(self, world: GraphWorld) -> None:
        graph = nx.Graph()
        graph.add_nodes_from([world.start, world.goal])
        graph.add_weighted_edges_from(world.edges)
        super().__init__(world, graph, world.start, world.goal)

    def is_free(self, x) -> bool:
        """Return True if ``x`` is a node of the graph."""
        return self.on_grid(x)

    def snap(self, x) -> State:
        """Nodes are already discrete: return ``x`` unchanged."""
        return x

    def on_grid(self, x) -> bool:
        """Return True if ``x`` is a node of the graph."""
        try:
            return x in self.graph
        except TypeError:  # unhashable
            return False

    def position(self, x) -> tuple[float, float] | None:
        """Graph nodes have no coordinates: always None."""
        return None

    def neighbors(self, x) -> list[tuple[State, float]]:
        """Return the adjacent nodes of ``x`` with edge weights, in file order."""
        if not self.on_grid(x):
            return []
        return [(n, data["weight"]) for n, data in self.graph[x].items()]


def _lengths(graph: nx.Graph, source: State) -> dict[State, float]:
    """Dijkstra distances from ``source`` to every node it reaches, as floats."""
    found = nx.single_source_dijkstra_path_length(graph, source, weight="weight")
    return {node: float(cost) for node, cost in found.items()}


def _axis(lo: float, hi: float, origin: float, res: float) -> list[tuple[int, float]]:
    """Return ``(i, res * i + origin)`` for every index whose state is in [lo, hi].

    The candidate range is padded by one on each side and then filtered with
    the exact float formula, so rounding in the division cannot drop or add
    a boundary state.
    """
    first = math.floor((lo - origin) / res) - 1
    last = math.ceil((hi - origin) / res) + 1
    return [(i, s) for i in range(first, last + 1) if lo <= (s := res * i + origin) <= hi]


def _point(x) -> tuple | None:
    """Return ``x`` as a 2-tuple of real numbers, or None if it is not one.

    The values are kept as given (not converted), so bit patterns survive.
    """
    try:
        a, b = x
        if not (math.isfinite(a) and math.isfinite(b)):
            return None
    except (TypeError, ValueError):
        return None
    return (a, b)


def _key(x) -> Hashable | None:
    """Return ``x`` in the hashable form the graph uses, or None."""
    if isinstance(x, str):
        return x
    try:
        key = tuple(x)
        hash(key)
    except TypeError:
        return None
    return key
