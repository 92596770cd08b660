"""The reference reproduces the lesson's two worked tables exactly.

The runs go through the reference's own solve(); only the geometry methods
are replaced (the probe's overrides, the same the grader uses). Expected
rows are the lesson's, transcribed by hand in autograder/judge/lesson.py
and cross-checked here against tests/data/lesson_tables.json, a second
transcription (the course's seed tables, copied into the repository).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from autograder.judge import lesson
from autograder.judge.problems import graph_problem, grid4_problem
from autograder.probe.geometry import OVERRIDES

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "tests" / "data" / "lesson_tables.json"


@pytest.fixture(scope="module")
def reference():
    sys.path.insert(0, str(ROOT / "solutions"))
    try:
        spec = importlib.util.spec_from_file_location("reference_P1_astar",
                                                      ROOT / "solutions" / "P1_astar.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(ROOT / "solutions"))
    return module


def traced_run(reference, problem):
    """Run the reference's solve() on a toy world; record every pop.

    Each record is (popped state, open set *before* the pop with g and f),
    so record k + 1 shows the open set after iteration k.
    """
    spec = problem.geometry["geometry_spec"]
    methods = OVERRIDES[problem.geometry["geometry"]](spec)
    pops = []

    class Traced(reference.AStar):
        def find_best_est_cost_through(self):
            open_now = {s: (self.cost_to_arrive[s], self.est_cost_through[s])
                        for s in self.open_set}
            best = super().find_best_est_cost_through()
            pops.append((best, open_now))
            return best

    for name, method in methods.items():
        setattr(Traced, name, method)
    world = problem.world_spec
    astar = Traced(tuple(world["lo"]), tuple(world["hi"]), tuple(world["start"]),
                   tuple(world["goal"]), reference.DetOccupancyGrid2D(1, 1, []),
                   world["resolution"])
    assert astar.solve() is True
    return astar, pops


def test_lesson_transcription_matches_the_seed_tables():
    seed = json.loads(SEED.read_text())
    dijkstra = seed["dijkstra_5_node"]
    assert [list(e) for e in lesson.DIJKSTRA_WORLD.edges] == [
        [a, b, float(w)] for a, b, w in dijkstra["edges"]]
    for ours, theirs in zip(lesson.DIJKSTRA_TABLE, dijkstra["steps"], strict=True):
        assert ours["pop"] == theirs["pop"] and ours["g_pop"] == theirs["g_pop"]
        if "g_after" in theirs:
            assert ours["g_after"] == theirs["g_after"]
            assert ours["frontier_after"] == theirs["frontier_after"]
    astar = seed["astar_4x4"]
    assert sorted(map(tuple, astar["grid"]["obstacles"])) == sorted(lesson.ASTAR_WORLD.blocked)
    for ours, theirs in zip(lesson.ASTAR_TABLE, astar["steps"], strict=True):
        assert ours["pop"] == (tuple(theirs["pop"]) if theirs["pop"] else None)
        if "open_after" in theirs:
            assert ours["open_after"] == {tuple(c): (g, h, f)
                                          for c, g, h, f in theirs["open_after"]}
    assert list(lesson.ASTAR_PATH) == [tuple(c) for c in astar["path"]]


def test_reference_reproduces_the_dijkstra_table(reference):
    problem = graph_problem(lesson.DIJKSTRA_WORLD)
    astar, pops = traced_run(reference, problem)
    name = problem.label
    real = [(s, frontier) for s, frontier in pops if name(s)]
    # The lesson pops S, A, B, C, G; then the virtual goal ends the run.
    assert [name(s) for s, _ in real] == ["S", "A", "B", "C", "G"]
    for k, row in enumerate(lesson.DIJKSTRA_TABLE):
        popped, open_before = real[k]
        assert astar.cost_to_arrive[popped] == row["g_pop"]
        if k + 1 < len(pops):
            _, open_after = pops[k + 1]
            frontier = {name(s): g for s, (g, f) in open_after.items() if name(s)}
            assert frontier == row["frontier_after"], f"step {row['step']}"
    g_final = {name(s): g for s, g in astar.cost_to_arrive.items() if name(s)}
    assert g_final == lesson.DIJKSTRA_TABLE[-1]["g_after"]
    assert [name(s) for s in astar.path if name(s)] == list(lesson.DIJKSTRA_PATH)
    assert astar.cost_to_arrive[problem.goal] == lesson.DIJKSTRA_COST


def test_reference_reproduces_the_astar_table(reference):
    problem = grid4_problem(lesson.ASTAR_WORLD)
    astar, pops = traced_run(reference, problem)
    popped = [s for s, _ in pops]
    expected_pops = [row["pop"] for row in lesson.ASTAR_TABLE if row["pop"] is not None]
    assert popped == expected_pops  # exactly the table's 7 nodes, in order
    assert len(popped) == 7
    for k, row in enumerate(lesson.ASTAR_TABLE):
        if row["open_after"] is None:
            continue
        _, open_after = pops[k]  # the open set as iteration k left it
        seen = {s: (g, problem.h(s), f) for s, (g, f) in open_after.items()}
        assert seen == row["open_after"], f"iteration {row['iter']}"
    assert (0, 1) not in astar.closed_set
    assert [tuple(s) for s in astar.path] == list(lesson.ASTAR_PATH)
    assert astar.cost_to_arrive[(3, 3)] == lesson.ASTAR_COST
