"""The judge's oracle agrees with the reference solution, and with the lesson.

The oracle is written independently of ``solutions/``; these tests are where
the two meet. The reference is imported by path (it does ``from utils import
...``), under a private name so that no other test's ``P1_astar`` is touched.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import matplotlib
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from autograder.maps import load_named
from autograder.oracle import oracle_for
from autograder.world import GraphWorld, GridWorld, RectWorld

matplotlib.use("Agg")

SOLUTIONS = Path(__file__).resolve().parent.parent / "solutions"
RESOLUTIONS = [1.0, 0.5, 0.25]
# 10 examples per resolution: 30 tiny worlds per property.
SETTINGS = settings(
    max_examples=10, deadline=None, derandomize=True, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def reference():
    """solutions/P1_astar.py, with solutions/utils.py as its ``utils``."""
    saved = sys.modules.pop("utils", None)
    try:
        sys.modules["utils"] = _load("utils", SOLUTIONS / "utils.py")
        return _load("reference_P1_astar", SOLUTIONS / "P1_astar.py")
    finally:
        if saved is None:
            sys.modules.pop("utils", None)
        else:
            sys.modules["utils"] = saved


def reference_astar(ref, world: RectWorld):
    occupancy = ref.DetOccupancyGrid2D(world.width, world.height, world.obstacles)
    return ref.AStar(world.lo, world.hi, world.start, world.goal, occupancy, world.resolution)


def lattice(ref, world: RectWorld, margin: int = 2) -> set:
    """Every grid state near the box, made with the reference's own snap_to_grid."""
    astar = reference_astar(ref, world)
    res, (ox, oy) = world.resolution, world.start
    span = [
        range(math.floor((lo - o) / res) - margin, math.ceil((hi - o) / res) + margin + 1)
        for lo, hi, o in ((world.lo[0], world.hi[0], ox), (world.lo[1], world.hi[1], oy))
    ]
    return {astar.snap_to_grid((ox + i * res, oy + j * res)) for i in span[0] for j in span[1]}


# -- tiny random HW2 worlds ------------------------------------------------------


@st.composite
def small_worlds(draw, resolution: float) -> RectWorld:
    """Worlds of at most 5 x 5 with up to 3 boxes; corners on quarters, ends on tenths."""
    width = draw(st.integers(2, 5))
    height = draw(st.integers(2, 5))

    def quarter(size):
        return st.integers(-2, 4 * size + 2).map(lambda k: k / 4)

    obstacles = []
    for _ in range(draw(st.integers(0, 3))):
        x, y = draw(quarter(width)), draw(quarter(height))
        w, h = draw(st.integers(0, 8)) / 4, draw(st.integers(0, 8)) / 4
        obstacles.append(((x, y), (x + w, y + h)))

    def tenth(size):
        return st.integers(0, 10 * size).map(lambda k: k / 10)

    start = (draw(tenth(width)), draw(tenth(height)))  # often off the integers
    goal = (draw(tenth(width)), draw(tenth(height)))
    return RectWorld("random", width, height, tuple(obstacles), start, goal, resolution)


def worlds_at_each_resolution(test):
    """Run ``test`` on 10 small worlds at each of the resolutions 1, 0.5, 0.25."""
    return pytest.mark.parametrize("resolution", RESOLUTIONS)(SETTINGS(test))


@worlds_at_each_resolution
@given(data=st.data(), extra=st.lists(st.tuples(
    st.floats(-1, 6, allow_nan=False), st.floats(-1, 6, allow_nan=False)), max_size=10))
def test_is_free_agrees_with_the_reference(reference, resolution, data, extra):
    world = data.draw(small_worlds(resolution))
    astar = reference_astar(reference, world)
    oracle = oracle_for(world)
    for x in lattice(reference, world) | set(extra):
        assert oracle.is_free(x) == astar.is_free(x), x


@worlds_at_each_resolution
@given(data=st.data())
def test_nodes_are_the_reference_free_states_bit_for_bit(reference, resolution, data):
    world = data.draw(small_worlds(resolution))
    astar = reference_astar(reference, world)
    oracle = oracle_for(world)
    free = {x for x in lattice(reference, world) if astar.is_free(x)}
    assert set(oracle.states()) - {oracle.start} == free - {oracle.start}
    assert oracle.start == astar.x_init and oracle.goal == astar.x_goal
    assert all(oracle.on_grid(x) for x in free)


@worlds_at_each_resolution
@given(data=st.data())
def test_neighbours_agree_with_the_reference(reference, resolution, data):
    world = data.draw(small_worlds(resolution))
    astar = reference_astar(reference, world)
    oracle = oracle_for(world)
    for x in set(oracle.states()) | {oracle.start}:
        mine = oracle.neighbors(x)
        assert {n for n, _ in mine} == set(astar.get_neighbors(x)), x
        for n, cost in mine:
            assert cost == pytest.approx(astar.distance(x, n), rel=1e-12)
            assert oracle.step_cost(x, n) == cost


@worlds_at_each_resolution
@given(data=st.data())
def test_reference_solve_cost_is_the_oracle_optimum(reference, resolution, data):
    world = data.draw(small_worlds(resolution))
    astar = reference_astar(reference, world)
    oracle = oracle_for(world)
    optimum = oracle.optimal_cost()
    if not astar.solve():
        assert optimum is None
        assert astar.path is None
        return
    assert optimum is not None
    cost = sum(astar.distance(a, b) for a, b in zip(astar.path, astar.path[1:], strict=False))
    assert cost == pytest.approx(optimum, rel=1e-9, abs=1e-12)
    assert oracle.path_cost(astar.path) == pytest.approx(optimum, rel=1e-9, abs=1e-12)


def test_fine_resolution_off_integer_start_matches_bit_for_bit(reference):
    # Resolution 0.1 is not a binary fraction: x + 0.1 drifts off the grid
    # unless every state goes through the same formula.
    world = RectWorld("fine", 2, 2, (((0.9, 0.4), (1.3, 1.6)),), (0.33, 0.47), (1.8, 1.1),
                      resolution=0.1)
    astar = reference_astar(reference, world)
    oracle = oracle_for(world)
    free = {x for x in lattice(reference, world) if astar.is_free(x)}
    assert set(oracle.states()) == free
    for x in free:
        assert {n for n, _ in oracle.neighbors(x)} == set(astar.get_neighbors(x))
    assert astar.solve()
    assert oracle.path_cost(astar.path) == pytest.approx(oracle.optimal_cost(), rel=1e-9)


def test_blocked_start_is_expanded_as_hw2_does(reference):
    world = RectWorld("blocked_start", 5, 5, (((1.5, 1.5), (2.5, 2.5)),), (2, 2), (4, 4))
    astar = reference_astar(reference, world)
    oracle = oracle_for(world)
    assert not oracle.is_free(oracle.start)
    assert astar.solve()
    assert oracle.path_cost(astar.path) == pytest.approx(oracle.optimal_cost())
    h = oracle.cost_to_go()
    assert h[oracle.start] == pytest.approx(oracle.optimal_cost())


def test_start_equal_to_goal_costs_nothing():
    oracle = oracle_for(RectWorld("same", 4, 4, (), (1.5, 1.5), (1.6, 1.4)))
    assert oracle.goal == oracle.start
    assert oracle.optimal_cost() == 0.0
    assert oracle.optimal_path() == [(1.5, 1.5)]


def test_goal_out_of_bounds_after_snapping_is_unreachable():
    # (4 - 0.5) / 1 = 3.5 rounds half to even, to 4: the goal snaps to 4.5 > hi.
    oracle = oracle_for(RectWorld("edge", 4, 4, (), (0.5, 0.5), (4, 4)))
    assert oracle.goal == (4.5, 4.5)
    assert oracle.optimal_cost() is None and oracle.cost_to_go() == {}


# -- the lesson's hand-run examples --------------------------------------------------


def test_chapter_3_graph_costs():
    oracle = oracle_for(load_named("dijkstra_5node"))
    assert oracle.optimal_cost() == 8
    assert oracle.optimal_path() == ["S", "A", "B", "C", "G"]
    assert oracle.cost_to_arrive() == {"S": 0, "A": 2, "B": 3, "C": 6, "G": 8}
    assert oracle.cost_to_go() == {"G": 0, "C": 2, "B": 5, "A": 6, "S": 8}
    assert oracle.step_cost("B", "A") == 1 and oracle.step_cost("S", "G") is None
    assert dict(oracle.neighbors("A")) == {"S": 2, "B": 1, "C": 7}
    assert oracle.position("S") is None and not oracle.is_free("Z")


def test_chapter_5_grid_costs():
    oracle = oracle_for(load_named("trace_4x4"))
    assert oracle.optimal_cost() == 6
    assert oracle.neighbors((0, 0)) == [((1, 0), 1.0), ((0, 1), 1.0)]
    assert not oracle.is_free((1, 1)) and oracle.is_free((0.0, 1.0))
    # Manhattan is exact on this grid: h* equals it at every reachable cell.
    for (x, y), h in oracle.cost_to_go().items():
        assert h == abs(x - 3) + abs(y - 3)


def test_eight_connected_grid_costs_root_two_on_diagonals():
    world = GridWorld("g", 3, 3, frozenset({(1, 1)}), (0, 0), (2, 2), connectivity=8)
    oracle = oracle_for(world)
    assert oracle.step_cost((0, 0), (1, 0)) == 1.0
    assert oracle.step_cost((0, 1), (1, 2)) == math.sqrt(2)
    assert oracle.optimal_cost() == pytest.approx(2 + math.sqrt(2))


def test_cost_to_go_and_arrive_add_up_on_optimal_path():
    oracle = oracle_for(load_named("hw2_simple"))
    g, h, c_star = oracle.cost_to_arrive(), oracle.cost_to_go(), oracle.optimal_cost()
    for x in oracle.optimal_path():
        assert g[x] + h[x] == pytest.approx(c_star)
    assert all(g[x] + h[x] >= c_star - 1e-9 for x in g if x in h)


# -- robustness and speed --------------------------------------------------------------


def test_garbage_states_are_not_free_and_have_no_edges():
    oracle = oracle_for(load_named("hw2_simple"))
    for junk in (None, "ab", (1,), (1, 2, 3), (float("nan"), 1), [[1], [2]], object()):
        assert not oracle.is_free(junk)
        assert not oracle.on_grid(junk)
        assert oracle.neighbors(junk) == []
        assert oracle.step_cost(junk, (1.0, 9.0)) is None
    assert oracle.path_cost([]) is None


def test_float_drift_is_off_grid():
    oracle = oracle_for(RectWorld("w", 2, 2, (), (0.0, 0.0), (2, 2), resolution=0.1))
    drifted = (0.0, 0.0)
    for _ in range(8):  # eight steps of +0.1 reach 0.7999999999999999, not 0.1 * 8
        drifted = (drifted[0] + 0.1, 0.0)
    assert not oracle.on_grid(drifted)
    assert oracle.snap(drifted) == (0.8, 0.0) and oracle.on_grid((0.8, 0.0))
    assert oracle.step_cost((0.7000000000000001, 0.0), drifted) is None
    assert oracle.step_cost((0.7000000000000001, 0.0), (0.8, 0.0)) is not None


def test_ten_by_ten_at_resolution_tenth_builds():
    world = load_named("hw2_simple")
    fine = RectWorld("fine", 10, 10, world.obstacles, world.start, world.goal, resolution=0.1)
    oracle = oracle_for(fine)
    assert len(oracle.graph) > 8000
    assert oracle.optimal_cost() < oracle_for(world).optimal_cost()


def test_unknown_world_is_rejected():
    with pytest.raises(TypeError):
        oracle_for("hw2_simple")
    assert isinstance(load_named("dijkstra_5node"), GraphWorld)
