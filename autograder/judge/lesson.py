"""The lesson's two worked examples, transcribed from the lesson text.

Chapter 3 runs Dijkstra by hand on a 5-node graph; Chapter 5 runs A* by hand
on a 4x4 grid. These tables are ground truth written from the lesson (not
produced by any code in the kit); the trace tests show them beside the
student's run, and the kit's own tests hold the reference to them.
"""

from __future__ import annotations

from autograder.world import GraphWorld, GridWorld

DIJKSTRA_WORLD = GraphWorld(
    name="lesson_dijkstra_5node",
    edges=(("S", "A", 2), ("S", "B", 5), ("A", "B", 1), ("A", "C", 7),
           ("B", "C", 3), ("C", "G", 2), ("B", "G", 6)),
    start="S",
    goal="G",
)

# Chapter 3 table: popped node, its g, then "g after step" (finite labels) and
# "frontier after".
DIJKSTRA_TABLE = (
    {"step": 1, "pop": "S", "g_pop": 0, "g_after": {"S": 0, "A": 2, "B": 5},
     "frontier_after": {"A": 2, "B": 5}},
    {"step": 2, "pop": "A", "g_pop": 2, "g_after": {"S": 0, "A": 2, "B": 3, "C": 9},
     "frontier_after": {"B": 3, "C": 9}},
    {"step": 3, "pop": "B", "g_pop": 3, "g_after": {"S": 0, "A": 2, "B": 3, "C": 6, "G": 9},
     "frontier_after": {"C": 6, "G": 9}},
    {"step": 4, "pop": "C", "g_pop": 6, "g_after": {"S": 0, "A": 2, "B": 3, "C": 6, "G": 8},
     "frontier_after": {"G": 8}},
    {"step": 5, "pop": "G", "g_pop": 8, "g_after": {"S": 0, "A": 2, "B": 3, "C": 6, "G": 8},
     "frontier_after": {}},
)
DIJKSTRA_PATH = ("S", "A", "B", "C", "G")
DIJKSTRA_COST = 8

ASTAR_WORLD = GridWorld(
    name="lesson_astar_4x4",
    width=4,
    height=4,
    blocked=frozenset({(1, 1), (2, 1)}),
    start=(0, 0),
    goal=(3, 3),
    connectivity=4,
)

# Chapter 5 table: popped cell and the open set after the iteration, each
# entry cell -> (g, h, f). Iteration 0 is the initialisation.
ASTAR_TABLE = (
    {"iter": 0, "pop": None, "open_after": {(0, 0): (0, 6, 6)}},
    {"iter": 1, "pop": (0, 0), "open_after": {(1, 0): (1, 5, 6), (0, 1): (1, 5, 6)}},
    {"iter": 2, "pop": (1, 0), "open_after": {(0, 1): (1, 5, 6), (2, 0): (2, 4, 6)}},
    {"iter": 3, "pop": (2, 0), "open_after": {(0, 1): (1, 5, 6), (3, 0): (3, 3, 6)}},
    {"iter": 4, "pop": (3, 0), "open_after": {(0, 1): (1, 5, 6), (3, 1): (4, 2, 6)}},
    {"iter": 5, "pop": (3, 1), "open_after": {(0, 1): (1, 5, 6), (3, 2): (5, 1, 6)}},
    {"iter": 6, "pop": (3, 2),
     "open_after": {(0, 1): (1, 5, 6), (3, 3): (6, 0, 6), (2, 2): (6, 2, 8)}},
    {"iter": 7, "pop": (3, 3), "open_after": None},  # goal popped: done
)
ASTAR_PATH = ((0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (3, 3))
ASTAR_COST = 6
ASTAR_NEVER_EXPANDED = ((0, 1),)
