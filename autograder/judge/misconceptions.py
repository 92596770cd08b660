"""The misconceptions the judge can name, in the lesson's own terms.

A check names one only when the evidence of the run matches its signature
(see the checks); when the evidence does not single one out, the message
says what was observed and names nothing. Each entry points to the chapter
of Lesson 3 that explains it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Misconception:
    id: str
    title: str
    chapter: str
    lesson: str

    def named(self, evidence: str) -> Named:
        """This misconception as seen in one run."""
        return Named(self.id, self.title, self.chapter, self.lesson, evidence)


@dataclass(frozen=True)
class Named:
    """A misconception the judge named for one test, with the run's evidence.

    Attributes
    ----------
    id : str
        The catalogue's id; ``a|b`` for two the evidence cannot tell apart.
    title, chapter, lesson : str
        As in the catalogue (both entries' for two).
    evidence : str
        What in the student's run shows it, in words for the student.
    candidates : tuple of str
        The two ids when the evidence cannot tell them apart; empty for one.
    """

    id: str
    title: str
    chapter: str
    lesson: str
    evidence: str
    candidates: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """As plain data for ``grading.json`` (``candidates`` only when there are two)."""
        data = {"id": self.id, "title": self.title, "chapter": self.chapter,
                "lesson": self.lesson, "evidence": self.evidence}
        if self.candidates:
            data["candidates"] = list(self.candidates)
        return data

    @classmethod
    def from_json(cls, data: dict) -> Named:
        """The inverse of :meth:`to_json`.

        Raises
        ------
        KeyError, TypeError
            If ``data`` lacks a field, or it or a field is of another type.
        """
        fields = [data[key] for key in ("id", "title", "chapter", "lesson", "evidence")]
        candidates = tuple(data.get("candidates") or ())
        if not all(isinstance(value, str) for value in (*fields, *candidates)):
            raise TypeError("a misconception's fields are strings")
        return cls(*fields, candidates)


_ALL = (
    Misconception("manhattan_heuristic", "Manhattan heuristic on an 8-connected grid", "Ch. 4",
                  "Manhattan distance overestimates the cost-to-go once diagonal moves are "
                  "allowed, so it is not admissible there and A* may return a longer path. "
                  "Use the Euclidean distance (self.distance)."),
    Misconception("overestimating_heuristic", "Heuristic overestimates the cost-to-go",
                  "Ch. 4", "An admissible heuristic never exceeds the true cost-to-go h*."),
    Misconception("diagonal_cost_one", "Diagonal step costs 1 instead of sqrt(2)", "Ch. 2",
                  "A diagonal step across a cell is sqrt(2) long; charging 1 makes zigzags "
                  "look as cheap as straight runs."),
    Misconception("squared_distance", "Squared distance instead of distance", "Ch. 2",
                  "The length is sqrt(dx^2 + dy^2); without the square root costs do not add "
                  "up along a path."),
    Misconception("manhattan_distance", "Manhattan length as the edge cost", "Ch. 2",
                  "The handout's cost is Euclidean: a diagonal step costs sqrt(2), not 2."),
    Misconception("bfs_order", "Breadth-first (FIFO) order that ignores costs", "Ch. 3",
                  "BFS pops the oldest open state; A* must pop the one with the lowest f."),
    Misconception("dijkstra", "Dijkstra: f = g, the heuristic is left out", "Ch. 3 / Ch. 5",
                  "With h = 0 the path is still optimal, but the search floods in every "
                  "direction and expands far more states than A*."),
    Misconception("greedy", "Greedy best-first: f = h, the cost so far is left out", "Ch. 7",
                  "Without g the search beelines toward the goal and is not optimal."),
    Misconception("weighted_heuristic", "Weighted heuristic: f = g + eps * h with eps > 1",
                  "Ch. 7", "Weighting h trades optimality for speed; A* uses eps = 1."),
    Misconception("no_closed_set", "Closed states are expanded again", "Ch. 5",
                  "Once popped, a state's cost is final: skip neighbours already in the "
                  "closed set (and, with a heap, skip a popped entry whose state is closed)."),
    Misconception("open_set_not_removed", "Popped state left in the open set", "Ch. 5",
                  "Each iteration moves the popped state from the open set to the closed "
                  "set: remove it from open_set when you expand it, or it stays the best "
                  "open state and is popped again and again."),
    Misconception("constant_step_cost", "Every move charged the same cost in solve()",
                  "Ch. 2 / Ch. 3", "The cost of a move is the length of its edge, "
                  "self.distance(x_current, x_neigh): a diagonal step is sqrt(2) times a "
                  "straight one, and each edge of a graph has its own cost."),
    Misconception("own_successors", "Successors made in solve() without get_neighbors",
                  "Ch. 2", "The graph is defined by get_neighbors: solve() must expand a "
                  "state through self.get_neighbors(x), or it searches a graph of its own "
                  "(on the lesson's worlds, the wrong one)."),
    Misconception("worse_paths_accepted", "Worse routes overwrite better labels", "Ch. 3",
                  "Label correcting lowers g only when the candidate is cheaper."),
    Misconception("parent_not_updated", "came_from not updated when g improves", "Ch. 3",
                  "When a cheaper route to a state is found its parent must change too, "
                  "or the path is rebuilt along the old, dearer route."),
    Misconception("f_not_updated", "est_cost_through (f) not updated when g improves",
                  "Ch. 3 / Ch. 5", "The f label must follow every correction of g "
                  "(f = g + h), or the state keeps its old priority."),
    Misconception("goal_test_on_push", "Goal tested when generated, not when popped",
                  "Ch. 5 / Ch. 6", "A* may only stop when the goal has the lowest f; a "
                  "goal reached first is not necessarily reached cheapest."),
    Misconception("float_drift", "Neighbours drift off the grid (not snapped)", "Ch. 2",
                  "Adding the resolution to floats accumulates rounding error; pass every "
                  "neighbour through snap_to_grid."),
    Misconception("resolution_ignored", "Neighbour step ignores the resolution", "Ch. 2",
                  "A grid step is self.resolution in each coordinate; a step of 1 leaves "
                  "the grid whenever the resolution is not 1."),
    Misconception("four_connected", "Only the 4 axis-aligned neighbours", "Ch. 2",
                  "The homework's grid is 8-connected: the diagonals are neighbours too."),
    Misconception("self_neighbor", "The state itself returned as a neighbour", "Ch. 2",
                  "The 8 neighbours exclude the state (dx, dy) = (0, 0)."),
    Misconception("unfree_neighbors", "Neighbours returned without checking is_free", "Ch. 2",
                  "Only free states are nodes of the graph; filter with self.is_free."),
    Misconception("bounds_ignored", "State-space bounds ignored in is_free", "Ch. 1",
                  "The free space is inside the map: check statespace_lo and statespace_hi."),
    Misconception("exclusive_bounds", "Bounds treated as exclusive", "Ch. 1",
                  "The handout's bounds are inclusive: lo <= x <= hi."),
    Misconception("obstacles_ignored", "Obstacles ignored in is_free", "Ch. 1",
                  "A state inside an obstacle is in C_obs, not C_free: ask self.occupancy."),
    Misconception("margin_ignored", "Obstacles' 1% safety margin ignored", "Ch. 1",
                  "The obstacles are inflated by 1% of the world's size (the given "
                  "DetOccupancyGrid2D.is_free); a rectangle test of your own misses it."),
    Misconception("path_reversed", "Path reversed (goal first)", "Ch. 3",
                  "Following parents gives the path backwards; it must run start to goal."),
    Misconception("start_missing", "Path misses the start state", "Ch. 3",
                  "The path includes x_init and x_goal."),
    Misconception("goal_missing", "Path misses the goal state", "Ch. 3",
                  "The path includes x_init and x_goal."),
    Misconception("start_goal_special", "is_free answers True for x_init and x_goal "
                  "unconditionally", "Ch. 1",
                  "The start and the goal are states like any other: one inside an obstacle "
                  "or outside the bounds is not free, and the planner must see that to "
                  "report failure."),
    Misconception("unreachable_exception", "Exception instead of returning False",
                  "Ch. 6", "A* is complete: when the open set runs empty it reports failure "
                  "by returning False."),
    Misconception("unreachable_loop", "Endless loop instead of returning False", "Ch. 6",
                  "A* is complete: the loop must end when the open set is empty."),
)

CATALOGUE = {m.id: m for m in _ALL}

# The stub each misconception lives in (the rest are solve's).
_CALL_STUBS = {
    "is_free": ("bounds_ignored", "exclusive_bounds", "obstacles_ignored", "margin_ignored",
                "start_goal_special"),
    "distance": ("diagonal_cost_one", "squared_distance", "manhattan_distance"),
    "get_neighbors": ("float_drift", "four_connected", "self_neighbor", "unfree_neighbors",
                      "resolution_ignored"),
}
STUB_OF = {m.id: next((stub for stub, ids in _CALL_STUBS.items() if m.id in ids), "solve")
           for m in _ALL}


def name(misconception_id: str, evidence: str) -> Named:
    """The misconception ``misconception_id``, with the run's own evidence."""
    return CATALOGUE[misconception_id].named(evidence)


def either(first: str, second: str, evidence: str) -> Named:
    """Two misconceptions the evidence cannot tell apart."""
    a, b = CATALOGUE[first], CATALOGUE[second]
    return Named(f"{a.id}|{b.id}", f"{a.title}, or {b.title[0].lower()}{b.title[1:]}",
                 a.chapter if a.chapter == b.chapter else f"{a.chapter}; {b.chapter}",
                 f"Either: {a.lesson} Or: {b.lesson}", evidence, (a.id, b.id))


def candidates(named: Named) -> list[str]:
    """The misconception ids ``named`` names: one, or the two it cannot tell apart."""
    return list(named.candidates or [named.id])


def describe(named: Named) -> str:
    """Markdown paragraph naming the misconception for the student."""
    lead = "Likely misconception, one of two" if named.candidates else "Likely misconception"
    return (f"**{lead}: {named.title}** ({named.chapter} of the lesson, in your "
            f"LESSON.md). {named.evidence} {named.lesson}")
