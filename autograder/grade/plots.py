"""The summary's pictures, as base64 PNG strings ready for ``<img src="data:...">``.

Figures are built with matplotlib's object API on the Agg canvas (no pyplot
state, no display needed), so they render the same in a terminal session,
a CI job or a thread.
"""

from __future__ import annotations

import base64
import io

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

BAR = "#3b6ea5"
DPI = 100


def histogram(totals: list[float], max_total: float) -> str | None:
    """Score histogram over 0..max in ten bins; None when nobody was counted."""
    if not totals:
        return None
    figure = Figure(figsize=(6.4, 3.2), dpi=DPI)
    axes = figure.add_subplot()
    top = max_total or max(totals) or 1
    axes.hist(totals, bins=10, range=(0, top), color=BAR, edgecolor="white")
    axes.set_xlabel(f"total score (out of {top:g})")
    axes.set_ylabel("students")
    axes.set_xlim(0, top)
    axes.yaxis.get_major_locator().set_params(integer=True)
    return _png(figure)


def pass_rates(tests: list[dict]) -> str | None:
    """One horizontal bar per test: the share of students who passed it."""
    shown = [t for t in tests if t["pass_rate"] is not None]
    if not shown:
        return None
    figure = Figure(figsize=(6.4, 0.6 + 0.22 * len(shown)), dpi=DPI)
    axes = figure.add_subplot()
    names = [t["name"] for t in shown][::-1]  # first test on top
    rates = [100 * t["pass_rate"] for t in shown][::-1]
    axes.barh(names, rates, color=BAR)
    axes.set_xlim(0, 100)
    axes.set_xlabel("students who passed (%)")
    axes.tick_params(axis="y", labelsize=7)
    return _png(figure)


def _png(figure: Figure) -> str:
    figure.tight_layout()
    buffer = io.BytesIO()
    FigureCanvasAgg(figure).print_png(buffer)
    return base64.b64encode(buffer.getvalue()).decode("ascii")
