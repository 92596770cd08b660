"""The judge's view of each world a solve case runs on.

A :class:`Problem` is what the replay needs: the start and goal as the probe
sees them, the neighbour relation with costs, the heuristic the handout
prescribes for that world, and a readable name for each state. It also knows
how to describe the world to the probe (plain data, no expectations).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from autograder.oracle import oracle_for
from autograder.world import GraphWorld, GridWorld, RectWorld

State = tuple[float, float]


@dataclass
class Problem:
    """A search problem as the judge replays it.

    Attributes
    ----------
    name : str
        The world's name.
    start, goal : State
        Snapped start and goal, as the probe's states.
    neighbors : callable
        ``neighbors(s) -> list[(state, cost)]``.
    h : callable
        The heuristic the handout prescribes for this world.
    label : callable
        ``label(s) -> str | None``; None hides a state from tables.
    world_spec : dict
        The world for the probe's constructor.
    geometry : dict or None
        ``{"geometry": kind, "geometry_spec": {...}}`` for toy worlds.
    """

    name: str
    start: State
    goal: State
    neighbors: Callable[[State], list[tuple[State, float]]]
    h: Callable[[State], float]
    label: Callable[[State], str | None]
    on_grid: Callable[[State], bool]
    world_spec: dict
    geometry: dict | None = None
    oracle: object = field(default=None, repr=False)
    goal_label: str | None = None  # the goal's name when the searched goal is hidden
    snap: Callable[[State], State] | None = None  # the grid's snap_to_grid, where it has one

    @property
    def goal_name(self) -> str:
        """The goal as the student knows it."""
        return self.goal_label or self.label(self.goal) or repr(self.goal)

    def case_fields(self) -> dict:
        """The part of a solve case that describes the world."""
        fields = {"world": self.world_spec}
        if self.geometry:
            fields.update(self.geometry)
        return fields


def rect_spec(world: RectWorld) -> dict:
    """Describe a RectWorld to the probe's constructor."""
    return {
        "width": world.width, "height": world.height,
        "lo": list(world.lo), "hi": list(world.hi),
        "obstacles": [[list(lo), list(hi)] for lo, hi in world.obstacles],
        "start": list(world.start), "goal": list(world.goal),
        "resolution": world.resolution,
    }


def rect_problem(world: RectWorld) -> Problem:
    """The HW2 world: 8-connected, Euclidean costs and heuristic."""
    oracle = oracle_for(world)
    goal = oracle.goal
    return Problem(
        name=world.name, start=oracle.start, goal=goal,
        neighbors=oracle.neighbors,
        h=lambda s: math.hypot(s[0] - goal[0], s[1] - goal[1]),
        label=lambda s: f"({s[0]:g}, {s[1]:g})", on_grid=oracle.on_grid, snap=world.snap,
        world_spec=rect_spec(world), oracle=oracle,
    )


def grid4_problem(world: GridWorld) -> Problem:
    """The lesson's 4-connected grid with the Manhattan heuristic."""
    oracle = oracle_for(world)
    goal = world.goal
    spec = {"width": world.width - 1, "height": world.height - 1, "lo": [0, 0],
            "hi": [world.width - 1, world.height - 1], "obstacles": [],
            "start": list(world.start), "goal": list(goal), "resolution": 1}
    geometry = {"width": world.width, "height": world.height,
                "blocked": sorted(list(c) for c in world.blocked)}
    return Problem(
        name=world.name, start=tuple(world.start), goal=tuple(goal),
        neighbors=oracle.neighbors,
        h=lambda s: abs(s[0] - goal[0]) + abs(s[1] - goal[1]),
        label=lambda s: f"({s[0]:g},{s[1]:g})", on_grid=oracle.on_grid,
        world_spec=spec, geometry={"geometry": "grid4", "geometry_spec": geometry},
        oracle=oracle,
    )


def graph_problem(world: GraphWorld) -> Problem:
    """A weighted graph searched with h = 0 through a virtual goal.

    Node i becomes state (i, 0); the virtual goal, joined to the real goal by
    a zero-cost edge, is state (n, 0) and is hidden from tables.
    """
    names = world.nodes()
    state_of = {name: (float(i), 0.0) for i, name in enumerate(names)}
    virtual = (float(len(names)), 0.0)
    name_of = {s: n for n, s in state_of.items()}
    adjacency: dict[State, list[tuple[State, float]]] = {s: [] for s in state_of.values()}
    for a, b, w in world.edges:
        adjacency[state_of[a]].append((state_of[b], float(w)))
        adjacency[state_of[b]].append((state_of[a], float(w)))
    adjacency[state_of[world.goal]].append((virtual, 0.0))
    adjacency[virtual] = [(state_of[world.goal], 0.0)]
    spec = {"width": len(names) + 1, "height": 1, "lo": [0, 0], "hi": [len(names), 0],
            "obstacles": [], "start": list(state_of[world.start]), "goal": list(virtual),
            "resolution": 1}
    geometry = {"nodes": {n: list(s) for n, s in state_of.items()},
                "edges": [[a, b, w] for a, b, w in world.edges],
                "goal": world.goal, "virtual_goal": list(virtual)}
    return Problem(
        name=world.name, start=state_of[world.start], goal=virtual,
        neighbors=lambda s: adjacency.get(s, []),
        h=lambda s: 0.0,
        label=name_of.get, on_grid=lambda s: s in adjacency,
        world_spec=spec, geometry={"geometry": "graph", "geometry_spec": geometry},
        goal_label=world.goal,
    )
