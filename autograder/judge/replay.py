"""Replay a recorded solve and check it was a legal A* run.

The probe records, at every expansion, the labels the search held just
before it (and the final labels after solve returned). The judge replays the
label-correcting loop of the lesson over the *student's* sequence of
expansions with its own costs and heuristic, and checks after every step:

- every g label is the cheapest route through the states expanded so far,
  every parent is a state that achieves it, and every f is g + h;
- every expansion popped a state with the lowest f among the open states
  (any tie-break is legal) and never a state already closed;
- the search stopped when the goal had the lowest f (goal test on pop), or
  gave up only when nothing was left open.

So any legal A* run passes, whatever its tie-break or data structure, and the
first step where a run leaves A* is named.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .checks.common import raised_text, returned_text
from .problems import Problem, State

EPS = 1e-9


def close(a: float, b: float) -> bool:
    """True if two costs agree up to rounding."""
    return abs(a - b) <= EPS * max(1.0, abs(a), abs(b))


def decode_labels(raw) -> dict[State, object]:
    """Return a ``[[state, value], ...]`` list as a dict; skip non-finite values."""
    labels = {}
    if not isinstance(raw, list):
        return labels
    for item in raw:
        if not (isinstance(item, list) and len(item) == 2 and _is_state(item[0])):
            continue
        value = item[1]
        if isinstance(value, dict):  # unencodable or infinite: no label
            continue
        if isinstance(value, list):
            value = tuple(value) if _is_state(value) else None
        labels[tuple(item[0])] = value
    return labels


def decode_states(raw) -> list[State]:
    """Return a list of encoded states as tuples (skipping malformed items)."""
    if not isinstance(raw, list):
        return []
    return [tuple(s) for s in raw if _is_state(s)]


def _is_state(value) -> bool:
    return isinstance(value, list) and len(value) == 2 and all(
        isinstance(c, float) and not isinstance(c, bool) for c in value)


@dataclass
class Row:
    """One row of the student's table: the search after one expansion."""

    step: int
    popped: State | None
    g: dict[State, float]
    frontier: dict[State, tuple[float, float]]  # state -> (g, f)


@dataclass
class Replay:
    """The verdict of a replay.

    Attributes
    ----------
    problem : str or None
        The first departure from A*, as a sentence; None for a legal run.
    kind : str or None
        Its kind: ``wrong_g``, ``wrong_f``, ``wrong_parent``,
        ``missing_label``, ``illegal_pop``, ``reexpanded``,
        ``expanded_unreached``, ``stopped_early``, ``gave_up``,
        ``raised``, ``no_observation``.
    step : int or None
        The step (number of expansions done) where it was seen.
    rows : list of Row
        The student's run as a table, up to and including the departing row.
    departing : int or None
        The index in ``rows`` of the row where the run left A* (None: legal,
        or no row shows it).
    evidence : dict
        Facts for the diagnosis (labels seen, the better state, ...).
    """

    problem: str | None = None
    kind: str | None = None
    step: int | None = None
    rows: list[Row] = field(default_factory=list)
    evidence: dict = field(default_factory=dict)
    departing: int | None = None

    def show_departure(self, row: Row) -> Replay:
        """Append the row where the run left A*, so the table shows it."""
        self.rows.append(row)
        self.departing = len(self.rows) - 1
        return self

    @property
    def legal(self) -> bool:
        return self.problem is None


class _Search:
    """The judge's own label-correcting bookkeeping, driven by the student's pops."""

    def __init__(self, problem: Problem):
        self.p = problem
        self.g: dict[State, float] = {problem.start: 0.0}
        self.parents: dict[State, set[State]] = {problem.start: set()}
        self.closed: set[State] = set()
        self.fifo_pops = 0  # pops of the earliest-discovered open state (BFS's rule)

    def open_states(self) -> list[State]:
        return [s for s in self.g if s not in self.closed]

    def f(self, s: State) -> float:
        return self.g[s] + self.p.h(s)

    def best_open(self) -> State | None:
        candidates = self.open_states()
        return min(candidates, key=self.f) if candidates else None

    def expand(self, x: State) -> None:
        self.closed.add(x)
        for s, cost in self.p.neighbors(x):
            if s in self.closed:
                continue
            candidate = self.g[x] + cost
            if s not in self.g or (candidate < self.g[s] and not close(candidate, self.g[s])):
                self.g[s] = candidate
                self.parents[s] = {x}
            elif close(candidate, self.g[s]):
                self.parents[s].add(x)


def replay(problem: Problem, observation: dict) -> Replay:
    """Replay a full-mode solve observation; return the first problem found."""
    result = Replay()
    if "snapshots" not in observation:
        return _fail(result, "no_observation", None, "the run sent no trace of its search")
    search = _Search(problem)
    expansions = [tuple(e["x"]) if _is_state(e.get("x")) else None
                  for e in observation.get("expansions", [])]
    snapshots = list(observation["snapshots"]) + [observation.get("final", {})]
    show = problem.label
    for step, x in enumerate(expansions):
        row = _row(step, expansions[step - 1] if step else None, snapshots[step],
                   expansions[:step])
        if not _labels_agree(result, search, snapshots[step], step, show):
            return result.show_departure(row)
        result.rows.append(row)
        if x is None:
            return _fail(result, "expanded_unreached", step, "get_neighbors was called on "
                         "something that is not a state")
        if not _pop_legal(result, search, x, step, show, snapshots[step]):
            return result.show_departure(_row(step + 1, x, snapshots[step + 1],
                                              expansions[:step + 1]))
        search.expand(x)
    final_step = len(expansions)
    final_row = _row(final_step, expansions[-1] if expansions else None, snapshots[-1],
                     expansions)
    if _returned_mid_expansion(search, observation, expansions):
        result.show_departure(final_row)
        return _fail(result, "stopped_early", final_step,
                     f"solve() returned {returned_text(observation)} while it was still "
                     "generating the neighbours of "
                     f"{show(expansions[-1])}: the goal {show(problem.goal)} was among them, "
                     "but it must be tested when popped, not when generated",
                     mid_expansion=list(expansions[-1]))
    if not _labels_agree(result, search, snapshots[-1], final_step, show):
        return result.show_departure(final_row)
    result.rows.append(final_row)
    if observation.get("raised"):
        error = observation["raised"]
        return _fail(result, "raised", final_step,
                     f"solve() raised {raised_text(error)}")
    return _check_stop(result, search, observation, final_step, show)


def _labels_agree(result: Replay, search: _Search, snap: dict, step: int, show) -> bool:
    """Compare the student's labels after ``step`` expansions with the judge's."""
    g = decode_labels(snap.get("g"))
    f = decode_labels(snap.get("f"))
    parent = decode_labels(snap.get("parent"))
    when = "at the start" if step == 0 else f"after expansion {step}"
    for s, true_g in search.g.items():
        name = show(s)
        if s not in g:
            _fail(result, "missing_label", step,
                  f"{when}, {name} has been reached (g = {true_g:g}) but cost_to_arrive has no "
                  "label for it", state=list(s))
            return False
        if not isinstance(g[s], float) or not close(g[s], true_g):
            via = ", ".join(sorted(show(p) or "?" for p in search.parents[s])) or "the start"
            _fail(result, "wrong_g", step,
                  f"{when}, g({name}) = {_num(g[s])}, but the cheapest route found so far gives "
                  f"{true_g:g} (via {via})", state=list(s), seen=_plain(g[s]), expected=true_g,
                  closed=s in search.closed)
            return False
        true_f = true_g + search.p.h(s)
        if s not in f or not isinstance(f[s], float) or not close(f[s], true_f):
            _fail(result, "wrong_f", step,
                  f"{when}, f({name}) = {_num(f.get(s))}, but g + h = {true_g:g} + "
                  f"{search.p.h(s):g} = {true_f:g}", state=list(s), seen=_plain(f.get(s)),
                  expected=true_f, g=true_g, h=search.p.h(s))
            return False
        if s != search.p.start and parent.get(s) not in search.parents[s]:
            allowed = " or ".join(sorted(show(p) or "?" for p in search.parents[s]))
            _fail(result, "wrong_parent", step,
                  f"{when}, came_from[{name}] = {_state_name(parent.get(s), show)}, but its "
                  f"label g = {true_g:g} comes from {allowed}", state=list(s))
            return False
    return True


def _returned_mid_expansion(search: _Search, observation: dict, expansions: list) -> bool:
    """solve() returned True before labelling the last expansion's neighbours,
    and the goal was one of them: it stopped on generating the goal."""
    if observation.get("returned") is not True or not expansions or expansions[-1] is None:
        return False
    last = expansions[-1]
    neighbours = [s for s, _ in search.p.neighbors(last)]
    if search.p.goal not in neighbours:
        return False
    final_g = decode_labels((observation.get("final") or {}).get("g"))
    return any(s not in final_g for s in neighbours if s not in search.closed)


def _pop_legal(result: Replay, search: _Search, x: State, step: int, show,
               snap: dict) -> bool:
    name = show(x) or repr(x)
    if x in search.closed:
        _fail(result, "reexpanded", step + 1,
              f"expansion {step + 1} expands {name} again, but it was already closed",
              state=list(x))
        return False
    if x not in search.g:
        _fail(result, "expanded_unreached", step + 1,
              f"expansion {step + 1} expands {name}, which no expanded state has reached",
              state=list(x))
        return False
    best = search.best_open()
    # BFS pops the open state labelled first, in the student's own insertion order.
    oldest = next((s for s in decode_labels(snap.get("g")) if s not in search.closed), None)
    search.fifo_pops += x == oldest
    if not close(search.f(x), search.f(best)) and search.f(x) > search.f(best):
        _fail(result, "illegal_pop", step + 1,
              f"expansion {step + 1} pops {name} with f = {search.f(x):g}, but "
              f"{show(best)} was open with the lower f = {search.f(best):g}",
              state=list(x), better=list(best), f_popped=search.f(x), f_better=search.f(best),
              all_fifo=search.fifo_pops == step + 1)
        return False
    return True


def _check_stop(result: Replay, search: _Search, observation: dict, step: int, show) -> Replay:
    returned = observation.get("returned")
    goal = search.p.goal
    best = search.best_open()
    if returned is True:
        if goal not in search.g or goal in search.closed:
            return _fail(result, "stopped_early", step,
                         f"solve() returned {returned_text(observation)} but the goal "
                         f"{search.p.goal_name} was never "
                         "reached by an expansion")
        if not close(search.f(goal), search.f(best)) and search.f(goal) > search.f(best):
            return _fail(result, "stopped_early", step,
                         f"solve() returned when the goal had f = {search.f(goal):g} while "
                         f"{show(best)} was open with f = {search.f(best):g}: the goal must "
                         "be tested when it is popped, not when it is generated",
                         better=list(best))
        return result
    if best is not None:
        return _fail(result, "gave_up", step,
                     f"solve() returned {returned_text(observation)} while {show(best)} was "
                     "still open")
    return result


def _row(step: int, popped, snap: dict, expanded: list) -> Row:
    g = {s: v for s, v in decode_labels(snap.get("g")).items() if isinstance(v, float)}
    f = decode_labels(snap.get("f"))
    done = set(expanded)
    frontier = {s: (v, f.get(s)) for s, v in g.items() if s not in done}
    return Row(step=step, popped=popped, g=g, frontier=frontier)


def _fail(result: Replay, kind: str, step, problem: str, **evidence) -> Replay:
    result.problem, result.kind, result.step = problem, kind, step
    if result.rows:  # the last row so far, unless the caller appends the departing one
        result.departing = len(result.rows) - 1
    result.evidence.update(evidence)
    return result


def _num(value) -> str:
    return f"{value:g}" if isinstance(value, float) else "no label"


def _plain(value):
    return value if isinstance(value, float) else None


def _state_name(value, show) -> str:
    if value is None:
        return "nothing"
    return show(value) or repr(value)
