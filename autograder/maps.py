"""Read worlds from map files: the kit's own format and MovingAI grids.

The kit map format (documented in ``maps/README.md``) is plain text:
``key: value`` lines, ``#`` comments, and ``kind: rectangles|grid|graph``
saying which :mod:`autograder.world` class the file describes. MovingAI
benchmark maps (``type octile`` headers) are read as 8-connected grids.

Every problem with a file raises :class:`MapError`, whose message reads
``FILE:LINE: what was wrong``, so that an instructor can jump to the line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from autograder.world import GraphWorld, GridWorld, RectWorld, World

#: Where the named maps live: ``maps/`` at the top of the repository.
MAPS_DIR = Path(__file__).resolve().parent.parent / "maps"

KINDS = ("rectangles", "grid", "graph")
_COMMON_KEYS = ("kind", "name", "start", "goal")
_KEYS = {
    "rectangles": _COMMON_KEYS + ("size", "bounds", "resolution", "obstacle", "inflate"),
    "grid": _COMMON_KEYS + ("connectivity", "rows"),
    "graph": _COMMON_KEYS + ("edge",),
}
_REPEATABLE = ("obstacle", "edge")

# Grid rows: "." free, "#" blocked, "S" / "G" free cells marking start / goal.
_ROW_CHARS = {".": False, "#": True, "S": False, "G": False}
# MovingAI terrain: passable and impassable characters.
_MOVINGAI_FREE = set(".GS")
_MOVINGAI_BLOCKED = set("@OTW")

_KEY_LINE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*)$")
_SEPARATORS = re.compile(r"[\s,]+")


class MapError(ValueError):
    """A map file could not be read; the message names the file and the line.

    Attributes
    ----------
    path : str
        The file.
    line : int or None
        1-based line number, or None when the problem is not on one line
        (the file is missing, or a value came from the caller).
    reason : str
        What was wrong, without the location.
    """

    def __init__(self, path, line: int | None, reason: str) -> None:
        self.path = str(path)
        self.line = line
        self.reason = reason
        where = self.path if line is None else f"{self.path}:{line}"
        super().__init__(f"{where}: {reason}")


@dataclass(frozen=True)
class _Entry:
    """One ``key: value`` line of a kit map."""

    key: str
    value: str
    line: int | None  # None: supplied by the caller, not read from the file

    @property
    def where(self) -> str:
        return f"'{self.key}'" if self.line is not None else f"{self.key} (given by the caller)"


def load_map(path, *, start=None, goal=None) -> World:
    """Read a world from a kit map or a MovingAI map.

    Parameters
    ----------
    path : str or Path
        The map file.
    start, goal : optional
        Override the file's start / goal: a pair of numbers for rectangle and
        grid worlds, a node name for graphs. MovingAI files have no start or
        goal of their own; without overrides they default to the first and
        the last free cell in file order (top-left first, row by row).

    Returns
    -------
    RectWorld, GridWorld or GraphWorld

    Raises
    ------
    MapError
        If the file cannot be read or is malformed.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise MapError(path, None, f"cannot read the map: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise MapError(path, None, "not a text file (not UTF-8)") from None
    lines = text.splitlines()
    first = next((ln.strip() for ln in lines if ln.strip()), "")
    if re.match(r"^type\s+\S+$", first):
        return _parse_movingai(path, lines, start, goal)
    return _KitParser(path, lines, start, goal).world()


def available_maps() -> list[str]:
    """Names of the maps in the repository's ``maps/`` folder, sorted."""
    return sorted(p.stem for p in MAPS_DIR.glob("*.map"))


def resolve_map(spec) -> Path:
    """Return the file meant by ``spec``: an existing path, or a name in ``maps/``.

    Raises
    ------
    MapError
        If ``spec`` is neither, listing the available names.
    """
    path = Path(spec)
    if path.is_file():
        return path
    name = path.name[:-4] if path.name.endswith(".map") else path.name
    named = MAPS_DIR / f"{name}.map"
    if str(path.parent) == "." and named.is_file():
        return named
    known = ", ".join(available_maps()) or "(none)"
    raise MapError(spec, None, f"no such map file, and no map of that name in maps/ ({known})")


def load_named(name: str, *, start=None, goal=None) -> World:
    """Load ``maps/<name>.map`` of the repository (``.map`` may be included).

    Raises
    ------
    MapError
        If there is no such map (the message lists the available names), or
        the file is malformed.
    """
    path = MAPS_DIR / (name if name.endswith(".map") else f"{name}.map")
    if Path(name).name != name or not path.is_file():
        known = ", ".join(available_maps()) or "(none)"
        raise MapError(path, None, f"no map named {name!r}; available: {known}")
    return load_map(path, start=start, goal=goal)


# -- the kit format ---------------------------------------------------------


class _KitParser:
    """Reads one kit map: lines -> entries -> a validated world."""

    def __init__(self, path: Path, lines: list[str], start, goal) -> None:
        self.path = path
        self.entries: dict[str, list[_Entry]] = {}
        self.rows: list[tuple[int, str]] = []
        self.rows_entry: _Entry | None = None
        self._read(lines)
        self.kind_entry = self._kind()
        self._check_keys()
        for key, override in (("start", start), ("goal", goal)):
            if override is not None:
                self.entries[key] = [_Entry(key, _override_text(override), None)]

    def error(self, line: int | None, reason: str) -> MapError:
        return MapError(self.path, line, reason)

    # reading ------------------------------------------------------------

    def _read(self, lines: list[str]) -> None:
        for number, raw in enumerate(lines, start=1):
            if self.rows_entry is not None:
                self.rows.append((number, raw.rstrip()))
                continue
            text = raw.split("#", 1)[0].strip()
            if not text:
                continue
            match = _KEY_LINE.match(text)
            if not match:
                raise self.error(number, f"expected 'key: value', got {text!r}")
            entry = _Entry(match.group(1), match.group(2).strip(), number)
            self._add(entry)
            if entry.key == "rows":
                if entry.value:
                    raise self.error(number, "'rows:' takes no value; rows go on the next lines")
                self.rows_entry = entry

    def _add(self, entry: _Entry) -> None:
        earlier = self.entries.setdefault(entry.key, [])
        if earlier and entry.key not in _REPEATABLE:
            raise self.error(
                entry.line, f"'{entry.key}' given twice (first on line {earlier[0].line})"
            )
        earlier.append(entry)

    def _kind(self) -> _Entry:
        if "kind" not in self.entries:
            first = min((e[0].line for e in self.entries.values()), default=1)
            raise self.error(first, f"no 'kind:' line (expected kind: {'|'.join(KINDS)})")
        entry = self.entries["kind"][0]
        if entry.value not in KINDS:
            raise self.error(
                entry.line, f"unknown kind {entry.value!r} (expected one of: {', '.join(KINDS)})"
            )
        return entry

    def _check_keys(self) -> None:
        allowed = _KEYS[self.kind_entry.value]
        for key, entries in self.entries.items():
            if key not in allowed:
                raise self.error(
                    entries[0].line,
                    f"unknown key {key!r} for a {self.kind_entry.value} map "
                    f"(expected one of: {', '.join(allowed)})",
                )

    # values -------------------------------------------------------------

    def one(self, key: str, *, required: bool = False) -> _Entry | None:
        entries = self.entries.get(key)
        if entries:
            return entries[0]
        if required:
            needs = "at least one" if key in _REPEATABLE else "a"
            raise self.error(
                self.kind_entry.line,
                f"a {self.kind_entry.value} map needs {needs} '{key}:' line; none found",
            )
        return None

    def numbers(self, entry: _Entry, names: tuple[str, ...]) -> tuple[float, ...]:
        """Parse ``entry`` as exactly ``len(names)`` finite numbers."""
        tokens = [t for t in _SEPARATORS.split(entry.value) if t]
        expected = f"{len(names)} number{'s' if len(names) > 1 else ''} ({' '.join(names)})"
        if len(tokens) != len(names):
            raise self.error(entry.line, f"{entry.where} expects {expected}, got {entry.value!r}")
        values = []
        for token in tokens:
            try:
                value = float(token)
            except ValueError:
                raise self.error(entry.line, f"bad number {token!r} in {entry.where}") from None
            if not math.isfinite(value):
                raise self.error(entry.line, f"{entry.where} must be finite, got {token!r}")
            values.append(value)
        return tuple(values)

    def integers(self, entry: _Entry, names: tuple[str, ...]) -> tuple[int, ...]:
        values = self.numbers(entry, names)
        if any(v != int(v) for v in values):
            raise self.error(entry.line, f"{entry.where} expects integers, got {entry.value!r}")
        return tuple(int(v) for v in values)

    def name(self) -> str:
        entry = self.one("name")
        return entry.value if entry and entry.value else self.path.stem

    # worlds ---------------------------------------------------------------

    def world(self) -> World:
        build = {"rectangles": self._rectangles, "grid": self._grid, "graph": self._graph}
        try:
            return build[self.kind_entry.value]()
        except ValueError as exc:
            if isinstance(exc, MapError):
                raise
            # The world's own checks are a backstop; the parser's come first.
            raise self.error(self.kind_entry.line, str(exc)) from None

    def _rectangles(self) -> RectWorld:
        size = self.one("size", required=True)
        width, height = self.numbers(size, ("width", "height"))
        if width <= 0 or height <= 0:
            raise self.error(size.line, f"'size' must be positive, got {size.value!r}")
        lo, hi = (0.0, 0.0), (width, height)
        bounds = self.one("bounds")
        if bounds:
            x_lo, y_lo, x_hi, y_hi = self.numbers(bounds, ("x_lo", "y_lo", "x_hi", "y_hi"))
            if x_lo > x_hi or y_lo > y_hi:
                raise self.error(bounds.line, "'bounds' lower corner exceeds the upper corner")
            lo, hi = (x_lo, y_lo), (x_hi, y_hi)
        resolution = 1.0
        if entry := self.one("resolution"):
            (resolution,) = self.numbers(entry, ("resolution",))
            if resolution <= 0:
                raise self.error(entry.line, f"'resolution' must be positive, got {entry.value!r}")
        obstacles = []
        for entry in self.entries.get("obstacle", []):
            x_lo, y_lo, x_hi, y_hi = self.numbers(entry, ("x_lo", "y_lo", "x_hi", "y_hi"))
            if x_lo > x_hi or y_lo > y_hi:
                raise self.error(entry.line, "obstacle's lower corner exceeds its upper corner")
            obstacles.append(((x_lo, y_lo), (x_hi, y_hi)))
        start = self.one("start", required=True)
        goal = self.one("goal", required=True)
        world = RectWorld(
            self.name(), width, height, tuple(obstacles),
            self.numbers(start, ("x", "y")), self.numbers(goal, ("x", "y")),
            resolution=resolution, lo=lo, hi=hi,
        )
        if entry := self.one("inflate"):
            (radius,) = self.numbers(entry, ("radius",))
            if radius < 0:
                raise self.error(entry.line, f"'inflate' must be >= 0, got {entry.value!r}")
            world = world.inflated(radius)
        self._check_rect_ends(world, start, goal)
        return world

    def _check_rect_ends(self, world: RectWorld, start: _Entry, goal: _Entry) -> None:
        """The start and the snapped goal must be free states."""
        ends = ((start, world.start, world.start), (goal, world.goal, world.snap(world.goal)))
        for entry, given, state in ends:
            if world.is_free(state):
                continue
            if not world.in_bounds(state):
                where = "outside the bounds"
            else:
                where = "inside an obstacle (obstacles grow by 1% of the size, plus any 'inflate')"
            snapped = "" if state == given else f", which snaps to {_fmt(state)},"
            raise self.error(entry.line, f"{entry.where} {_fmt(given)}{snapped} is {where}")

    def _grid(self) -> GridWorld:
        if self.rows_entry is None:
            self.one("rows", required=True)
        rows = self._grid_rows()
        height, width = len(rows), len(rows[0][1])
        blocked, marks = set(), {"S": [], "G": []}
        for r, (line, text) in enumerate(rows):
            y = height - 1 - r  # the top line is the highest y
            for x, char in enumerate(text):
                if char not in _ROW_CHARS:
                    raise self.error(line, f"bad cell {char!r} in column {x + 1} (use . # S G)")
                if _ROW_CHARS[char]:
                    blocked.add((x, y))
                if char in marks:
                    marks[char].append((line, (x, y)))
        ends = {key: self._grid_end(key, marks[key[0].upper()]) for key in ("start", "goal")}
        connectivity = 8
        if entry := self.one("connectivity"):
            (connectivity,) = self.integers(entry, ("4|8",))
            if connectivity not in (4, 8):
                raise self.error(entry.line, f"'connectivity' must be 4 or 8, got {entry.value!r}")
        for key, (line, cell) in ends.items():
            self._check_cell(line, key, cell, width, height, blocked)
        return GridWorld(
            self.name(), width, height, frozenset(blocked),
            ends["start"][1], ends["goal"][1], connectivity,
        )

    def _grid_rows(self) -> list[tuple[int, str]]:
        rows = list(self.rows)
        while rows and not rows[-1][1]:
            rows.pop()  # trailing blank lines end the file, not the board
        if not rows:
            raise self.error(self.rows_entry.line, "'rows:' is followed by no rows")
        width = len(rows[0][1])
        for line, text in rows:
            if not text:
                raise self.error(line, "blank line inside the rows block (rows run to the end)")
            if len(text) != width:
                raise self.error(
                    line, f"ragged rows: this row has {len(text)} cells, the first has {width}"
                )
        return rows

    def _grid_end(self, key: str, marks: list[tuple[int, tuple[int, int]]]):
        """Return ``(line, cell)`` of the start or goal, from its key or its mark."""
        letter = key[0].upper()
        entry = self.one(key)
        if len(marks) > 1:
            raise self.error(marks[1][0], f"more than one {letter} in the rows (first on line "
                                          f"{marks[0][0]})")
        if entry and marks and entry.line is not None:
            raise self.error(entry.line, f"'{key}' given twice: here and as {letter} on line "
                                         f"{marks[0][0]}")
        if entry:
            return entry.line, self.integers(entry, ("x", "y"))
        if marks:
            return marks[0]
        raise self.error(
            self.kind_entry.line, f"a grid map needs a '{key}:' line or an {letter} in the rows"
        )

    def _check_cell(self, line, key, cell, width, height, blocked) -> None:
        label = f"'{key}'" if line is not None else f"{key} (given by the caller)"
        if not (0 <= cell[0] < width and 0 <= cell[1] < height):
            raise self.error(line, f"{label} {cell} is outside the {width} x {height} grid")
        if cell in blocked:
            raise self.error(line, f"{label} {cell} is a blocked cell")

    def _graph(self) -> GraphWorld:
        edges, seen = [], {}
        for entry in self.entries.get("edge", []):
            edges.append(self._edge(entry, seen))
        if not edges:
            self.one("edge", required=True)
        nodes = {n for u, v, _ in edges for n in (u, v)}
        ends = {}
        for key in ("start", "goal"):
            entry = self.one(key, required=True)
            if len(entry.value.split()) != 1:
                raise self.error(entry.line, f"{entry.where} expects one node name, got "
                                             f"{entry.value!r}")
            if entry.value not in nodes:
                raise self.error(entry.line, f"{entry.where} {entry.value!r} is not a node of any "
                                             "edge")
            ends[key] = entry.value
        return GraphWorld(self.name(), tuple(edges), ends["start"], ends["goal"])

    def _edge(self, entry: _Entry, seen: dict) -> tuple[str, str, float]:
        tokens = entry.value.split()
        if len(tokens) != 3:
            raise self.error(entry.line, f"'edge' expects 'NODE NODE WEIGHT', got {entry.value!r}")
        u, v, weight = tokens
        (w,) = self.numbers(_Entry("edge", weight, entry.line), ("weight",))
        if w < 0:
            raise self.error(entry.line, f"edge weight must be >= 0, got {weight}")
        if u == v:
            raise self.error(entry.line, f"edge {u}-{v} joins a node to itself")
        key = frozenset((u, v))
        if key in seen:
            raise self.error(entry.line, f"edge {u}-{v} given twice (first on line {seen[key]})")
        seen[key] = entry.line
        return (u, v, w)


# -- MovingAI ---------------------------------------------------------------


def _parse_movingai(path: Path, lines: list[str], start, goal) -> GridWorld:
    """Read a MovingAI ``.map``: header, ``map``, then ``height`` rows of ``width``."""
    header, body_at = _movingai_header(path, lines)
    width, height = header["width"], header["height"]
    body = [(n, lines[n - 1].rstrip("\r\n")) for n in range(body_at, len(lines) + 1)]
    while body and not body[-1][1].strip():
        body.pop()
    if len(body) != height:
        raise MapError(path, body[-1][0] if body else body_at - 1,
                       f"expected {height} map rows (the header's height), found {len(body)}")
    blocked, free_in_order = set(), []
    for r, (line, text) in enumerate(body):
        if len(text) != width:
            raise MapError(path, line, f"row has {len(text)} cells, the header's width is {width}")
        y = height - 1 - r  # MovingAI's first row is the top; our y points up
        for x, char in enumerate(text):
            if char in _MOVINGAI_BLOCKED:
                blocked.add((x, y))
            elif char in _MOVINGAI_FREE:
                free_in_order.append((x, y))
            else:
                raise MapError(path, line, f"bad terrain {char!r} in column {x + 1} "
                                           "(free: . G S; blocked: @ O T W)")
    if not free_in_order:
        raise MapError(path, body_at, "the map has no free cell")
    ends = []
    for key, override, default in (("start", start, free_in_order[0]),
                                   ("goal", goal, free_in_order[-1])):
        cell = default if override is None else _override_cell(path, key, override)
        if not (0 <= cell[0] < width and 0 <= cell[1] < height) or cell in blocked:
            raise MapError(path, None, f"{key} {cell} (given by the caller) is not a free cell")
        ends.append(cell)
    return GridWorld(path.stem, width, height, frozenset(blocked), ends[0], ends[1], 8)


def _movingai_header(path: Path, lines: list[str]) -> tuple[dict[str, int], int]:
    """Return the header's ``height`` and ``width`` and the line number after ``map``."""
    header: dict[str, int] = {}
    for number, raw in enumerate(lines, start=1):
        text = raw.strip()
        if not text:
            continue
        if text == "map":
            for key in ("height", "width"):
                if key not in header:
                    raise MapError(path, number, f"header has no '{key}' line before 'map'")
            return header, number + 1
        parts = text.split()
        if len(parts) != 2 or parts[0] not in ("type", "height", "width"):
            raise MapError(path, number, f"bad MovingAI header line {text!r} "
                                         "(expected type/height/width, then 'map')")
        key, value = parts
        if key == "type":
            continue  # 'octile' by convention; the rows say all we need
        if not value.isdigit() or int(value) < 1:
            raise MapError(path, number, f"'{key}' must be a positive whole number, got {value!r}")
        header[key] = int(value)
    raise MapError(path, len(lines), "no 'map' line ends the MovingAI header")


# -- helpers ----------------------------------------------------------------


def _override_text(value) -> str:
    """A caller's start/goal as the text a map line would hold."""
    if isinstance(value, str):
        return value
    return " ".join(str(v) for v in value)


def _override_cell(path: Path, key: str, value) -> tuple[int, int]:
    try:
        parts = _SEPARATORS.split(value.strip()) if isinstance(value, str) else value
        x, y = (float(v) for v in parts)
    except (TypeError, ValueError):
        raise MapError(path, None, f"{key} must be two whole numbers, got {value!r}") from None
    if x != int(x) or y != int(y):
        raise MapError(path, None, f"{key} must be two whole numbers, got {value!r}")
    return (int(x), int(y))


def _fmt(point) -> str:
    return "(" + ", ".join(f"{c:g}" for c in point) + ")"
