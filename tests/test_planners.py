"""The kit's own planners: optimal where the lesson promises it, bounded where not."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autograder.maps import available_maps, load_named
from autograder.oracle import oracle_for
from autograder.planners import natural_heuristic, search
from autograder.world import GridWorld, RectWorld

REACHABLE = [name for name in available_maps() if name != "walled_off_goal"]


@pytest.fixture(scope="module")
def oracles():
    return {name: oracle_for(load_named(name)) for name in available_maps()}


def assert_valid(oracle, result):
    """The path runs start to goal along edges, and its cost is what was reported."""
    assert result.path[0] == oracle.start and result.path[-1] == oracle.goal
    assert oracle.path_cost(result.path) == pytest.approx(result.cost, rel=1e-12)
    assert result.expanded[0] == oracle.start and result.expanded[-1] == oracle.goal
    assert len(set(result.expanded)) == len(result.expanded), "a state was expanded twice"


@pytest.mark.parametrize("name", REACHABLE)
@pytest.mark.parametrize("priority", ["dijkstra", "astar"])
def test_dijkstra_and_astar_are_optimal(oracles, name, priority):
    oracle = oracles[name]
    result = search(oracle, priority)
    assert_valid(oracle, result)
    assert result.cost == pytest.approx(oracle.optimal_cost(), rel=1e-9)


@pytest.mark.parametrize("name", REACHABLE)
@pytest.mark.parametrize("eps", [1.5, 3.0, 10.0])
def test_weighted_astar_keeps_its_bound(oracles, name, eps):
    oracle = oracles[name]
    result = search(oracle, "weighted", eps)
    assert_valid(oracle, result)
    assert result.cost <= eps * oracle.optimal_cost() * (1 + 1e-9)


@pytest.mark.parametrize("name", REACHABLE)
def test_greedy_finds_a_valid_path(oracles, name):
    oracle = oracles[name]
    assert_valid(oracle, search(oracle, "greedy"))


def test_greedy_expands_fewer_than_dijkstra_on_the_open_map(oracles):
    oracle = oracles["open_one_obstacle"]
    counts = {p: len(search(oracle, p).expanded) for p in ("dijkstra", "astar", "greedy")}
    assert counts["greedy"] < counts["astar"] < counts["dijkstra"]


def test_greedy_is_lured_into_the_u_wall(oracles):
    oracle = oracles["u_wall"]
    greedy = search(oracle, "greedy")
    assert greedy.cost > oracle.optimal_cost() + 0.5
    # It expanded states inside the cup (x between the arms' start and the base).
    assert any(7 < x < 12 and 4 < y < 10 for x, y in greedy.expanded)


def test_astar_reproduces_the_chapter_5_table(oracles):
    result = search(oracles["trace_4x4"], "astar")
    lesson_pops = [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (3, 3)]
    assert result.expanded == lesson_pops
    assert result.path == lesson_pops and result.cost == 6
    assert natural_heuristic(oracles["trace_4x4"]) == "manhattan"


def test_dijkstra_reproduces_the_chapter_3_table(oracles):
    result = search(oracles["dijkstra_5node"], "dijkstra")
    assert result.expanded == ["S", "A", "B", "C", "G"]
    assert result.path == ["S", "A", "B", "C", "G"] and result.cost == 8


def test_dijkstra_floods_the_whole_4x4_grid(oracles):
    # Chapter 5: "Dijkstra would have expanded essentially all of them".
    assert len(search(oracles["trace_4x4"], "dijkstra").expanded) == 14


@pytest.mark.parametrize("priority", ["dijkstra", "astar", "greedy"])
def test_unreachable_goal_gives_no_path(oracles, priority):
    oracle = oracles["walled_off_goal"]
    result = search(oracle, priority)
    assert result.path is None and result.cost is None
    assert set(result.expanded) == set(oracle.cost_to_arrive())  # the whole reachable region


def test_start_equal_to_goal():
    oracle = oracle_for(RectWorld("same", 3, 3, (), (1, 1), (1.2, 0.9)))
    result = search(oracle, "astar")
    assert (result.path, result.cost, result.expanded) == ([(1.0, 1.0)], 0.0, [(1.0, 1.0)])


def test_ties_go_to_larger_g_then_first_in():
    # An open 3x1 corridor above a 3x1 corridor: every cell of the 4-connected
    # 3x2 board has f = 3 under Manhattan, so only the tie rules pick.
    world = GridWorld("ties", 3, 2, frozenset(), (0, 0), (2, 1), connectivity=4)
    result = search(oracle_for(world), "astar")
    # (1, 0) entered before (0, 1); then the deeper (2, 0) beats (0, 1).
    assert result.expanded == [(0, 0), (1, 0), (2, 0), (2, 1)]


def test_zero_heuristic_astar_is_dijkstra(oracles):
    oracle = oracles["hw2_simple"]
    assert search(oracle, "astar", heuristic="zero").expanded == search(oracle, "dijkstra").expanded


def test_manhattan_on_8_connected_can_lose_optimality():
    # Chapter 4's classic bug: Manhattan overestimates once diagonals exist.
    world = GridWorld("one_rock", 6, 6, frozenset({(2, 2)}), (0, 0), (4, 5), connectivity=8)
    oracle = oracle_for(world)
    result = search(oracle, "astar", heuristic="manhattan")
    assert result.cost == pytest.approx(3 + 3 * math.sqrt(2))  # 7.243, not 6.657
    assert oracle.optimal_cost() == pytest.approx(1 + 4 * math.sqrt(2))
    assert search(oracle, "astar").cost == pytest.approx(oracle.optimal_cost())


@pytest.mark.parametrize("kwargs, message", [
    ({"priority": "bfs"}, "unknown priority"),
    ({"priority": "astar", "eps": 2.0}, "eps applies to priority='weighted' only"),
    ({"priority": "weighted", "eps": -1.0}, "eps must be finite"),
    ({"priority": "astar", "heuristic": "octile"}, "unknown heuristic"),
])
def test_bad_arguments_are_refused(oracles, kwargs, message):
    with pytest.raises(ValueError, match=message):
        search(oracles["hw2_simple"], **kwargs)


def test_geometric_heuristic_on_a_graph_is_refused(oracles):
    with pytest.raises(ValueError, match="needs coordinates"):
        search(oracles["dijkstra_5node"], "astar", heuristic="euclidean")


@st.composite
def small_grids(draw) -> GridWorld:
    width, height = draw(st.integers(2, 7)), draw(st.integers(2, 7))
    cells = st.tuples(st.integers(0, width - 1), st.integers(0, height - 1))
    start, goal = draw(cells), draw(cells)
    blocked = draw(st.frozensets(cells, max_size=width * height // 3)) - {start, goal}
    return GridWorld("random", width, height, blocked, start, goal, draw(st.sampled_from([4, 8])))


@settings(max_examples=30, deadline=None, derandomize=True, database=None)
@given(world=small_grids(), eps=st.sampled_from([1.0, 1.5, 3.0]))
def test_on_random_grids_optimal_and_bounded(world, eps):
    oracle = oracle_for(world)
    optimum = oracle.optimal_cost()
    for priority in ("dijkstra", "astar", "weighted", "greedy"):
        result = search(oracle, priority, eps if priority == "weighted" else 1.0)
        if optimum is None:
            assert result.path is None
            continue
        assert_valid(oracle, result)
        if priority in ("dijkstra", "astar"):
            assert math.isclose(result.cost, optimum, rel_tol=1e-9)
        if priority == "weighted":
            assert result.cost <= eps * optimum * (1 + 1e-9)
