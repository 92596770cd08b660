"""The worked tables of the student's LESSON.md, rendered from the judge's transcription.

``solutions/LESSON.md`` holds the prose and, on lines of their own,
placeholders such as ``<!-- lesson: dijkstra -->``. The release replaces each
with Markdown made from :mod:`autograder.judge.lesson`, the tables the grader
compares runs with, so the student reads the numbers the grader uses and
there is one copy of them.

This module is a pure text transform: :func:`render` takes the template's
text and returns the page.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from autograder.judge import lesson

PLACEHOLDER = re.compile(r"^<!-- lesson: (?P<name>[a-z_]+) -->$")
NO_VALUE = "—"


class TemplateError(ValueError):
    """A placeholder names no table, or the template has none at all."""


def render(template: str, filename: str) -> str:
    """Return ``template`` with each placeholder line replaced by its Markdown.

    Raises
    ------
    TemplateError
        If a placeholder names no known table, or there is no placeholder
        (a page without its tables would ship silently).
    """
    lines, found = [], 0
    for number, line in enumerate(template.splitlines(keepends=True), start=1):
        match = PLACEHOLDER.match(line.strip())
        if not match:
            lines.append(line)
            continue
        renderer = RENDERERS.get(match["name"])
        if renderer is None:
            raise TemplateError(f"{filename}:{number}: no lesson table called "
                                f"{match['name']!r}; known: {', '.join(sorted(RENDERERS))}")
        lines.append(renderer() + "\n")
        found += 1
    if not found:
        raise TemplateError(f"{filename}: no lesson placeholder; the page would ship without "
                            "its tables")
    return "".join(lines)


def _number(value) -> str:
    return f"{value:g}"


def _cell(cell) -> str:
    return f"({cell[0]},{cell[1]})"


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


# -- Chapter 3 -------------------------------------------------------------------

def graph() -> str:
    """The 5-node graph: start, goal and each undirected edge with its cost."""
    world = lesson.DIJKSTRA_WORLD
    edges = _table(["edge", "cost"], [[f"{a}–{b}", _number(w)] for a, b, w in world.edges])
    return (f"Nodes {', '.join(world.nodes())}; start **{world.start}**, goal "
            f"**{world.goal}**. Every edge can be taken both ways.\n\n{edges}")


def dijkstra() -> str:
    """Chapter 3's table, the corrections it makes, and the path it finds."""
    world = lesson.DIJKSTRA_WORLD
    rows = [["0", "(init)", f"{world.start}=0", f"{{{world.start}:0}}"]]
    for r in lesson.DIJKSTRA_TABLE:
        popped = f"{r['pop']} (g={_number(r['g_pop'])})"
        g_after = " ".join(f"{n}={_number(g)}" for n, g in r["g_after"].items())
        frontier = "{" + ", ".join(f"{n}:{_number(g)}" for n, g in
                                   r["frontier_after"].items()) + "}"
        if r["pop"] == world.goal:
            frontier += " goal popped: done"
        rows.append([str(r["step"]), popped, g_after, frontier])
    table = _table(["step", "popped (its g)", "g after the step (∞ left out)",
                    "frontier after the step"], rows)
    return (f"{table}\n\nLabels corrected on the way: {_corrections()}. Path "
            f"{' → '.join(lesson.DIJKSTRA_PATH)}, cost {_number(lesson.DIJKSTRA_COST)}.")


def _corrections() -> str:
    """Each g the table lowers, with its step: ``B 5 → 3 (step 2)``."""
    seen, found = {}, []
    for r in lesson.DIJKSTRA_TABLE:
        for node, g in r["g_after"].items():
            if node in seen and g < seen[node]:
                found.append(f"{node} {_number(seen[node])} → {_number(g)} (step {r['step']})")
            seen[node] = g
    return ", ".join(found)


# -- Chapter 5 -------------------------------------------------------------------------

def grid() -> str:
    """The 4x4 grid: its facts in words and a picture with each free cell's h."""
    world = lesson.ASTAR_WORLD
    goal = world.goal
    blocked = " and ".join(_cell(c) for c in sorted(world.blocked))
    facts = (f"Cells (x, y) with 0 ≤ x ≤ {world.width - 1} and 0 ≤ y ≤ {world.height - 1}; "
             f"start **{_cell(world.start)}**, goal **{_cell(goal)}**; blocked: {blocked}. "
             f"{world.connectivity}-connected: a move goes one cell along x or y and costs 1. "
             f"The heuristic is the Manhattan distance h(x, y) = |x − {goal[0]}| + "
             f"|y − {goal[1]}|, shown in each free cell (S start, G goal, ## blocked):")
    picture = []
    for y in reversed(range(world.height)):
        cells = [_grid_cell(world, (x, y)) for x in range(world.width)]
        picture.append(f"y={y}  " + "  ".join(cells))
    picture.append("     " + "  ".join(f"x={x}" for x in range(world.width)))
    return facts + "\n\n```\n" + "\n".join(picture) + "\n```"


def _grid_cell(world, cell) -> str:
    """Three characters: the start or goal mark and h, or ``##`` for a blocked cell."""
    if cell in world.blocked:
        return " ##"
    mark = "S" if cell == world.start else "G" if cell == world.goal else " "
    h = abs(cell[0] - world.goal[0]) + abs(cell[1] - world.goal[1])
    return f"{mark}{h:>2}"


def astar() -> str:
    """Chapter 5's table (open set and closed set after each iteration) and its path."""
    rows, closed, open_before = [], [], {}
    for r in lesson.ASTAR_TABLE:
        if r["pop"] is None:
            popped = "(init)"
        else:
            popped = f"{_cell(r['pop'])} f={_number(open_before[r['pop']][2])}"
            closed.append(r["pop"])
        if r["open_after"] is None:
            rows.append([str(r["iter"]), popped, "goal popped: done", NO_VALUE])
            continue
        open_set = ", ".join(f"{_cell(c)}({g},{h},{f})" for c, (g, h, f) in
                             r["open_after"].items())
        rows.append([str(r["iter"]), popped, open_set,
                     " ".join(map(_cell, closed)) or NO_VALUE])
        open_before = r["open_after"]
    table = _table(["iteration", "popped (its f)", "open set after: cell(g,h,f)",
                    "closed after"], rows)
    path = " → ".join(map(_cell, lesson.ASTAR_PATH))
    never = " and ".join(map(_cell, lesson.ASTAR_NEVER_EXPANDED))
    expanded = sum(1 for r in lesson.ASTAR_TABLE if r["pop"] is not None)
    return (f"{table}\n\nPath {path}, cost {_number(lesson.ASTAR_COST)}; {expanded} cells "
            f"popped, and {never} is never expanded.")


RENDERERS: dict[str, Callable[[], str]] = {
    "graph": graph, "dijkstra": dijkstra, "grid": grid, "astar": astar,
}
