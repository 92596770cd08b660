"""The one leak scanner: what a release file shows that students must not see.

A release, the kit's own (``astar-kit release``) or an nbgrader course's
(``astar-kit nbgrader verify-release``), is checked file by file against:

- markers: any ``BEGIN``/``END`` ``SOLUTION`` or ``HIDDEN TESTS`` marker,
  however spaced or cased, anywhere in any file (a notebook's raw JSON too);
- solution lines: the lines inside the solution regions of the reference
  ``P1_astar.py`` that occur nowhere in its given code
  (:func:`autograder.release.markers.secret_lines`);
- hidden lines, for nbgrader: lines of hidden-test regions
  (``autograder/nbgrader/leaks.py`` finds them).

A secret line counts when a release line equals it, or, for lines long
enough not to be common words, when it appears inside a release line (a
commented-out or quoted solution). Notebooks are read cell by cell, sources
and outputs, because their JSON escapes the text.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from . import markers

MARKER = re.compile(r"(BEGIN|END)[\s_-]*(SOLUTION|HIDDEN[\s_-]*TESTS?)", re.IGNORECASE)
# Shorter secret lines (``continue``) count only as a whole line: as words
# they are everywhere.
LEAK_MIN_LENGTH = 16


@dataclass(frozen=True)
class Leak:
    """One secret found in a release file.

    Attributes
    ----------
    path : str
        The file, relative to the folder scanned.
    where : str
        Where in the file (``line 12``, ``cell 3 line 2``, ``cell 3 output``).
    kind : str
        ``marker``, ``solution line`` or ``hidden test line``.
    text : str
        The offending line, stripped.
    """

    path: str
    where: str
    kind: str
    text: str

    def __str__(self) -> str:
        return f"{self.path}: {self.where}: {self.kind}: {self.text[:120]!r}"


@dataclass(frozen=True)
class Secrets:
    """What a release must never contain (markers are always checked)."""

    solution_lines: frozenset[str]
    hidden_lines: frozenset[str] = frozenset()


def solution_secrets(reference: Path) -> frozenset[str]:
    """Return the secret solution lines of the reference ``P1_astar.py``."""
    text = reference.read_text(encoding="utf-8")
    return frozenset(markers.secret_lines(text, str(reference)))


def text_lines(path: Path, content: bytes) -> Iterator[tuple[str, str]]:
    """Yield (where, line) for every line of text a reader of the file can see.

    A notebook yields the lines of each cell's source and of its outputs
    (stream text, every text-like data value, tracebacks); any other file
    its decoded lines (undecodable bytes replaced, so a binary file is still
    searched for markers).
    """
    text = content.decode("utf-8", errors="replace")
    if path.suffix == ".ipynb":
        try:
            cells = json.loads(text).get("cells", [])
        except (ValueError, AttributeError):
            cells = None
        if cells is not None:
            yield from _notebook_lines(cells)
            return
    for number, line in enumerate(markers.split_lines(text), start=1):
        yield f"line {number}", line.rstrip("\r\n")


def _notebook_lines(cells: list) -> Iterator[tuple[str, str]]:
    for index, cell in enumerate(cells, start=1):
        for number, line in enumerate(_joined(cell.get("source", "")).splitlines(), start=1):
            yield f"cell {index} line {number}", line
        for output in cell.get("outputs", []) or []:
            for line in _output_text(output).splitlines():
                yield f"cell {index} output", line


def _output_text(output: dict) -> str:
    parts = [_joined(output.get("text", ""))]
    parts += [_joined(value) for value in (output.get("data") or {}).values()
              if isinstance(value, (str, list))]
    parts += [_joined(output.get("traceback", [])), str(output.get("evalue", ""))]
    return "\n".join(parts)


def _joined(value) -> str:
    if isinstance(value, list):
        return "".join(str(part) for part in value)
    return value if isinstance(value, str) else ""


def scan(files: dict[str, bytes], secrets: Secrets) -> list[Leak]:
    """Return every leak in ``files`` (relative name -> bytes), in file order."""
    leaks = []
    for name, content in sorted(files.items()):
        path = Path(name)
        found = [Leak(name, where, kind, line.strip())
                 for where, line in text_lines(path, content)
                 for kind in [_leak_in_line(line, secrets)] if kind]
        if path.suffix == ".ipynb" and not any(leak.kind == "marker" for leak in found):
            found += _raw_markers(name, content)
        leaks += found
    return leaks


def _raw_markers(name: str, content: bytes) -> list[Leak]:
    # A notebook's raw JSON too: a marker in its metadata or in a malformed
    # cell is invisible to the cell-by-cell reading.
    text = content.decode("utf-8", errors="replace")
    return [Leak(name, f"raw line {number}", "marker", line.strip())
            for number, line in enumerate(markers.split_lines(text), start=1)
            if MARKER.search(line)]


def _leak_in_line(line: str, secrets: Secrets) -> str | None:
    if MARKER.search(line):
        return "marker"
    if _contains(line, secrets.solution_lines):
        return "solution line"
    if _contains(line, secrets.hidden_lines):
        return "hidden test line"
    return None


def _contains(line: str, secret: Iterable[str]) -> bool:
    stripped = line.strip()
    return any(stripped == text or (len(text) >= LEAK_MIN_LENGTH and text in line)
               for text in secret)


def read_tree(folder: Path) -> dict[str, bytes]:
    """Return every file under ``folder`` (relative POSIX name -> bytes), nothing skipped.

    Caches and dot-files are read too: whatever is in the release folder
    is what nbgrader will hand out.
    """
    return {path.relative_to(folder).as_posix(): path.read_bytes()
            for path in sorted(folder.rglob("*")) if path.is_file()}
