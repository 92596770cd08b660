"""Check observations before any rubric check reads them.

Observations come from the sandbox, where the submission runs: the channel
is JSON, so they are plain data, but a submission can write its own lines to
the channel. Before any comparison the judge makes sure each observation is
made only of plain values (str, int, float, bool, None, list, tuple, dict
with str keys), with every float finite, within limits of depth, length and
total size, and shaped like what its case asks for (a ``call`` case has one
result per call). Anything else fails the test with a message; it never
reaches a check, so it never raises inside the judge.
"""

from __future__ import annotations

import math

MAX_DEPTH = 16
MAX_ITEMS = 2_000_000  # values of every kind, all observations of a test together
MAX_STRING = 10_000
CALL_KEYS = frozenset({"results", "missing", "exited", "constructor_raised",
                       "unencodable_observation", "probe_error"})
SOLVE_LISTS = ("expansions", "snapshots")
# The most states one get_neighbors answer may hold: 8 neighbours, with room for
# the duplicates and the state itself that a buggy stub returns.
MAX_NEIGHBORS = 64


class Invalid(Exception):
    """An observation that may not be judged."""


def problem(observations: list, cases) -> str | None:
    """Why the observations of a test may not be judged, or None if they may.

    Parameters
    ----------
    observations : list
        One observation per case, as the runner delivered them.
    cases : sequence
        The test's cases (objects with a ``payload`` dict, as sent to the probe).
    """
    budget = [MAX_ITEMS]
    try:
        for observation, case in zip(observations, cases, strict=True):
            if not isinstance(observation, dict):
                raise Invalid("an observation is not a JSON object")
            _plain(observation, budget)
            _shape(observation, getattr(case, "payload", {}) or {})
    except Invalid as error:
        return (f"The probe's observation for this test is malformed ({error}); it was "
                "not judged and counts as a failure.")
    except ValueError:
        return "The test's observations do not match its cases; this counts as a failure."
    return None


def _plain(root, budget: list[int]) -> None:
    """Raise Invalid unless ``root`` is plain, finite and within the limits.

    Iterative, with the leaves of each container checked in place: an
    observation is mostly lists of floats, and this runs on every test.
    """
    stack = [(root, 0)]
    while stack:
        value, depth = stack.pop()
        kind = type(value)
        if kind is dict:
            for key in value:
                if type(key) is not str or len(key) > MAX_STRING:
                    raise Invalid("a key is not a short string")
            children = value.values()
        elif kind is list or kind is tuple:
            children = value
        else:
            _leaf(value)
            continue
        budget[0] -= len(children) + 1
        if budget[0] < 0:
            raise Invalid("too much data")
        if depth >= MAX_DEPTH:
            raise Invalid("nested too deeply")
        for item in children:
            kind = type(item)
            if kind is float:
                if item - item != 0.0:  # nan and inf give nan
                    raise Invalid("a number is not finite")
            elif kind is list or kind is dict or kind is tuple:
                stack.append((item, depth + 1))
            else:
                _leaf(item)


def _leaf(value) -> None:
    kind = type(value)
    if value is None or kind is bool or kind is int:
        return
    if kind is float:
        if not math.isfinite(value):
            raise Invalid("a number is not finite")
        return
    if kind is str:
        if len(value) > MAX_STRING:
            raise Invalid("a string is too long")
        return
    raise Invalid(f"a value of type {kind.__name__} is not plain data")


def _answer_fits(method, value) -> None:
    """Raise Invalid if ``value`` is larger than any answer of ``method`` can be."""
    if method == "get_neighbors" and isinstance(value, list) and len(value) > MAX_NEIGHBORS:
        raise Invalid(f"get_neighbors returned {len(value)} states; a state has 8 "
                      "neighbours")
    if method in ("is_free", "distance") and isinstance(value, list):
        raise Invalid(f"{method} returned a list, not a single value")


def _shape(observation: dict, payload: dict) -> None:
    """Raise Invalid if the observation cannot belong to its case."""
    kind = payload.get("kind")
    if kind == "call":
        if not CALL_KEYS & observation.keys():
            raise Invalid("a call case without results")
        if "results" in observation:
            results = observation["results"]
            if not isinstance(results, list) or len(results) != len(payload.get("calls", ())):
                raise Invalid("the number of results differs from the number of calls")
            for result in results:
                if not isinstance(result, dict) or not {"value", "raised"} & result.keys():
                    raise Invalid("a call result is neither a value nor an exception")
                _answer_fits(payload.get("method"), result.get("value"))
    elif kind == "solve":
        for key in SOLVE_LISTS:
            if key in observation and not isinstance(observation[key], list):
                raise Invalid(f"{key} is not a list")
        limit = payload.get("max_expansions")
        expansions = observation.get("expansions", ())
        if isinstance(limit, int) and len(expansions) > limit + 1:
            raise Invalid("more expansions than the case allows")
        if len(observation.get("snapshots", ())) > len(expansions) + 1:
            raise Invalid("more snapshots than expansions")
        for key in ("final",):
            if key in observation and not isinstance(observation[key], dict):
                raise Invalid(f"{key} is not an object")
