"""Name what went wrong in a solve, from the evidence of the run only.

Each rule looks for one misconception's fingerprint in the replay's
findings or in the labels; none of them looks at which test is asking.
When no fingerprint fits, nothing is named and the message just says what
was observed.
"""

from __future__ import annotations

from ..labels import FORM_MISCONCEPTION, form_evidence, heuristic_form
from ..misconceptions import name
from ..problems import Problem
from ..replay import Replay, close, decode_labels
from .common import fmt_state


def labels_at(observation: dict, step: int | None) -> tuple[dict, dict]:
    """The g and f labels after ``step`` expansions (final ones if unknown)."""
    snapshots = observation.get("snapshots") or []
    snap = snapshots[step] if step is not None and step < len(snapshots) else observation.get(
        "final", {})
    return decode_labels(snap.get("g")), decode_labels(snap.get("f"))


def from_form(problem: Problem, g: dict, f: dict) -> dict | None:
    """A misconception when the labels show a priority other than g + h.

    The forms are told apart by Euclidean and Manhattan distances, which
    mean something only on the HW2 worlds; on the lesson's toy worlds only
    f = g (Dijkstra) is recognised, since it needs no geometry.
    """
    form = heuristic_form(g, f, problem.start, problem.goal)
    if problem.geometry is not None and form["form"] != "dijkstra":
        return _dijkstra_only(problem, g, f)
    misconception = FORM_MISCONCEPTION.get(form["form"])
    return name(misconception, form_evidence(form)) if misconception else None


def _dijkstra_only(problem: Problem, g: dict, f: dict) -> dict | None:
    states = [s for s in g if s in f and s != problem.start and isinstance(g[s], float)
              and isinstance(f[s], float)]
    telling = [s for s in states if problem.h(s) > 0]
    if len(telling) >= 2 and all(close(f[s], g[s]) for s in states):
        return name("dijkstra", f"In your run every label has f = g although h > 0 "
                    f"({len(states)} labelled states).")
    return None


def _f_from_old_g(observation: dict, problem: Problem, state, f_seen: float) -> bool:
    """True if ``f_seen`` equals g + h for a dearer g the state held earlier."""
    h = problem.h(state)
    for snap in observation.get("snapshots") or []:
        g_old = decode_labels(snap.get("g")).get(state)
        if isinstance(g_old, float) and close(f_seen, g_old + h):
            return True
    return False


def from_replay(problem: Problem, observation: dict, run: Replay) -> dict | None:
    """The misconception a failed replay points at, if the evidence singles one out."""
    facts, show = run.evidence, problem.label
    state = tuple(facts["state"]) if facts.get("state") else None
    if run.kind == "reexpanded":
        return name("no_closed_set", f"{show(state)} was expanded a second time at step "
                    f"{run.step}.")
    if run.kind == "wrong_g" and facts.get("seen") is not None:
        if facts["seen"] > facts["expected"] and facts.get("closed"):
            return name("no_closed_set", f"the closed state {show(state)} was relabelled with "
                        f"the dearer g = {facts['seen']:g} (its cost was final at "
                        f"{facts['expected']:g}).")
        if facts["seen"] > facts["expected"]:
            return name("worse_paths_accepted", f"g({show(state)}) rose to {facts['seen']:g} "
                        f"although a route of cost {facts['expected']:g} was already known.")
    if run.kind == "wrong_parent":
        return name("parent_not_updated", f"g({show(state)}) was corrected, but came_from "
                    f"still points along the old route.")
    if run.kind in ("wrong_f", "illegal_pop"):
        named = from_form(problem, *labels_at(observation, run.step))
        if named:
            return named
    if run.kind == "wrong_f" and facts.get("seen") is not None:
        if facts["seen"] > facts["expected"] and _f_from_old_g(observation, problem, state,
                                                               facts["seen"]):
            return name("f_not_updated", f"f({show(state)}) = {facts['seen']:g} still "
                        f"reflects a dearer route; g + h is {facts['expected']:g}.")
    if run.kind == "illegal_pop" and facts.get("all_fifo"):
        return name("bfs_order", f"every pop took the oldest open state; at step {run.step} "
                    f"that was {show(state)} (f = {facts['f_popped']:g}) while "
                    f"{show(tuple(facts['better']))} had f = {facts['f_better']:g}.")
    if run.kind == "stopped_early" and facts.get("better"):
        return name("goal_test_on_push", f"solve() returned while "
                    f"{show(tuple(facts['better']))} still had a lower f than the goal.")
    if run.kind == "stopped_early" and facts.get("mid_expansion"):
        return name("goal_test_on_push", f"solve() returned while generating the neighbours "
                    f"of {show(tuple(facts['mid_expansion']))}, as soon as the goal appeared "
                    "among them.")
    return None


SLIP_MISCONCEPTIONS = {"reversed": "path_reversed", "start_missing": "start_missing",
                       "goal_missing": "goal_missing"}


def from_slip(slip: str) -> dict | None:
    """The misconception of a slip in how the path was written out, if it has one."""
    if slip in SLIP_MISCONCEPTIONS:
        return name(SLIP_MISCONCEPTIONS[slip], "See the path above.")
    return None


def from_path(evidence: dict) -> dict | None:
    """A misconception shown by the shape of the returned path."""
    problem = evidence.get("path_problem")
    if problem == "off_grid" and evidence.get("state"):
        return name("float_drift", f"the path visits {fmt_state(evidence['state'])}, which is "
                    "not exactly on the grid.") if evidence.get("near_grid") else None
    return None
