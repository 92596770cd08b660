"""The worlds of the rubric's hidden cases.

Each world is chosen to expose a class of bug, and kept small so the whole
rubric costs well under a second on a typical solve. The cluttered worlds
were drawn once from seeded random rectangles and frozen here as literals,
so no random stream decides a grade.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from autograder.world import RectWorld

from .placement import shifted, shifts

_REGISTERED: list[RectWorld] = []


def hidden(world: RectWorld) -> RectWorld:
    """Register ``world`` as a hidden world where it is defined, and return it.

    Registration is what gives a world its placement per submission and its
    picture in feedback; doing it at the definition means none can lack them.
    """
    _REGISTERED.append(world)
    return world


# is_free: a non-square world, so a margin taken from the wrong axis shows
# (x margin 0.1, y margin 0.08).
FREE_CHECKS = hidden(RectWorld(
    "free_checks", width=10, height=8,
    obstacles=(((3, 3), (5, 5)), ((7, 1), (8, 6))),
    start=(1, 1), goal=(9, 7),
))

# is_free asked about the planner's own start and goal where they are not free:
# the same box, with x_init in an obstacle and x_goal beyond a bound, and the
# other way round.
OWN_ENDS = (
    hidden(RectWorld("own_ends_a", width=10, height=8, obstacles=FREE_CHECKS.obstacles,
              start=(4, 4), goal=(12, 4))),
    hidden(RectWorld("own_ends_b", width=10, height=8, obstacles=FREE_CHECKS.obstacles,
              start=(-1, 2), goal=(7.5, 3.5), resolution=0.5)),
)

# get_neighbors at resolution 1: one obstacle block, corners and edges.
NEIGHBOR_CHECKS = hidden(RectWorld(
    "neighbor_checks", width=6, height=6,
    obstacles=(((3, 3), (4, 4)),),
    start=(1, 1), goal=(5, 5),
))

# get_neighbors at resolution 0.1 with the grid anchored off the integers,
# where x + 0.1 drifts away from the grid after a few steps.
FINE_GRID = hidden(RectWorld(
    "fine_grid", width=3, height=3,
    obstacles=(((2.0, 2.0), (2.5, 2.5)),),
    start=(0.33, 0.47), goal=(2.8, 0.6), resolution=0.1,
))

HW2_SIMPLE = hidden(RectWorld(
    "hw2_simple", width=10, height=10,
    obstacles=(((6, 7), (8, 8)), ((2, 2), (4, 3)), ((2, 5), (4, 7)), ((6, 3), (8, 5))),
    start=(1, 9), goal=(9, 1),
))

# A wall between start and goal: routes around it are relabelled as the
# search goes, so missing label corrections and a FIFO order both show.
REPLAY_8 = hidden(RectWorld(
    "replay_8connected", width=6, height=4,
    obstacles=(((2, 1), (3, 3)),),
    start=(0, 2), goal=(5, 2),
))

OPTIMAL = {
    1.0: hidden(RectWorld(
        "cluttered_res_1", width=12, height=12,
        obstacles=(((11.32, 6.14), (15.23, 6.92)), ((7.29, 4.52), (10.59, 5.63)),
                   ((10.46, 6.53), (14.12, 8.7)), ((5.17, 9.47), (9.11, 11.26)),
                   ((11.63, 11.15), (12.75, 13.78)), ((8.46, 11.31), (11.29, 12.28)),
                   ((5.97, 5.92), (8.23, 9.78)), ((4.2, 2.69), (6.53, 5.43)),
                   ((11.27, 6.98), (12.71, 10.74)), ((5.9, 8.11), (8.07, 9.37)),
                   ((8.31, 9.25), (9.48, 11.36)), ((4.34, 2.05), (5.62, 5.92))),
        start=(1, 1), goal=(11.5, 11.3), resolution=1.0,
    )),
    0.5: hidden(RectWorld(
        "cluttered_res_0.5", width=6, height=6,
        obstacles=(((3.07, 5.7), (3.79, 7.63)), ((1.87, 2.54), (3.61, 3.65)),
                   ((3.3, 0.17), (4.93, 1.47)), ((1.98, 4.73), (2.93, 5.91)),
                   ((0.8, 2.42), (1.61, 3.31)), ((4.5, 1.68), (5.73, 3.65)),
                   ((5.77, 4.35), (7.08, 5.26)), ((0.96, 5.82), (2.24, 6.49))),
        start=(0.5, 0.5), goal=(5.5, 5.3), resolution=0.5,
    )),
    0.25: hidden(RectWorld(
        "cluttered_res_0.25", width=5, height=5,
        obstacles=(((3.18, 1.35), (3.73, 1.87)), ((4.07, 4.56), (5.27, 5.91)),
                   ((2.72, 4.68), (4.17, 5.18)), ((4.29, 0.17), (5.64, 0.87)),
                   ((4.32, 2.71), (5.17, 3.7)), ((0.14, 0.62), (1.42, 1.88)),
                   ((3.08, 1.92), (4.74, 3.56))),
        start=(0.5, 0.5), goal=(4.5, 4.3), resolution=0.25,
    )),
    # The finest world: 1/8, not 0.1, so that every grid state, and so every
    # cost a search adds up, is exact in binary wherever the world is put
    # (judge/placement.py); at 0.1 a shift changes the last bits of the costs
    # and with them how a search breaks its ties.
    0.125: hidden(RectWorld(
        "cluttered_res_0.125", width=3, height=3,
        obstacles=(((0.84, 1.38), (1.4, 2.14)), ((1.23, 0.21), (1.78, 1.21)),
                   ((2.08, 1.35), (2.9, 1.98)), ((0.91, 0.22), (1.43, 1.12)),
                   ((2.44, 0.01), (3.1, 0.56)), ((1.4, 1.85), (2.18, 2.42))),
        start=(0.375, 0.5), goal=(2.5, 2.25), resolution=0.125,
    )),
}

# The goal sits in a corner room whose two walls meet: nothing reaches it.
WALLED_OFF = hidden(RectWorld(
    "walled_off_goal", width=6, height=6,
    obstacles=(((4, 4), (6, 4.1)), ((4, 4), (4.1, 6))),
    start=(1, 1), goal=(5, 5),
))

GOAL_IN_OBSTACLE = hidden(RectWorld(
    "goal_in_obstacle", width=5, height=5,
    obstacles=(((3, 3), (4, 4)),),
    start=(1, 1), goal=(3.5, 3.5), resolution=0.5,
))

GOAL_OUT_OF_BOUNDS = hidden(RectWorld(
    "goal_out_of_bounds", width=5, height=5,
    obstacles=(((2, 2), (3, 3)),),
    start=(1, 1), goal=(7, 3),
))

START_IS_GOAL = hidden(RectWorld(
    "start_is_goal", width=5, height=5,
    obstacles=(((2, 2), (3, 3)),),
    start=(1.5, 4), goal=(1.5, 4),
))

# Seen by the efficiency test: the open cluttered world at resolution 0.25.
EFFICIENCY = OPTIMAL[0.25]
# The same obstacles with the grid anchored elsewhere (still on quarters, so
# exact wherever the world is put).
INTEGRATION_CLUTTERED = hidden(RectWorld(
    "integration_cluttered", width=5, height=5,
    obstacles=OPTIMAL[0.25].obstacles,
    start=(0.625, 0.375), goal=(4.375, 4.5), resolution=0.25,
))


# Every hidden world, in the order of definition (placement draws the shifts
# in this order, so a new world goes last to keep the others where they lie).
HIDDEN = tuple(_REGISTERED)


def by_name(name: str) -> RectWorld | None:
    """The rubric world called ``name``, where the rubric defines it (for pictures)."""
    return next((w for w in HIDDEN if w.name == name), None)


@dataclass(frozen=True)
class Worlds:
    """The hidden worlds of one submission: each rubric world, shifted.

    ``seed=None`` leaves every world where this module defines it. The
    lesson's toy worlds are public and never move (``judge/lesson.py``).
    """

    seed: int | None
    shift: dict[str, tuple[int, int]] = field(default_factory=dict, compare=False)

    def __getitem__(self, world: RectWorld) -> RectWorld:
        """Where ``world`` (a constant of this module) lies for this submission."""
        return _moved(_registered(world), self.shift.get(world.name, (0, 0)))

    def move(self, world: RectWorld, point) -> tuple[float, float]:
        """A point given in ``world``'s own frame, in this submission's frame."""
        dx, dy = self.shift.get(_registered(world).name, (0, 0))
        return (point[0] + dx, point[1] + dy)


def _registered(world: RectWorld) -> RectWorld:
    """``world``, which must have been made with :func:`hidden`: an unregistered world
    would be neither placed per submission nor pictured, so using one is an error."""
    if by_name(world.name) != world:
        raise KeyError(f"the world {world.name!r} is not registered: define it as "
                       "hidden(RectWorld(...)) in judge/worlds.py")
    return world


@lru_cache(maxsize=256)
def _moved(world: RectWorld, shift: tuple[int, int]) -> RectWorld:
    return world if shift == (0, 0) else shifted(world, shift)


def hidden_worlds(seed: int | None = None) -> Worlds:
    """The hidden worlds of a submission whose seed is ``seed`` (see placement.py)."""
    if seed is None:
        return Worlds(None)
    return Worlds(seed, shifts(seed, [w.name for w in HIDDEN]))


def shift_of(world: RectWorld) -> tuple[float, float]:
    """How far ``world`` lies from the rubric world of its name (for pictures)."""
    base = by_name(world.name)
    if base is None:
        return (0.0, 0.0)
    return (world.lo[0] - base.lo[0], world.lo[1] - base.lo[1])
