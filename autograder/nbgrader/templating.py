"""Rendering the templates of the files `astar-kit nbgrader init` writes (package data)."""

from __future__ import annotations

from functools import lru_cache

import jinja2


@lru_cache(maxsize=1)
def _environment() -> jinja2.Environment:
    # Python and config sources, not HTML: nothing to escape; undefined
    # names fail instead of rendering as empty strings.
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("autograder.nbgrader", "templates"),
        autoescape=False, undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
        trim_blocks=True, lstrip_blocks=True)
    env.filters["py"] = repr  # a Python literal of a str/number, for config sources
    return env


def render(name: str, **values) -> str:
    """Return template ``name`` rendered with ``values``."""
    return _environment().get_template(name).render(**values)
