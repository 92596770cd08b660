"""Name what went wrong in a solve, from the evidence of the run only.

Each rule looks for one misconception's fingerprint in the replay's
findings or in the labels; none of them looks at which test is asking.
When no fingerprint fits, nothing is named and the message just says what
was observed.
"""

from __future__ import annotations

from ..evidence import declare
from ..labels import FORM_MISCONCEPTION, form_evidence, heuristic_form
from ..misconceptions import Named, either, name
from ..problems import Problem, State
from ..replay import Replay, close, decode_labels, decode_states
from .common import fmt_state

# The replay's facts (``from_replay``, which solve's checks copy into the test's
# evidence) and the path's (``from_path``).
EVIDENCE_READ = declare(__name__, {
    "state", "seen", "expected", "closed", "all_fifo", "f_popped", "better", "f_better",
    "mid_expansion", "path_problem", "near_grid"})


def labels_at(observation: dict, step: int | None) -> tuple[dict, dict]:
    """The g and f labels after ``step`` expansions (final ones if unknown)."""
    snapshots = observation.get("snapshots") or []
    snap = snapshots[step] if step is not None and step < len(snapshots) else observation.get(
        "final", {})
    return decode_labels(snap.get("g")), decode_labels(snap.get("f"))


def from_form(problem: Problem, g: dict, f: dict) -> Named | None:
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


def _dijkstra_only(problem: Problem, g: dict, f: dict) -> Named | None:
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


def expanded_states(observation: dict) -> list[State]:
    """The states get_neighbors was called on, in order."""
    return [tuple(e["x"]) for e in observation.get("expansions", [])
            if isinstance(e.get("x"), list) and len(e["x"]) == 2]


def from_reexpansion(observation: dict, show=fmt_state) -> Named | None:
    """Why a state was expanded twice, when the run shows it.

    A state expanded twice in a row cannot have been put back by a
    neighbour in between: if the open set still holds it, it was never
    removed. A repeated state the closed set never held, or one re-opened
    later, is a closed state expanded again.
    """
    expanded = expanded_states(observation)
    seen: set[State] = set()
    for i, x in enumerate(expanded):
        if x not in seen:
            seen.add(x)
            continue
        snap = _snapshot_before(observation, i)
        open_now = set(decode_states(snap.get("open")))
        closed = set(decode_states(snap.get("closed")))
        if expanded[i - 1] == x and x in open_now:
            return name("open_set_not_removed", f"{show(x)} was expanded twice in a row "
                        f"(expansions {i} and {i + 1}), and open_set still held it: nothing "
                        "in between could have put it back, so it was never removed.")
        where = ("the closed set was empty" if not closed else
                 f"{show(x)} was in the closed set" if x in closed else
                 f"the closed set did not hold {show(x)}")
        return name("no_closed_set", f"{show(x)} was expanded again at expansion {i + 1}; "
                    f"{where}.")
    return None


def _snapshot_before(observation: dict, i: int) -> dict:
    """The labels just before expansion ``i`` (0-based), or the final ones in light mode."""
    snapshots = observation.get("snapshots")
    if snapshots and i < len(snapshots) and isinstance(snapshots[i], dict):
        return snapshots[i]
    final = observation.get("final")
    return final if isinstance(final, dict) else {}


def from_no_expansions(observation: dict) -> Named | None:
    """own_successors when solve() searched without ever calling get_neighbors."""
    if observation.get("expansions"):
        return None
    final = observation.get("final") if isinstance(observation.get("final"), dict) else {}
    labelled = len(decode_labels(final.get("g")))
    closed = len(decode_states(final.get("closed")))
    if labelled <= 1 and closed == 0:
        return None
    return name("own_successors", f"Your solve() never called get_neighbors, yet it labelled "
                f"{labelled} states and closed {closed}.")


def from_step_costs(problem: Problem, snap: dict, own_distance: bool = False) -> Named | None:
    """constant_step_cost when every g is one constant times the moves from the start.

    Named only when some of those routes really cost something else, so a
    world whose moves all cost the same never accuses anyone. With the
    student's own distance (integration) a distance that gives every move
    one length leaves the same trace, so both causes are named.
    """
    return _constant_step(problem, *labelled_routes(problem, snap), own_distance)


def _constant_step(problem: Problem, g: dict, routes: dict, own_distance: bool) -> Named | None:
    if len(routes) < 2:
        return None
    first = next(iter(routes))
    step = g[first] / routes[first][0]
    if step <= 0 or not all(close(g[s], step * moves) for s, (moves, _) in routes.items()):
        return None
    telling = [(s, moves, cost) for s, (moves, cost) in routes.items()
               if not close(cost, g[s])]
    if not telling:
        return None
    s, moves, cost = telling[0]
    moved = f"{moves} move" + ("s" if moves != 1 else "")
    evidence = (f"In your run every g is {step:g} times the number of moves from the start: "
                f"g({problem.label(s) or fmt_state(s)}) = {g[s]:g} after {moved}, which "
                f"cost {cost:g}.")
    if own_distance:
        return either("constant_step_cost", "diagonal_cost_one", evidence)
    return name("constant_step_cost", evidence)


def _stale_parents(problem: Problem, g: dict, routes: dict) -> Named | None:
    """parent_not_updated when came_from leads along a dearer route than g says."""
    for s, (_, cost) in routes.items():
        if cost > g[s] and not close(cost, g[s]):
            return name("parent_not_updated", f"In your run g({problem.label(s) or fmt_state(s)})"
                        f" = {g[s]:g}, but following came_from back to the start costs "
                        f"{cost:g}.")
    return None


def labelled_routes(problem: Problem, snap: dict) -> tuple[dict, dict]:
    """The g labels of ``snap``, and (moves, true cost) of each labelled state's parent route.

    States whose parents do not lead back to the start along edges of the
    world are left out of the routes.
    """
    g = {s: v for s, v in decode_labels(snap.get("g")).items() if isinstance(v, float)}
    parent = decode_labels(snap.get("parent"))
    routes = {s: _route_cost(problem, s, parent) for s in g if s != problem.start}
    return g, {s: r for s, r in routes.items() if r is not None}


def _route_cost(problem: Problem, s: State, parent: dict) -> tuple[int, float] | None:
    """(moves, true cost) of the route the parents give from the start to ``s``."""
    moves, cost, seen = 0, 0.0, {s}
    while s != problem.start:
        p = parent.get(s)
        edge = dict(problem.neighbors(p)).get(s) if isinstance(p, tuple) else None
        if edge is None or p in seen:
            return None
        moves, cost, s = moves + 1, cost + edge, p
        seen.add(s)
    return (moves, cost) if moves else None


def from_run(problem: Problem, observation: dict, own_distance: bool = False) -> Named | None:
    """What the final labels of a run whose result was wrong show, if anything."""
    final = observation.get("final") if isinstance(observation.get("final"), dict) else {}
    named = from_no_expansions(observation) or from_reexpansion(observation)
    if named:
        return named
    g, routes = labelled_routes(problem, final)
    return (_constant_step(problem, g, routes, own_distance)
            # g from the student's own distance is not the judge's cost: no parent check then
            or (None if own_distance else _stale_parents(problem, g, routes))
            or from_form(problem, g, decode_labels(final.get("f"))))


def from_replay(problem: Problem, observation: dict, run: Replay) -> Named | None:
    """The misconception a failed replay points at, if the evidence singles one out."""
    facts, show = run.evidence, problem.label
    state = tuple(facts["state"]) if facts.get("state") else None
    no_expansions = from_no_expansions(observation)
    if no_expansions:
        return no_expansions
    if run.kind == "reexpanded":
        return from_reexpansion(observation, lambda s: show(s) or fmt_state(s))
    if run.kind == "wrong_g":
        constant = from_step_costs(problem, _snapshot_before(observation, run.step or 0))
        if constant:
            return constant
    if run.kind == "wrong_g" and facts.get("seen") is not None:
        if facts["seen"] > facts["expected"] and facts.get("closed"):
            return name("no_closed_set", f"The closed state {show(state)} was relabelled with "
                        f"the dearer g = {facts['seen']:g} (its cost was final at "
                        f"{facts['expected']:g}).")
        if facts["seen"] > facts["expected"]:
            return name("worse_paths_accepted", f"In your run g({show(state)}) rose to "
                        f"{facts['seen']:g} although a route of cost {facts['expected']:g} "
                        "was already known.")
    if run.kind == "wrong_parent":
        return name("parent_not_updated", f"In your run g({show(state)}) was corrected, but "
                    "came_from still points along the old route.")
    if run.kind in ("wrong_f", "illegal_pop"):
        named = from_form(problem, *labels_at(observation, run.step))
        if named:
            return named
    if run.kind == "wrong_f" and facts.get("seen") is not None:
        if facts["seen"] > facts["expected"] and _f_from_old_g(observation, problem, state,
                                                               facts["seen"]):
            return name("f_not_updated", f"In your run f({show(state)}) = {facts['seen']:g} "
                        "still "
                        f"reflects a dearer route; g + h is {facts['expected']:g}.")
    if run.kind == "illegal_pop" and facts.get("all_fifo"):
        return name("bfs_order", f"Every pop took the oldest open state; at step {run.step} "
                    f"that was {show(state)} (f = {facts['f_popped']:g}) while "
                    f"{show(tuple(facts['better']))} had f = {facts['f_better']:g}.")
    if run.kind == "stopped_early" and facts.get("better"):
        return name("goal_test_on_push", f"Your solve() returned while "
                    f"{show(tuple(facts['better']))} still had a lower f than the goal.")
    if run.kind == "stopped_early" and facts.get("mid_expansion"):
        return name("goal_test_on_push", f"Your solve() returned while generating the "
                    "neighbours "
                    f"of {show(tuple(facts['mid_expansion']))}, as soon as the goal appeared "
                    "among them.")
    return None


SLIP_MISCONCEPTIONS = {"reversed": "path_reversed", "start_missing": "start_missing",
                       "goal_missing": "goal_missing"}


def from_slip(slip: str) -> Named | None:
    """The misconception of a slip in how the path was written out, if it has one."""
    if slip in SLIP_MISCONCEPTIONS:
        return name(SLIP_MISCONCEPTIONS[slip], "See the path above.")
    return None


def from_path(evidence: dict) -> Named | None:
    """A misconception shown by the shape of the returned path."""
    problem = evidence.get("path_problem")
    if problem == "off_grid" and evidence.get("state"):
        return name("float_drift", f"The path visits {fmt_state(evidence['state'])}, which is "
                    "not exactly on the grid.") if evidence.get("near_grid") else None
    return None
