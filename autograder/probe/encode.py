"""Turn whatever student code returned into plain JSON values.

Only plain numbers, booleans, strings, lists and dicts leave the sandbox.
Anything that cannot be converted is reported as ``{"unencodable": repr}``,
so the judge sees what came back without ever handling the object itself.
"""

from __future__ import annotations

import itertools
import linecache
import math
import sys

from autograder.assignment import MODULE

MAX_REPR = 200
MAX_CODE = 160
MAX_ITEMS = 200_000


def number(value) -> float | bool | dict:
    """Return ``value`` as a plain float (bools stay bools, text is not a number)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, (str, bytes)):
        return unencodable(value)
    try:
        result = float(value)
    except Exception as error:  # noqa: BLE001 - any failure is an observation
        return unencodable(value, error)
    return result if math.isfinite(result) else {"nonfinite": repr(result)}


def truth(value) -> bool | dict:
    """Return ``bool(value)``, or an unencodable marker if that raises."""
    try:
        return bool(value)
    except Exception as error:  # noqa: BLE001
        return unencodable(value, error)


def state(value) -> list | dict:
    """Return a state as a list of two plain floats."""
    try:
        items = list(value)
    except Exception as error:  # noqa: BLE001
        return unencodable(value, error)
    if len(items) != 2:
        return {"unencodable": _short_repr(value), "why": "a state must have 2 coordinates"}
    coords = [number(c) for c in items]
    if any(not isinstance(c, float) for c in coords):
        return {"unencodable": _short_repr(value), "why": "coordinates must be numbers"}
    return coords


def states(values) -> list | dict:
    """Return a sequence of states as a list of encoded states."""
    try:
        items = list(values)
    except Exception as error:  # noqa: BLE001
        return unencodable(values, error)
    if len(items) > MAX_ITEMS:
        return {"unencodable": f"{len(items)} items", "why": "too many items"}
    return [state(item) for item in items]


MAX_NEIGHBORS = 64  # what the judge accepts of one get_neighbors answer


def neighbor_states(values) -> list | dict:
    """A get_neighbors answer as states, unless it holds far more than a state has."""
    try:
        items = list(itertools.islice(iter(values), MAX_NEIGHBORS + 1))
    except Exception as error:  # noqa: BLE001
        return unencodable(values, error)
    if len(items) > MAX_NEIGHBORS:
        return {"unencodable": f"more than {MAX_NEIGHBORS} states",
                "why": "a state has 8 neighbours"}
    return states(items)


def is_state_list(value) -> bool:
    """True for what the handout's get_neighbors returns: a list of tuples."""
    return isinstance(value, list) and all(isinstance(item, tuple) for item in value)


def kind_of(value) -> str:
    """What a returned collection is made of, e.g. ``list of ndarray``."""
    container = type(value).__name__
    if not isinstance(value, (list, tuple)):
        return container
    items = sorted({type(item).__name__ for item in value[:MAX_ITEMS]})
    return f"{container} of {' and '.join(items)}" if items else f"empty {container}"


def label_map(mapping, value_encoder=number) -> list | dict:
    """Return a dict keyed by states as a list of ``[state, value]`` pairs."""
    try:
        items = list(mapping.items())
    except Exception as error:  # noqa: BLE001
        return unencodable(mapping, error)
    if len(items) > MAX_ITEMS:
        return {"unencodable": f"{len(items)} items", "why": "too many items"}
    return [[state(key), value_encoder(value)] for key, value in items]


def exception(error: BaseException) -> dict:
    """Describe an exception raised by student code: its type, text and line.

    The text is whatever the submission put there (the inputs of hidden cases
    read from the probe's frames, paths of the machine): the judge never shows
    it to the student (``judge/checks/common.raised_text``), who is told the
    type, and the line of their file where it was raised with its code.
    """
    described = {"type": _short_repr(type(error).__name__),
                 "message": _short_repr(str(error))}
    line = _student_line(error)
    if line is not None:
        described["line"], described["code"], described["function"] = line
    return described


def kit_exception(error: BaseException) -> dict:
    """Describe an exception of the kit's own code, for the instructor."""
    return {"type": type(error).__name__, "message": _short_repr(str(error))}


STUDENT_MODULE = MODULE


def _student_line(error: BaseException) -> tuple[int, str, str] | None:
    """The last line of the submission the traceback passes through: number, code, function."""
    module = sys.modules.get(STUDENT_MODULE)
    filename = getattr(module, "__file__", None)
    found, tb = None, error.__traceback__
    while tb is not None:
        if filename and tb.tb_frame.f_code.co_filename == filename:
            found = tb
        tb = tb.tb_next
    if found is None:
        return None
    line = found.tb_lineno
    return (line, linecache.getline(filename, line).strip()[:MAX_CODE],
            found.tb_frame.f_code.co_name[:80])


def unencodable(value, error: BaseException | None = None) -> dict:
    """Mark a value that could not be turned into plain data."""
    marker = {"unencodable": _short_repr(value)}
    if error is not None:
        marker["why"] = f"{type(error).__name__}: {_short_repr(str(error))}"
    return marker


def _short_repr(value) -> str:
    try:
        text = repr(value) if not isinstance(value, str) else value
    except Exception:  # noqa: BLE001
        text = f"<{type(value).__name__} with a failing repr>"
    return text if len(text) <= MAX_REPR else text[:MAX_REPR] + "..."
