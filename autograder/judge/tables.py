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
    """One row of a trace table.

    ``frontier`` holds a ``(state, entry)`` pair per open state: its name and
    its entry as the table shows it (``B:3``, ``(1,0)(1,5,6)``), so rows are
    compared and marked entry by entry, never by reading the text back.
    """

    step: int
    popped: str
    g_after: str
    frontier: tuple[tuple[str, str], ...]

    @property
    def entries(self) -> set[str]:
        """The frontier's entries, for comparing rows as sets."""
        return {entry for _, entry in self.frontier}

    def frontier_text(self, bold=lambda state, entry: False) -> str:
        """The frontier as the table shows it, the entries ``bold(state, entry)`` picks in bold."""
        return "{" + ", ".join(f"**{entry}**" if bold(state, entry) else entry
                               for state, entry in self.frontier) + "}"


def _num(value) -> str:
    return f"{value:g}" if isinstance(value, float | int) else "?"


def student_rows(problem: Problem, run: Replay, show_h: bool) -> list[TableRow]:
    """The student's run in the lesson's columns (hidden states left out)."""
    rows = []
    for row in run.rows:
        popped = "(init)" if row.popped is None else (problem.label(row.popped) or "?")
        g_after = " ".join(f"{problem.label(s)}={_num(v)}" for s, v in row.g.items()
                           if problem.label(s))
        frontier = tuple((problem.label(s), _frontier_item(problem, s, g, f, show_h))
                         for s, (g, f) in row.frontier.items() if problem.label(s))
        rows.append(TableRow(row.step, popped, g_after, frontier))
    return rows


def _frontier_item(problem: Problem, s, g, f, show_h: bool) -> str:
    if show_h:
        return f"{problem.label(s)}({_num(g)},{_num(problem.h(s))},{_num(f)})"
    # Dijkstra's table shows g alone, since f = g there; an f that is not g is shown.
    differs = not (isinstance(f, float | int) and isinstance(g, float | int) and f == g)
    return f"{problem.label(s)}:{_num(g)}" + (f" f={_num(f)}" if differs else "")


def dijkstra_lesson_rows() -> list[TableRow]:
    """Chapter 3's table in the same columns."""
    rows = [TableRow(0, "(init)", "S=0", (("S", "S:0"),))]
    for r in lesson.DIJKSTRA_TABLE:
        g_after = " ".join(f"{n}={v:g}" for n, v in r["g_after"].items())
        frontier = tuple((n, f"{n}:{v:g}") for n, v in r["frontier_after"].items())
        rows.append(TableRow(r["step"], r["pop"], g_after, frontier))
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
        frontier = tuple((f"({c[0]},{c[1]})", f"({c[0]},{c[1]})({g},{h},{f})")
                         for c, (g, h, f) in r["open_after"].items())
        rows.append(TableRow(r["iter"], popped, g_after, frontier))
    return rows


def first_difference(mine: list[TableRow], theirs: list[TableRow]) -> int | None:
    """Index of the first row whose pop or frontier differs (as sets), else None."""
    for i in range(max(len(mine), len(theirs))):
        if i >= len(mine) or i >= len(theirs):
            return i
        a, b = mine[i], theirs[i]
        if a.popped != b.popped or a.entries != b.entries:
            return i
    return None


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
        return (pop_a, pop_b), (a.frontier_text() if a else "-", b.frontier_text() if b else "-")
    if a and b and pop_a != pop_b:
        pop_a, pop_b = f"**{pop_a}**", f"**{pop_b}**"
    items_a, items_b = (a.entries if a else set()), (b.entries if b else set())
    front_a = _marked(a, items_a - items_b, flagged) if a else "-"
    front_b = _marked(b, items_b - items_a, flagged) if b else "-"
    return (pop_a, pop_b), (front_a, front_b)


def _marked(row: TableRow, differing: set[str], flagged: str | None) -> str:
    """The row's frontier with the ``differing`` entries and ``flagged``'s entry in bold."""
    return row.frontier_text(lambda state, entry: entry in differing or state == flagged)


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
    only_a, only_b = a.entries - b.entries, b.entries - a.entries
    if only_a or only_b:
        said.append(f"your frontier has {_listed(only_a)} where the lesson's has "
                    f"{_listed(only_b)}")
    if not said:
        return ""
    return f"At step {a.step}, " + "; ".join(said) + "."


def _listed(items: set[str]) -> str:
    return ", ".join(sorted(items)) if items else "nothing"
