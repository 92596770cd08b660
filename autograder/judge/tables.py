"""The trace tables: the student's run beside the lesson's, first difference marked.

Rows are (step, popped, g after step, frontier after step), as in the
lesson's Chapter 3 and Chapter 5 tables. A difference in a legal run is only
a different tie-break; an illegal run is explained by the replay.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import lesson
from .problems import Problem
from .replay import Replay


@dataclass(frozen=True)
class TableRow:
    step: int
    popped: str
    g_after: str
    frontier: str


def _num(value) -> str:
    return f"{value:g}" if isinstance(value, float | int) else "?"


def student_rows(problem: Problem, run: Replay, show_h: bool) -> list[TableRow]:
    """The student's run in the lesson's columns (hidden states left out)."""
    rows = []
    for row in run.rows:
        popped = "(init)" if row.popped is None else (problem.label(row.popped) or "?")
        g_after = " ".join(f"{problem.label(s)}={_num(v)}" for s, v in row.g.items()
                           if problem.label(s))
        frontier = ", ".join(_frontier_item(problem, s, g, f, show_h)
                             for s, (g, f) in row.frontier.items() if problem.label(s))
        rows.append(TableRow(row.step, popped, g_after, "{" + frontier + "}"))
    return rows


def _frontier_item(problem: Problem, s, g, f, show_h: bool) -> str:
    if show_h:
        return f"{problem.label(s)}({_num(g)},{_num(problem.h(s))},{_num(f)})"
    return f"{problem.label(s)}:{_num(g)}"


def dijkstra_lesson_rows() -> list[TableRow]:
    """Chapter 3's table in the same columns."""
    rows = [TableRow(0, "(init)", "S=0", "{S:0}")]
    for r in lesson.DIJKSTRA_TABLE:
        g_after = " ".join(f"{n}={v:g}" for n, v in r["g_after"].items())
        frontier = ", ".join(f"{n}:{v:g}" for n, v in r["frontier_after"].items())
        rows.append(TableRow(r["step"], r["pop"], g_after, "{" + frontier + "}"))
    return rows


def astar_lesson_rows() -> list[TableRow]:
    """Chapter 5's table in the same columns (the goal pop ends it)."""
    rows = []
    g_seen: dict = {}
    for r in lesson.ASTAR_TABLE:
        if r["open_after"] is None:
            break
        for cell, (g, _h, _f) in r["open_after"].items():
            g_seen[cell] = g
        popped = "(init)" if r["pop"] is None else f"({r['pop'][0]},{r['pop'][1]})"
        g_after = " ".join(f"({c[0]},{c[1]})={v:g}" for c, v in g_seen.items())
        frontier = ", ".join(f"({c[0]},{c[1]})({g},{h},{f})"
                             for c, (g, h, f) in r["open_after"].items())
        rows.append(TableRow(r["iter"], popped, g_after, "{" + frontier + "}"))
    return rows


def first_difference(mine: list[TableRow], theirs: list[TableRow]) -> int | None:
    """Index of the first row whose pop or frontier differs (as sets), else None."""
    for i in range(max(len(mine), len(theirs))):
        if i >= len(mine) or i >= len(theirs):
            return i
        a, b = mine[i], theirs[i]
        if a.popped != b.popped or _items(a.frontier) != _items(b.frontier):
            return i
    return None


def _items(frontier: str) -> set[str]:
    inner = frontier.strip("{}")
    return {part.strip() for part in inner.split(", ") if part.strip()}


def render(mine: list[TableRow], theirs: list[TableRow], marked: int | None) -> str:
    """Markdown: two tables, the first differing row marked with an arrow."""
    return (_table("Your run", mine, marked) + "\n\n" + _table("The lesson's table", theirs,
                                                               marked))


def _table(title: str, rows: list[TableRow], marked: int | None) -> str:
    lines = [f"**{title}**", "", "| | step | popped | frontier after (g,h,f / g) |",
             "|---|---|---|---|"]
    for i, row in enumerate(rows):
        arrow = "->" if i == marked else ""
        lines.append(f"| {arrow} | {row.step} | {row.popped} | {row.frontier} |")
    return "\n".join(lines)
