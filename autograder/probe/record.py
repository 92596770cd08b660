"""Watch a solve from the inside: each call of get_neighbors is an expansion.

At every expansion the recorder notes the expanded state with its labels and,
in ``full`` mode, snapshots the open set and every g, f and parent label:
exactly what the lesson's tables show. The snapshot is taken *before* the
neighbours of the state are generated, so it shows the search as the previous
step left it.
"""

from __future__ import annotations

from . import encode


class ExpansionLimit(BaseException):
    """Raised inside solve() when it expands far more than the world holds."""


# is_free calls one expansion may make (8 neighbours, checked twice over by a
# cautious solve) before the run counts as expanding far too much.
FREE_CHECKS_PER_EXPANSION = 16


class Recorder:
    """Collects expansions and snapshots while ``active``."""

    def __init__(self, full: bool, limit: int):
        self.full = full
        self.limit = limit
        self.active = False
        self.expansions: list[dict] = []
        self.snapshots: list[dict] = []
        self.truncated = False
        self.free_checks = 0
        self.off_contract: str | None = None  # the first get_neighbors answer not a list of tuples

    def on_free_check(self) -> None:
        """Count one is_free call; a search that makes its own neighbours is bound too."""
        if not self.active:
            return
        self.free_checks += 1
        if self.free_checks > FREE_CHECKS_PER_EXPANSION * (self.limit + 1):
            self.truncated = True
            self.active = False
            raise ExpansionLimit(f"more than {FREE_CHECKS_PER_EXPANSION * (self.limit + 1)} "
                                 "is_free checks")

    def on_neighbors(self, neighbors) -> None:
        """Note the first answer of get_neighbors that breaks its contract."""
        if self.active and self.off_contract is None and not encode.is_state_list(neighbors):
            self.off_contract = encode.kind_of(neighbors)

    def on_expand(self, astar, x) -> None:
        """Record one expansion of state ``x``."""
        if not self.active:
            return
        if len(self.expansions) >= self.limit:
            self.truncated = True
            self.active = False
            raise ExpansionLimit(f"more than {self.limit} expansions")
        self.expansions.append(
            {"x": encode.state(x), "g": _label(astar, "cost_to_arrive", x),
             "f": _label(astar, "est_cost_through", x)}
        )
        if self.full:
            self.snapshots.append(snapshot(astar))


def observed_get_neighbors(function, recorder: Recorder):
    """Wrap a get_neighbors implementation so each call is recorded."""

    def get_neighbors(self, x):
        recorder.on_expand(self, x)
        neighbors = function(self, x)
        recorder.on_neighbors(neighbors)
        return neighbors

    return get_neighbors


def observed_is_free(function, recorder: Recorder):
    """Wrap an is_free implementation so each call is counted."""

    def is_free(self, x):
        recorder.on_free_check()
        return function(self, x)

    return is_free


def snapshot(astar) -> dict:
    """Return the search's bookkeeping as plain data."""
    return {
        "g": encode.label_map(getattr(astar, "cost_to_arrive", {})),
        "f": encode.label_map(getattr(astar, "est_cost_through", {})),
        "parent": encode.label_map(getattr(astar, "came_from", {}), encode.state),
        "open": encode.states(getattr(astar, "open_set", ())),
        "closed": encode.states(getattr(astar, "closed_set", ())),
    }


def _label(astar, attribute: str, x):
    try:
        return encode.number(getattr(astar, attribute)[x])
    except Exception as error:  # noqa: BLE001 - a missing label is an observation
        return {"missing": type(error).__name__}
