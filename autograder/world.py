"""Worlds as data: the three kinds of planning problem the kit knows.

- :class:`RectWorld`: the HW2 world. A box of states with axis-aligned
  rectangular obstacles, searched on a grid of spacing ``resolution`` anchored
  at the start, with the exact collision and snapping rules of the given
  ``DetOccupancyGrid2D.is_free`` and ``AStar.snap_to_grid``.
- :class:`GridWorld`: unit cells on a ``width`` x ``height`` board, 4- or
  8-connected (the lesson's hand-run grid, MovingAI maps).
- :class:`GraphWorld`: an undirected weighted graph with named nodes (the
  lesson's 5-node Dijkstra example).

The classes are frozen: a world is a value. The geometry that needs the exact
HW2 floating-point behaviour (``is_free`` and ``snap`` of a RectWorld) lives
here, beside the data it reads, so that the oracle and every other consumer
agree bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import ClassVar

Point = tuple[float, float]
Rect = tuple[Point, Point]
Cell = tuple[int, int]

#: HW2 grows every obstacle by this fraction of the world's width (in x) and
#: height (in y), for safety (``DetOccupancyGrid2D.is_free``).
MARGIN_FRACTION = 0.01


def _point(value, what: str) -> Point:
    """Return ``value`` as a pair of finite floats, or raise ValueError."""
    try:
        x, y = value
        point = (float(x), float(y))
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pair of numbers, got {value!r}") from None
    if not all(math.isfinite(c) for c in point):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return point


def _cell(value, what: str) -> Cell:
    """Return ``value`` as a pair of ints, or raise ValueError."""
    try:
        x, y = value
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pair of integers, got {value!r}") from None
    if int(x) != x or int(y) != y:
        raise ValueError(f"{what} must be a pair of integers, got {value!r}")
    return (int(x), int(y))


@dataclass(frozen=True)
class RectWorld:
    """The HW2 world: a box with rectangular obstacles, searched on a grid.

    Parameters
    ----------
    name : str
        Short name, used in reports.
    width, height : float
        Size of the world. Each obstacle grows by 1% of ``width`` in x and
        1% of ``height`` in y (the given ``DetOccupancyGrid2D``).
    obstacles : tuple of ((x_lo, y_lo), (x_hi, y_hi))
        Axis-aligned rectangles, before the 1% growth.
    start, goal : (float, float)
        The grid is anchored at ``start``; the goal is snapped onto it.
    resolution : float
        Grid spacing.
    lo, hi : (float, float)
        Inclusive bounds of the state space; ``hi`` defaults to
        ``(width, height)``.
    """

    kind: ClassVar[str] = "rectangles"

    name: str
    width: float
    height: float
    obstacles: tuple[Rect, ...]
    start: Point
    goal: Point
    resolution: float = 1.0
    lo: Point = (0.0, 0.0)
    hi: Point | None = None
    # Thresholds of the grown obstacles, (x_min, x_max, y_min, y_max) each,
    # computed once with the given code's expressions.
    _grown: tuple[tuple[float, float, float, float], ...] = field(
        init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # the dataclass is frozen; normalise once here
        set_(self, "width", float(self.width))
        set_(self, "height", float(self.height))
        set_(self, "resolution", float(self.resolution))
        set_(self, "start", _point(self.start, "start"))
        set_(self, "goal", _point(self.goal, "goal"))
        set_(self, "lo", _point(self.lo, "lo"))
        hi = (self.width, self.height) if self.hi is None else self.hi
        set_(self, "hi", _point(hi, "hi"))
        obstacles = tuple(
            (_point(o[0], "obstacle corner"), _point(o[1], "obstacle corner"))
            for o in self.obstacles
        )
        set_(self, "obstacles", obstacles)
        self._validate()
        set_(self, "_grown", tuple(self._grow(o) for o in obstacles))

    def _validate(self) -> None:
        if not (self.width > 0 and self.height > 0):
            raise ValueError(f"width and height must be positive, got {self.width} x {self.height}")
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be positive, got {self.resolution}")
        if not (self.lo[0] <= self.hi[0] and self.lo[1] <= self.hi[1]):
            raise ValueError(f"bounds lo {self.lo} must not exceed hi {self.hi}")
        for (x_lo, y_lo), (x_hi, y_hi) in self.obstacles:
            if x_lo > x_hi or y_lo > y_hi:
                raise ValueError(
                    f"obstacle ({x_lo}, {y_lo}) - ({x_hi}, {y_hi}): lower corner exceeds upper"
                )

    def _grow(self, obstacle: Rect) -> tuple[float, float, float, float]:
        (x_lo, y_lo), (x_hi, y_hi) = obstacle
        # Same expressions, same float order, as DetOccupancyGrid2D.is_free.
        return (
            x_lo - self.width * MARGIN_FRACTION,
            x_hi + self.width * MARGIN_FRACTION,
            y_lo - self.height * MARGIN_FRACTION,
            y_hi + self.height * MARGIN_FRACTION,
        )

    def in_bounds(self, x: Point) -> bool:
        """Return True if ``x`` lies in the state space (bounds inclusive)."""
        return self.lo[0] <= x[0] <= self.hi[0] and self.lo[1] <= x[1] <= self.hi[1]

    def is_free(self, x: Point) -> bool:
        """Return True if ``x`` is in bounds and outside every grown obstacle.

        Bit-for-bit the HW2 rule: a state on a grown obstacle's edge is
        blocked, a state on the state-space boundary is inside.
        """
        if not self.in_bounds(x):
            return False
        for x_min, x_max, y_min, y_max in self._grown:
            if x_min <= x[0] <= x_max and y_min <= x[1] <= y_max:
                return False
        return True

    def snap(self, x: Point) -> Point:
        """Return the grid state nearest ``x``, exactly as ``snap_to_grid``.

        The formula ``res * round((x - ox) / res) + ox`` is kept in this
        float order (and with Python's round-half-to-even) so that states
        compare equal to the given code's.
        """
        res = self.resolution
        ox, oy = self.start
        return (res * round((x[0] - ox) / res) + ox, res * round((x[1] - oy) / res) + oy)

    def inflated(self, radius: float) -> RectWorld:
        """Return this world with every obstacle grown by ``radius`` on each side.

        This is Chapter 1's configuration-space step for a disk robot of that
        radius, with the Minkowski sum's rounded corners filled in (a square
        grow is conservative, never unsafe). The HW2 1% margin still applies
        on top.
        """
        if radius < 0 or not math.isfinite(radius):
            raise ValueError(f"inflation radius must be >= 0, got {radius}")
        grown = tuple(
            ((x_lo - radius, y_lo - radius), (x_hi + radius, y_hi + radius))
            for (x_lo, y_lo), (x_hi, y_hi) in self.obstacles
        )
        return replace(self, obstacles=grown)

    def describe(self) -> str:
        """One line naming the world's size, resolution, start and goal."""
        return (
            f"{self.kind} {self.width:g} x {self.height:g}, "
            f"{_count(len(self.obstacles), 'obstacle')}, resolution {self.resolution:g}, "
            f"start {_fmt(self.start)}, goal {_fmt(self.goal)}"
        )


@dataclass(frozen=True)
class GridWorld:
    """Unit cells on a board, x to the right and y up, (0, 0) bottom-left.

    Parameters
    ----------
    name : str
        Short name, used in reports.
    width, height : int
        Number of columns and rows; cells are ``(x, y)`` with
        ``0 <= x < width`` and ``0 <= y < height``.
    blocked : frozenset of (int, int)
        Obstacle cells.
    start, goal : (int, int)
        Start and goal cells.
    connectivity : {4, 8}
        4: moves along the axes, cost 1. 8: also diagonals, cost sqrt(2).
    """

    kind: ClassVar[str] = "grid"

    name: str
    width: int
    height: int
    blocked: frozenset[Cell]
    start: Cell
    goal: Cell
    connectivity: int = 8

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if int(self.width) != self.width or int(self.height) != self.height:
            raise ValueError(f"grid size must be integers, got {self.width} x {self.height}")
        set_(self, "width", int(self.width))
        set_(self, "height", int(self.height))
        if self.width < 1 or self.height < 1:
            raise ValueError(f"grid size must be at least 1 x 1, got {self.width} x {self.height}")
        if self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity!r}")
        set_(self, "blocked", frozenset(_cell(c, "blocked cell") for c in self.blocked))
        set_(self, "start", _cell(self.start, "start"))
        set_(self, "goal", _cell(self.goal, "goal"))
        for what, cell in [("start", self.start), ("goal", self.goal), *(
            ("blocked cell", c) for c in self.blocked
        )]:
            if not self.in_bounds(cell):
                raise ValueError(f"{what} {cell} is outside the {self.width} x {self.height} grid")

    def in_bounds(self, cell: Cell) -> bool:
        """Return True if ``cell`` is on the board."""
        return 0 <= cell[0] < self.width and 0 <= cell[1] < self.height

    def is_free(self, cell: Cell) -> bool:
        """Return True if ``cell`` is on the board and not blocked."""
        return self.in_bounds(cell) and tuple(cell) not in self.blocked

    def rows(self) -> list[str]:
        """The board as text, top row (highest y) first: ``.`` free, ``#`` blocked."""
        return [
            "".join("#" if (x, y) in self.blocked else "." for x in range(self.width))
            for y in reversed(range(self.height))
        ]

    def describe(self) -> str:
        """One line naming the board's size, connectivity, start and goal."""
        return (
            f"{self.kind} {self.width} x {self.height}, {self.connectivity}-connected, "
            f"{_count(len(self.blocked), 'blocked cell')}, "
            f"start {_fmt(self.start)}, goal {_fmt(self.goal)}"
        )


@dataclass(frozen=True)
class GraphWorld:
    """An undirected weighted graph with named nodes.

    Parameters
    ----------
    name : str
        Short name, used in reports.
    edges : tuple of (str, str, float)
        Each edge once; weights are non-negative.
    start, goal : str
        Node names; both must appear in some edge unless they are equal.
    """

    kind: ClassVar[str] = "graph"

    name: str
    edges: tuple[tuple[str, str, float], ...]
    start: str
    goal: str

    def __post_init__(self) -> None:
        edges = tuple((str(u), str(v), float(w)) for u, v, w in self.edges)
        object.__setattr__(self, "edges", edges)
        seen = set()
        for u, v, w in edges:
            if u == v:
                raise ValueError(f"edge {u}-{v} is a self-loop")
            if not (w >= 0 and math.isfinite(w)):
                raise ValueError(f"edge {u}-{v} has weight {w}; weights must be finite and >= 0")
            key = frozenset((u, v))
            if key in seen:
                raise ValueError(f"edge {u}-{v} is given twice")
            seen.add(key)
        nodes = set(self.nodes())
        for what, node in [("start", self.start), ("goal", self.goal)]:
            if node not in nodes and self.start != self.goal:
                raise ValueError(f"{what} {node!r} is not a node of any edge")

    def nodes(self) -> list[str]:
        """Node names in order of first appearance in ``edges``."""
        return list(dict.fromkeys(n for u, v, _ in self.edges for n in (u, v)))

    def describe(self) -> str:
        """One line naming the graph's size, start and goal."""
        return (
            f"{self.kind}, {_count(len(self.nodes()), 'node')}, {_count(len(self.edges), 'edge')}, "
            f"start {self.start}, goal {self.goal}"
        )


World = RectWorld | GridWorld | GraphWorld


def _fmt(point) -> str:
    return "(" + ", ".join(f"{c:g}" for c in point) + ")"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"
