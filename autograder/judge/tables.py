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
    # Dijkstra's table shows g alone, since f = g there; an f that is not g is shown.
    differs = not (isinstance(f, float | int) and isinstance(g, float | int) and f == g)
    return f"{problem.label(s)}:{_num(g)}" + (f" f={_num(f)}" if differs else "")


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


def render(mine: list[TableRow], theirs: list[TableRow], marked: int | None,
           show_h: bool, flagged: str | None = None) -> str:
    """Markdown: the student's rows beside the lesson's, step by step.

    The marked row has an arrow, and on it what differs is in bold: the
    popped state, the frontier entries one side has and the other lacks,
    and the entry of ``flagged``, the state whose label the replay found
    wrong. A sentence under the table says the same in words.
    """
    entry = "state(g,h,f)" if show_h else "state:g"
    lines = [f"| | step | you popped | the lesson popped | your frontier after, {entry} "
             "| the lesson's frontier after |", "|---|---|---|---|---|---|"]
    for i in range(max(len(mine), len(theirs))):
        a = mine[i] if i < len(mine) else None
        b = theirs[i] if i < len(theirs) else None
        step = (a or b).step
        pops, fronts = _cells(a, b, bold=i == marked, flagged=flagged)
        arrow = "->" if i == marked else ""
        lines.append(f"| {arrow} | {step} | {pops[0]} | {pops[1]} | {fronts[0]} | {fronts[1]} |")
    said = difference(mine, theirs, marked)
    return "\n".join(lines) + (f"\n\n{said}" if said else "")


def _cells(a: TableRow | None, b: TableRow | None, bold: bool, flagged: str | None):
    """The popped and frontier cells of one row pair, differences in bold when ``bold``."""
    pop_a, pop_b = (a.popped if a else "-"), (b.popped if b else "-")
    if not bold:
        return (pop_a, pop_b), (a.frontier if a else "-", b.frontier if b else "-")
    if a and b and pop_a != pop_b:
        pop_a, pop_b = f"**{pop_a}**", f"**{pop_b}**"
    items_a = _items(a.frontier) if a else set()
    items_b = _items(b.frontier) if b else set()
    front_a = _marked(a.frontier, items_a - items_b, flagged) if a else "-"
    front_b = _marked(b.frontier, items_b - items_a, flagged) if b else "-"
    return (pop_a, pop_b), (front_a, front_b)


def _marked(frontier: str, differing: set[str], flagged: str | None) -> str:
    def bold(part: str) -> bool:
        return part in differing or (flagged is not None and _state_of(part) == flagged)

    parts = [p.strip() for p in frontier.strip("{}").split(", ") if p.strip()]
    return "{" + ", ".join(f"**{p}**" if bold(p) else p for p in parts) + "}"


def _state_of(item: str) -> str:
    """The state's name in a frontier entry: ``B`` of ``B:3``, ``(1,0)`` of ``(1,0)(1,5,6)``."""
    if item.startswith("("):
        return item[: item.index(")") + 1]
    return item.split(":")[0]


def difference(mine: list[TableRow], theirs: list[TableRow], marked: int | None) -> str:
    """The marked row's difference in words ('' when nothing is marked)."""
    if marked is None:
        return ""
    if marked >= len(mine):
        return (f"Your run has no row {marked}: it ended after {len(mine) - 1} expansions, "
                f"where the lesson's table goes on to step {theirs[-1].step}.")
    if marked >= len(theirs):
        return (f"Your run goes on past the lesson's last row: at step {mine[marked].step} "
                f"it popped {mine[marked].popped}.")
    a, b = mine[marked], theirs[marked]
    said = []
    if a.popped != b.popped:
        said.append(f"you popped {a.popped} where the lesson pops {b.popped}")
    only_a = _items(a.frontier) - _items(b.frontier)
    only_b = _items(b.frontier) - _items(a.frontier)
    if only_a or only_b:
        said.append(f"your frontier has {_listed(only_a)} where the lesson's has "
                    f"{_listed(only_b)}")
    if not said:
        return ""
    return f"At step {a.step}, " + "; ".join(said) + "."


def _listed(items: set[str]) -> str:
    return ", ".join(sorted(items)) if items else "nothing"
