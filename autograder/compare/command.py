"""``astar-kit compare MAP [--eps 1.5 3]``: the speed-quality table of one map.

For each rule (Dijkstra, A*, weighted A* at every ``--eps``, greedy
best-first) the table shows the states expanded, the path cost, the cost
relative to the optimal cost C* (from the oracle, not from any of the
planners) and, for weighted A*, whether the promised bound
``cost <= eps * C*`` held.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass

from autograder.maps import MapError, load_map, resolve_map
from autograder.oracle import Oracle, oracle_for
from autograder.planners import HEURISTICS, natural_heuristic, search
from autograder.world import World

DEFAULT_EPS = (1.5, 3.0)
# Float sums of the same steps in another order differ in the last bits;
# a bound that holds up to this relative slack holds.
_SLACK = 1e-9


@dataclass(frozen=True)
class Row:
    """One line of the table: one planner's run."""

    method: str
    rule: str
    expanded: int
    cost: float | None
    ratio: float | None
    eps: float | None = None  # weighted A* only
    within: bool | None = None  # cost <= eps * C*, weighted A* only


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register ``compare``'s arguments on ``parser``."""
    parser.add_argument(
        "map", metavar="MAP",
        help="a map file, or the name of a map in maps/ (e.g. open_one_obstacle)",
    )
    parser.add_argument(
        "--eps", type=_eps, nargs="+", default=list(DEFAULT_EPS), metavar="E",
        help="weights of weighted A*, each >= 1 (default: 1.5 3)",
    )
    parser.add_argument(
        "--heuristic", choices=HEURISTICS, default=None,
        help="default: Manhattan on 4-connected grids, zero on graphs, else Euclidean",
    )
    for end in ("start", "goal"):
        parser.add_argument(
            f"--{end}", nargs="+", default=None, metavar="X",
            help=f"override the map's {end}: X Y, or a node name for a graph "
            f"(a MovingAI map's default {end} is its {'first' if end == 'start' else 'last'} "
            "free cell)",
        )


def run(args: argparse.Namespace) -> int:
    """Print the comparison table; return 0, or 2 with a reason for a bad map."""
    try:
        world = load_map(resolve_map(args.map), start=_end(args.start), goal=_end(args.goal))
        oracle = oracle_for(world)
        heuristic = args.heuristic or natural_heuristic(oracle)
        rows = compare(oracle, args.eps, heuristic)
    except (MapError, ValueError) as exc:
        print(f"astar-kit compare: {exc}", file=sys.stderr)
        return 2
    print(format_report(world, heuristic, oracle.optimal_cost(), rows))
    return 0


def compare(oracle: Oracle, eps_values, heuristic: str) -> list[Row]:
    """Run every rule on ``oracle``'s world and return one :class:`Row` each.

    Parameters
    ----------
    oracle : Oracle
        The world; its ``optimal_cost`` is the reference C*.
    eps_values : iterable of float
        The weights of the weighted A* rows.
    heuristic : str
        One of :data:`autograder.planners.HEURISTICS`.
    """
    c_star = oracle.optimal_cost()
    runs = [("Dijkstra", "g", "dijkstra", 1.0), ("A*", "g + h", "astar", 1.0)]
    runs += [(f"weighted A* ({e:g})", f"g + {e:g} h", "weighted", e) for e in eps_values]
    runs.append(("greedy best-first", "h", "greedy", 1.0))
    rows = []
    for method, rule, priority, eps in runs:
        result = search(oracle, priority, eps, heuristic)
        weighted = priority == "weighted"
        rows.append(Row(
            method, rule, len(result.expanded), result.cost, _ratio(result.cost, c_star),
            eps if weighted else None,
            _within(result.cost, eps, c_star) if weighted else None,
        ))
    return rows


def format_report(world: World, heuristic: str, c_star: float | None, rows: list[Row]) -> str:
    """The heading and the aligned plain-text table."""
    optimum = "no path (the goal cannot be reached)" if c_star is None else f"{c_star:.3f}"
    lines = [
        f"{world.name}: {world.describe()}",
        f"heuristic: {heuristic}    optimal cost C* (oracle): {optimum}",
    ]
    if heuristic == "zero":
        lines.append("(h = 0: A* and weighted A* are Dijkstra; greedy pops the deepest state)")
    lines.append("")
    header = ("method", "priority", "expanded", "path cost", "cost / C*", "cost <= eps*C*")
    cells = [header] + [_cells(row) for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    right = {2, 3, 4}  # numbers align right
    for k, r in enumerate(cells):
        text = "  ".join(c.rjust(w) if i in right else c.ljust(w)
                         for i, (c, w) in enumerate(zip(r, widths, strict=True)))
        lines.append(text.rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _cells(row: Row) -> tuple[str, ...]:
    cost = "no path" if row.cost is None else f"{row.cost:.3f}"
    ratio = "-" if row.ratio is None else f"{row.ratio:.3f}"
    if row.eps is None or row.within is None:
        bound = "" if row.eps is None else "-"
    else:
        bound = "yes" if row.within else "NO"
    return (row.method, row.rule, str(row.expanded), cost, ratio, bound)


def _ratio(cost: float | None, c_star: float | None) -> float | None:
    if cost is None or c_star is None:
        return None
    if c_star == 0:
        return 1.0 if cost == 0 else math.inf
    return cost / c_star


def _within(cost: float | None, eps: float, c_star: float | None) -> bool | None:
    if cost is None or c_star is None:
        return None
    return cost <= eps * c_star * (1 + _SLACK) + _SLACK


def _eps(text: str) -> float:
    """argparse type: a finite weight >= 1 (the bound is stated for those)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(value) and value >= 1):
        raise argparse.ArgumentTypeError(f"eps must be >= 1, got {text}")
    return value


def _end(tokens: list[str] | None):
    """A ``--start``/``--goal`` value: one token is a node name (or 'x,y'), two a point."""
    if tokens is None:
        return None
    return tokens[0] if len(tokens) == 1 else tuple(tokens)
