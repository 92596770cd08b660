"""The student's lesson.py: the grader's worlds, the grader's verdicts, the lesson's tables.

``solutions/lesson.py`` is given code that runs a student's solve() on the
lesson's two worked examples and judges the run as the grader does. These
tests hold it to the kit: its numbers are those of the judge's transcription
(autograder/judge/lesson.py), its worlds are the probe's (geometry and
constructor arguments), the reference reproduces the lesson's tables row for
row, a heap with its own legal tie-break passes, and the usual bugs fail
with a message that says what departed. Expected values come from the
judge's transcription or are written here by hand, never from lesson.py.
"""

from __future__ import annotations

import importlib.util
import itertools
import sys
import types
from pathlib import Path

import pytest
from corpus.materialize import source_of

from autograder.judge import lesson as judged
from autograder.judge.problems import graph_problem, grid4_problem
from autograder.probe.geometry import OVERRIDES

SOLUTIONS = Path(__file__).resolve().parents[1] / "solutions"
REFERENCE = SOLUTIONS / "P1_astar.py"


@pytest.fixture(scope="module")
def lesson():
    """solutions/lesson.py, loaded as a module of its own."""
    spec = importlib.util.spec_from_file_location("lesson_under_test", SOLUTIONS / "lesson.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


_loaded = itertools.count()


def planner_file(source: str) -> type:
    """Load a P1_astar.py text as a module (its ``utils`` from solutions/); return AStar."""
    name = f"p1_astar_{next(_loaded)}"
    module = types.ModuleType(name)
    module.__file__ = f"<{name}>"
    sys.modules[name] = module  # lesson.py finds the file's DetOccupancyGrid2D there
    sys.path.insert(0, str(SOLUTIONS))
    try:
        exec(compile(source, module.__file__, "exec"), module.__dict__)
    finally:
        sys.path.remove(str(SOLUTIONS))
    return module.AStar


@pytest.fixture(scope="module")
def reference() -> type:
    return planner_file(REFERENCE.read_text())


def traced(lesson, astar_class: type, world: str):
    make = {"dijkstra": lesson.dijkstra_planner, "astar": lesson.astar_planner}[world]
    run = lesson.trace(make(astar_class))
    return run, lesson.judge(run)


# -- the numbers and the worlds are the grader's ----------------------------------

def test_its_numbers_are_the_judges_transcription(lesson):
    world = judged.DIJKSTRA_WORLD
    assert [(a, b, float(w)) for a, b, w in lesson.GRAPH_EDGES] == list(world.edges)
    assert (lesson.GRAPH_START, lesson.GRAPH_GOAL) == (world.start, world.goal)
    assert lesson.DIJKSTRA_TABLE == judged.DIJKSTRA_TABLE
    assert (lesson.DIJKSTRA_PATH, lesson.DIJKSTRA_COST) == (judged.DIJKSTRA_PATH,
                                                            judged.DIJKSTRA_COST)
    grid = judged.ASTAR_WORLD
    assert (lesson.GRID_WIDTH, lesson.GRID_HEIGHT) == (grid.width, grid.height)
    assert set(lesson.GRID_BLOCKED) == set(grid.blocked)
    assert (lesson.GRID_START, lesson.GRID_GOAL) == (grid.start, grid.goal)
    assert lesson.ASTAR_TABLE == judged.ASTAR_TABLE
    assert (lesson.ASTAR_PATH, lesson.ASTAR_COST) == (judged.ASTAR_PATH, judged.ASTAR_COST)


WORLDS = {"dijkstra": (graph_problem, judged.DIJKSTRA_WORLD, "DIJKSTRA_WORLD"),
          "astar": (grid4_problem, judged.ASTAR_WORLD, "ASTAR_WORLD")}


@pytest.mark.parametrize("world", sorted(WORLDS))
def test_its_planner_is_built_as_the_grader_builds_it(lesson, reference, world):
    make_problem, judged_world, attribute = WORLDS[world]
    spec, mine = make_problem(judged_world).world_spec, getattr(lesson, attribute)
    assert (list(mine.lo), list(mine.hi), list(mine.start), list(mine.goal)) == (
        spec["lo"], spec["hi"], spec["start"], spec["goal"])
    assert list(mine.occupancy_size) == [spec["width"], spec["height"]]
    planner = {"dijkstra": lesson.dijkstra_planner, "astar": lesson.astar_planner}[world](
        reference)
    assert (planner.x_init, planner.x_goal, planner.resolution) == (
        tuple(spec["start"]), tuple(spec["goal"]), spec["resolution"])
    assert isinstance(planner, reference)


@pytest.mark.parametrize("world", sorted(WORLDS))
def test_its_geometry_answers_as_the_probes(lesson, world):
    make_problem, judged_world, attribute = WORLDS[world]
    problem, mine = make_problem(judged_world), getattr(lesson, attribute)
    probe = OVERRIDES[problem.geometry["geometry"]](problem.geometry["geometry_spec"])
    # Every state of the world and a ring of states around it, on and off the grid.
    candidates = [(x, y) for x in range(-1, 7) for y in range(-1, 5)]
    assert [mine.is_free(c) for c in candidates] == [probe["is_free"](None, c)
                                                     for c in candidates]
    states = [c for c in candidates if probe["is_free"](None, c)]
    assert set(states) == set(mine.states)
    for a in states:
        assert mine.neighbors(a) == probe["get_neighbors"](None, a), a  # order included
        for b in states:
            assert mine.distance(a, b) == probe["distance"](None, a, b), (a, b)


# -- what a run looks like --------------------------------------------------------------

def lesson_rows_by_hand(world: str) -> list[tuple[str, dict]]:
    """(popped, frontier name -> (g, f)) per row, read off the judge's transcription."""
    if world == "dijkstra":
        rows = [("(init)", {"S": (0, 0)})]
        return rows + [(r["pop"], {n: (g, g) for n, g in r["frontier_after"].items()})
                       for r in judged.DIJKSTRA_TABLE]
    rows = []
    for r in judged.ASTAR_TABLE:
        popped = "(init)" if r["pop"] is None else f"({r['pop'][0]},{r['pop'][1]})"
        frontier = {} if r["open_after"] is None else {
            f"({c[0]},{c[1]})": (g, f) for c, (g, _h, f) in r["open_after"].items()}
        rows.append((popped, frontier))
    return rows


@pytest.mark.parametrize("world", ["dijkstra", "astar"])
def test_the_reference_reproduces_the_lessons_table_row_for_row(lesson, reference, world):
    run, judgement = traced(lesson, reference, world)
    assert judgement.passed, judgement.reason
    rows = lesson.your_rows(run, judgement)
    seen = [(row.popped, {s: (g, f) for s, (g, _h, f) in row.frontier.items()})
            for row in rows]
    assert seen == lesson_rows_by_hand(world)
    assert lesson.first_difference(rows, list(getattr(
        lesson, WORLDS[world][2]).lesson_rows)) is None
    assert "matches the lesson's table row for row" in lesson.report(run, judgement)


def test_the_reference_pops_exactly_the_lessons_states(lesson, reference):
    run, _ = traced(lesson, reference, "astar")
    assert run.expanded == [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (3.0, 1.0),
                            (3.0, 2.0)]
    assert [tuple(s) for s in run.path] == list(judged.ASTAR_PATH)
    run, _ = traced(lesson, reference, "dijkstra")
    # S, A, B, C, G are (0, 0) .. (4, 0); the hidden goal G* = (5, 0) is popped, not expanded.
    assert run.expanded == [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (4.0, 0.0)]
    assert [tuple(s) for s in run.path] == [(0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (5, 0)]


@pytest.mark.parametrize("variant", ["heapq_lazy", "own_tie_break", "hw2_original_skeleton"])
def test_a_search_with_its_own_legal_tie_break_passes_though_it_differs(lesson, variant):
    run, judgement = traced(lesson, planner_file(source_of(variant)), "astar")
    assert judgement.passed, judgement.reason
    rows = lesson.your_rows(run, judgement)
    if variant == "heapq_lazy":
        # Its heap sends (0,1), pushed before (2,0), out first at the tie f = 6 of row 3.
        assert lesson.first_difference(rows, list(lesson.ASTAR_WORLD.lesson_rows)) == 3
        assert rows[3].popped == "(0,1)"
        assert "differs from the lesson's table: a different legal tie-break" in (
            lesson.report(run, judgement))


# -- the usual bugs, and what the message says ----------------------------------------------

POP_LINE = "            x_current = self.find_best_est_cost_through()\n"
HIGHEST_F = ("            x_current = max(self.open_set, key=lambda x: "
             "self.est_cost_through[x])\n")

BUGS = [
    # (variant or patch, world, the row that departs, words of the message)
    ("parent_not_updated", "dijkstra", 2,
     "after step 2, came_from[B] = S, but its g = 3 comes from A"),
    ("f_not_updated", "dijkstra", 2, "after step 2, your f(B) = 5, but f must be g + h = "
                                     "3 + 0 = 3"),
    ("dijkstra", "astar", 1, "after step 1, your f((1,0)) = 1, but f must be g + h = "
                             "1 + 5 = 6"),
    ("goal_test_on_push", "astar", 6, "returned True while it was still generating the "
                                      "neighbours of (3,2): the goal (3,3) was among them"),
    ("exhaustive_search", "dijkstra", 6, "step 6 pops the goal G* and goes on to expand it"),
    ("no_closed_set", "astar", 2, "(0,0) was closed at step 1 with g = 0"),
    ("returns_without_search", "astar", 0, "no expansion ever reached the goal (3,3)"),
    ("highest_f_first", "dijkstra", 2, "step 2 pops B with f = 5, but A was open with the "
                                       "lower f = 2"),
]


def bug_source(name: str) -> str:
    if name == "highest_f_first":
        text = REFERENCE.read_text()
        assert POP_LINE in text
        return text.replace(POP_LINE, HIGHEST_F)
    return source_of(name)


@pytest.mark.parametrize(("bug", "world", "row", "words"), BUGS,
                         ids=[f"{b}-{w}" for b, w, _, _ in BUGS])
def test_a_run_that_leaves_astar_fails_and_says_where_and_what(lesson, bug, world, row, words):
    run, judgement = traced(lesson, planner_file(bug_source(bug)), world)
    assert not judgement.passed
    assert judgement.row == row
    assert words in judgement.reason
    text = lesson.report(run, judgement)
    algorithm = "A*" if world == "astar" else "Dijkstra's algorithm (A* with h = 0)"
    assert text.startswith("On Chapter ") and f"your solve() departs from {algorithm}:" in text
    marked = [line for line in text.splitlines() if line.startswith("!!") and "|" in line]
    assert len(marked) == 1 and marked[0].split("|")[0].split()[-1] == str(row)
    # The departing row is there on both sides: yours, then the lesson's.
    yours, theirs = marked[0].split("|")[1:3]
    assert yours.strip() and theirs.strip()


def test_a_wrong_label_is_shown_in_full_beside_astars(lesson):
    run, judgement = traced(lesson, planner_file(source_of("parent_not_updated")), "dijkstra")
    lines = lesson.report(run, judgement).splitlines()
    start = lines.index(next(line for line in lines if line.startswith("Row 2 in full")))
    assert lines[start + 5:start + 7] == ["!! came_from yours: A<-S B<-S C<-A",
                                          "             A*'s:  A<-S B<-A C<-A"]


def test_a_runaway_search_is_stopped_by_the_expansion_limit(lesson):
    forgetful = REFERENCE.read_text().replace("            self.open_set.remove(x_current)\n",
                                              "")
    run, judgement = traced(lesson, planner_file(forgetful), "dijkstra")
    assert isinstance(run.raised, lesson.ExpansionLimit)
    assert not judgement.passed
    assert "step 2 expands S again, but it was closed at step 1" in judgement.reason


def test_a_trace_needs_a_lesson_planner(lesson, reference):
    with pytest.raises(TypeError, match="lesson.dijkstra_planner"):
        lesson.trace(object())
