"""Pictures of a run: the world, the student's path and expansions, the optimal path.

Drawn with matplotlib's object API on the Agg canvas (no pyplot state, no
display), returned as PNG bytes. Each world's figure (axes, bounds,
obstacles, optimal path) is made once; a picture adds the run's artists to
it, renders and removes them, which saves a third of the drawing.
"""

from __future__ import annotations

import io
import threading
from functools import lru_cache

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from autograder.oracle import oracle_for
from autograder.world import MARGIN_FRACTION, RectWorld

# Figures are shared (see _canvas): one picture at a time is drawn on them.
_drawing = threading.Lock()


def run_picture(world: RectWorld, path: list | None, expanded: list, title: str) -> bytes:
    """PNG of one run on ``world``.

    Parameters
    ----------
    world : RectWorld
        The world of the case.
    path : list of [x, y] or None
        The path the submission returned.
    expanded : list of [x, y]
        The states it expanded, in order.
    title : str
        Shown above the picture.
    """
    with _drawing:
        figure, axes, oracle, optimal = _canvas(world)
        added = _draw_run(axes, world, oracle, optimal, path, expanded)
        axes.set_title(title, fontsize=10)
        added.append(axes.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=2,
                                 fontsize=7, frameon=False))
        try:
            buffer = io.BytesIO()
            figure.savefig(buffer, format="png")
            return buffer.getvalue()
        finally:
            for artist in added:
                artist.remove()


def _draw_run(axes, world: RectWorld, oracle, optimal: list | None, path: list | None,
              expanded: list) -> list:
    """Add the run's artists (expansions, optimal and student paths, ends); return them."""
    added = []
    if expanded:
        xs, ys = zip(*expanded, strict=True)
        added.append(axes.scatter(xs, ys, s=6, color="#7a8ca3", alpha=0.6, zorder=2,
                                  label=f"your expansions ({len(expanded)})"))
    if optimal:
        added += axes.plot(*zip(*optimal, strict=True), color="#2e8b57", linewidth=3,
                           alpha=0.6, linestyle="--", zorder=3,
                           label=f"optimal path (cost {oracle.optimal_cost():.3f})")
    if path:
        cost = oracle.path_cost(path)
        label = "your path" + (f" (cost {cost:.3f})" if cost is not None else " (not valid)")
        added += axes.plot(*zip(*path, strict=True), color="#c0392b", linewidth=1.8, zorder=4,
                           marker="o", markersize=2.5, label=label)
    added.append(axes.scatter(*world.start, color="#1f77b4", s=50, zorder=5, label="start"))
    added.append(axes.scatter(*world.goal, color="#2ca02c", s=70, marker="*", zorder=5,
                              label="goal"))
    return added


@lru_cache(maxsize=32)
def _canvas(world: RectWorld):
    """The figure of a world (bounds and obstacles drawn), its axes, oracle and optimal path."""
    figure = Figure(figsize=(5.2, 5.2), dpi=90)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(111, aspect="equal")
    _draw_world(axes, world)
    axes.set_xlim(world.lo[0] - 0.2, world.hi[0] + 0.2)
    axes.set_ylim(world.lo[1] - 0.2, world.hi[1] + 0.2)
    # Ticks at the bounds only: matplotlib spends most of a small figure on ticks.
    axes.set_xticks([world.lo[0], world.hi[0]])
    axes.set_yticks([world.lo[1], world.hi[1]])
    # A fixed layout: tight_layout would cost more than the rest of the picture.
    figure.subplots_adjust(left=0.08, right=0.97, top=0.93, bottom=0.2)
    oracle = oracle_for(world)
    return figure, axes, oracle, oracle.optimal_path()


def _draw_world(axes, world: RectWorld) -> None:
    dx, dy = world.width * MARGIN_FRACTION, world.height * MARGIN_FRACTION
    axes.add_patch(Rectangle(world.lo, world.hi[0] - world.lo[0], world.hi[1] - world.lo[1],
                             fill=False, edgecolor="black", linewidth=1))
    for (x_lo, y_lo), (x_hi, y_hi) in world.obstacles:
        axes.add_patch(Rectangle((x_lo - dx, y_lo - dy), x_hi - x_lo + 2 * dx,
                                 y_hi - y_lo + 2 * dy, color="#f3c6a5", zorder=1))
        axes.add_patch(Rectangle((x_lo, y_lo), x_hi - x_lo, y_hi - y_lo, color="#444444",
                                 zorder=1))
