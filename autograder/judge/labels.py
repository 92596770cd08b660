"""Read which priority a solve really used from its g and f labels.

The handout's A* sets f = g + h with h the Euclidean distance to the goal.
Common slips leave a clear fingerprint in the labels: f = g (Dijkstra),
f = h (greedy), f = g + eps * h (weighted), f = g + Manhattan. The form is
named only when it fits every labelled state and the states tell the forms
apart; otherwise it is "unknown".
"""

from __future__ import annotations

import math

from .replay import close

MIN_STATES = 3


def heuristic_form(g: dict, f: dict, start, goal) -> dict:
    """Return ``{"form": name, ...}`` for the labels ``g`` and ``f``.

    Names: ``a_star``, ``dijkstra``, ``greedy``, ``weighted`` (with
    ``eps``), ``manhattan``, ``unknown``. The start is left out: the given
    constructor labels it, not the student's loop.
    """
    states = [s for s in g if s in f and s != start and isinstance(g[s], float)
              and isinstance(f[s], float)]
    euclid = {s: math.hypot(s[0] - goal[0], s[1] - goal[1]) for s in states}
    manhattan = {s: abs(s[0] - goal[0]) + abs(s[1] - goal[1]) for s in states}
    telling = [s for s in states if euclid[s] > 0 and not close(euclid[s], manhattan[s])
               and g[s] > 0]
    if len(telling) < MIN_STATES:
        return {"form": "unknown", "states": len(states)}
    candidates = {
        "a_star": lambda s: g[s] + euclid[s],
        "dijkstra": lambda s: g[s],
        "greedy": lambda s: euclid[s],
        "manhattan": lambda s: g[s] + manhattan[s],
    }
    for form, predict in candidates.items():
        if all(close(f[s], predict(s)) for s in states):
            return {"form": form, "states": len(states)}
    eps = (f[telling[0]] - g[telling[0]]) / euclid[telling[0]]
    if eps > 1 and not close(eps, 1.0) and all(
            close(f[s], g[s] + eps * euclid[s]) for s in states):
        return {"form": "weighted", "eps": eps, "states": len(states)}
    return {"form": "unknown", "states": len(states)}


FORM_MISCONCEPTION = {"dijkstra": "dijkstra", "greedy": "greedy", "weighted": "weighted_heuristic",
                      "manhattan": "manhattan_heuristic"}


def form_evidence(form: dict) -> str:
    """One sentence describing the labels' fingerprint."""
    text = {
        "dijkstra": "every label has f = g: the heuristic never enters the priority",
        "greedy": "every label has f = h: the cost so far never enters the priority",
        "manhattan": "every label has f = g + |dx| + |dy| (Manhattan distance to the goal)",
        "weighted": f"every label has f = g + {form.get('eps', 0):.3g} * h",
    }[form["form"]]
    return f"In your run, {text} ({form['states']} labelled states)."
