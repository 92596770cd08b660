"""Render the class summary: DIR/summary.html (self-contained) and DIR/summary.md.

The HTML page embeds its pictures as base64 PNG and its few lines of CSS and
JavaScript inline, so it opens from ``file://``, an email attachment or a
zip without a server. Every value from a record is escaped (jinja2
autoescape): a student id or a message cannot inject markup.
"""

from __future__ import annotations

from pathlib import Path

import jinja2

from autograder.assignment import GROUPS
from autograder.record import GradingRecord

from . import plots
from .outputs import atomic_write
from .summary import NOT_COUNTED, class_summary

HTML = "summary.html"
MARKDOWN = "summary.md"


def write_summary(out: Path, records: list[GradingRecord], similarity: dict | None = None) -> Path:
    """Write summary.html and summary.md into ``out``; return the HTML's path.

    ``similarity`` is the similarity step's section
    (``similarity_report.similarity_section``); None leaves the section out.
    """
    summary = class_summary(records, out)
    atomic_write(out / HTML, render_html(summary, records, similarity))
    atomic_write(out / MARKDOWN, render_markdown(summary, similarity))
    return out / HTML


def render_html(summary: dict, records: list[GradingRecord], similarity: dict | None = None) -> str:
    """The summary page, with its plots."""
    totals = [r.total for r in records if r.status not in NOT_COUNTED]
    images = {"histogram": plots.histogram(totals, summary["max_total"]),
              "pass_rates": plots.pass_rates(summary["tests"])}
    return _environment(autoescape=True).get_template("summary.html.j2").render(
        s=summary, groups=GROUPS, images=images, sim=similarity)


def render_markdown(summary: dict, similarity: dict | None = None) -> str:
    """The same summary as Markdown, for a terminal or an email."""
    return _environment(autoescape=False).get_template("summary.md.j2").render(
        s=summary, groups=GROUPS, sim=similarity)


def _environment(autoescape: bool) -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.PackageLoader("autograder.grade", "templates"),
                             autoescape=autoescape, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters.update(num=_num, pct=_pct, cell=_cell)
    return env


def _num(value: float | None, digits: int = 1) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f}".rstrip("0").rstrip(".")


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.0f}%"


def _cell(value) -> str:
    """Text safe inside a Markdown table cell: one line, pipes escaped."""
    return " ".join(str(value if value is not None else "").split()).replace("|", "\\|")
