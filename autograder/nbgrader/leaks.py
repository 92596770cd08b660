"""The leak check of an nbgrader release: ``astar-kit nbgrader verify-release``.

``nbgrader generate_assignment`` strips solutions and hidden tests from
notebooks only: every other file of ``source/<assignment>/`` is copied
verbatim, and a failing ``post_convert_hook`` is logged at INFO while the
command still exits 0. So the release is checked afterwards, file by file,
by the kit's one scanner (:mod:`autograder.release.leaks`), against three
kinds of secret:

- markers: any ``BEGIN``/``END`` ``SOLUTION`` or ``HIDDEN TESTS`` marker,
  however spaced or cased, anywhere in any file (raw bytes included, so
  notebook metadata counts too);
- solution lines: the lines inside the solution regions of the reference
  ``solutions/P1_astar.py`` that occur nowhere in its given code
  (:func:`autograder.release.markers.secret_lines`);
- hidden lines: the lines inside the hidden-test regions of the course's
  source notebooks that occur nowhere outside them in the source.

A secret line counts when a release line equals it, or, for lines long
enough not to be common words, when it appears inside a release line (a
commented-out or quoted solution). Notebooks are read cell by cell, sources
and outputs, because their JSON escapes the text.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from autograder.release.leaks import (  # noqa: F401 - the scanner, for verify-release
    MARKER,
    Leak,
    Secrets,
    read_tree,
    scan,
    solution_secrets,
    text_lines,
)

HIDDEN_BEGIN, HIDDEN_END = "BEGIN HIDDEN TESTS", "END HIDDEN TESTS"


def hidden_secrets(source: Path) -> frozenset[str]:
    """Return the lines of hidden-test regions in ``source``'s notebooks that occur nowhere else.

    "Elsewhere" is every line of every file of ``source`` outside a hidden
    region, so that a line such as ``try:``, which the given code also
    has, is not mistaken for a hidden test.
    """
    hidden, visible = set(), set()
    for path in sorted(p for p in source.rglob("*") if p.is_file()):
        for _, line, in_hidden in _lines_with_regions(path, path.read_bytes()):
            (hidden if in_hidden else visible).add(line.strip())
    return frozenset(line for line in hidden - visible if line)


def _lines_with_regions(path: Path, content: bytes) -> Iterator[tuple[str, str, bool]]:
    """Yield (where, line, inside a hidden region) for each text line of a file."""
    in_hidden = False
    for where, line in text_lines(path, content):
        if HIDDEN_BEGIN in line:
            in_hidden = True
        elif HIDDEN_END in line:
            in_hidden = False
        else:
            yield where, line, in_hidden
