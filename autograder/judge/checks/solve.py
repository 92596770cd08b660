"""solve: traces replayed against A*, the heuristic, optimality, failure.

Graded with the kit's is_free, distance and get_neighbors, so only the
search loop itself is judged. The lesson's toy worlds run through the
student's solve() with their own geometry; the replay accepts any legal A*
run and names the first step that is not.
"""

from __future__ import annotations

from collections import Counter
from functools import lru_cache, partial

from .. import lesson, tables
from ..evidence import declare
from ..misconceptions import name as name_misconception
from ..paths import SLIPS, check_path, decode_path, route_of
from ..problems import Problem, graph_problem, grid4_problem, rect_problem
from ..replay import close, decode_labels, replay
from ..rubric import Case, Test, summary_of
from ..verdict import Verdict, failed, passed
from ..worlds import (
    EFFICIENCY,
    GOAL_IN_OBSTACLE,
    GOAL_OUT_OF_BOUNDS,
    OPTIMAL,
    REPLAY_8,
    START_IS_GOAL,
    WALLED_OFF,
    Worlds,
    shift_of,
)
from .common import fmt_state, not_started, returned_text
from .diagnose_solve import (
    expanded_states,
    from_form,
    from_no_expansions,
    from_path,
    from_reexpansion,
    from_replay,
    from_run,
    from_slip,
    from_step_costs,
)
from .outcome import return_note, solve_blocked

GROUP = "solve"
# What this module reads back from evidence: the state a replay finding is
# about (to mark its table entry), and the exception a blocked run raised.
EVIDENCE_READ = declare(__name__, {"state", "raised"})


@lru_cache(maxsize=128)  # a batch's worlds differ per student: keep a few
def optimal_cost(world) -> float | None:
    """The oracle's optimal cost of a rubric world (computed once per process)."""
    return problem_of(world).oracle.optimal_cost()


@lru_cache(maxsize=128)  # a batch's worlds differ per student: keep a few
def cost_to_go(world) -> dict:
    """h* of every state of a rubric world (computed once per process)."""
    return problem_of(world).oracle.cost_to_go()


@lru_cache(maxsize=128)  # a batch's worlds differ per student: keep a few
def cost_to_arrive(world) -> dict:
    """g* of every state of a rubric world (computed once per process)."""
    return problem_of(world).oracle.cost_to_arrive()


@lru_cache(maxsize=128)  # a batch's worlds differ per student: keep a few
def problem_of(world) -> Problem:
    """The judge's problem for a rubric world (built once per process)."""
    if world is lesson.DIJKSTRA_WORLD:
        return graph_problem(world)
    if world is lesson.ASTAR_WORLD:
        return grid4_problem(world)
    return rect_problem(world)


def solve_case(name: str, world, record: str = "light", group: str = GROUP,
               budget: float = 5.0) -> Case:
    """A case that runs solve() on ``world``."""
    problem = problem_of(world)
    states = len(problem.oracle.states()) if problem.oracle else 16
    reachable = problem.oracle is None or problem.oracle.optimal_cost() is not None
    return Case(f"{group}.{name}.case", group, {
        "kind": "solve", "record": record, "max_expansions": 3 * states + 20,
        **problem.case_fields()}, budget=budget, facts={"reachable": reachable},
        world=world.name)


# -- the lesson's traces ------------------------------------------------------

# Replay findings about one state's labels: its entry is marked in the table.
LABEL_KINDS = ("wrong_g", "wrong_f", "wrong_parent", "missing_label")


def _trace_test(name: str, world, lesson_rows, cost: float, show_h: bool,
                algorithm: str) -> Test:
    case = solve_case(name, world, record="full")
    summary = summary_of(f"solve.{name}")

    def check(observations):
        observation, problem = observations[0], problem_of(world)

        def table(run):
            mine, theirs = tables.student_rows(problem, run, show_h), lesson_rows()
            marked = run.departing if not run.legal else tables.first_difference(mine, theirs)
            state = run.evidence.get("state") if run.kind in LABEL_KINDS else None
            flagged = problem.label(tuple(state)) if state else None
            return marked, tables.render(mine, theirs, marked, show_h, flagged)

        failure, run = replayed(problem, observation, cost,
                                f"Your search departs from {algorithm}", lambda r: table(r)[1])
        if failure:
            return failure
        marked, rendered = table(run)
        same = ("Your run matches the lesson's table row for row." if marked is None else
                f"Your run is a legal {algorithm} run; from row {marked} on it differs from "
                "the lesson's table only by a different legal tie-break.")
        return passed(f"{summary} {same}{return_note(observation)}\n\n{rendered}",
                      replay=run.kind, step=run.step)

    return Test(f"solve.{name}", GROUP, (case,), check)


# -- replay and heuristic on an 8-connected world --------------------------------

def replayed(problem: Problem, observation: dict, cost: float, lead: str,
             table=lambda run: ""):
    """Replay a full-mode run and check its path: (failure or None, the replay).

    ``lead`` opens the message of an illegal run; ``table(run)`` is appended
    to every failure message (the trace tables, or nothing).
    """
    blocked = solve_blocked(observation)
    if blocked and not observation.get("snapshots"):
        return blocked, None
    run = replay(problem, observation)
    evidence = {"replay": run.kind, "step": run.step, **run.evidence}
    if not run.legal:
        verdict = failed(_joined(f"{lead} at step {run.step}: {run.problem}.", table(run)),
                         **evidence)
        return verdict.naming(from_replay(problem, observation, run)), run
    verdict = check_path(problem, observation.get("path"), cost)
    if not verdict.passed:
        return failed(_joined(verdict.message, table(run)), **evidence,
                      **verdict.evidence).naming(from_path(verdict.evidence)), run
    return None, run


def _joined(message: str, table: str) -> str:
    return f"{message}\n\n{table}" if table else message


def _check_replay(world, observations):
    observation = observations[0]
    failure, run = replayed(problem_of(world), observation, optimal_cost(world),
                            "On an 8-connected world with a wall, your search departs from A*")
    if failure:
        return failure
    return passed("Every pop had the lowest f and every label was right after every step."
                  + return_note(observation), replay=run.kind, step=run.step)


def _check_heuristic(world, observations):
    # The labels are judged even when solve() raised or ran out of expansions: a
    # search loop that never ends says nothing against its heuristic.
    observation = observations[0]
    blocked = not_started(observation, "solve()")
    if blocked or not isinstance(observation.get("final"), dict):
        return blocked or solve_blocked(observation) or failed(
            "The probe sent no labels of this run.")
    problem = problem_of(world)
    g = {s: v for s, v in decode_labels(observation["final"].get("g")).items()
         if isinstance(v, float)}
    f = {s: v for s, v in decode_labels(observation["final"].get("f")).items()
         if isinstance(v, float)}
    # The start's f comes from the given constructor, not from the student's loop.
    labelled = [s for s in g if s in f and s != problem.start]
    if len(labelled) < 2:
        return solve_blocked(observation) or failed(
            "No g and f labels were found after solve(): keep `cost_to_arrive` and "
            "`est_cost_through` up to date, the grader reads them.")
    h_star = cost_to_go(world)
    h = {s: f[s] - g[s] for s in labelled}
    for s in labelled:
        true = h_star.get(s, float("inf"))
        if h[s] < 0 and not close(h[s], 0.0):
            return failed(
                f"At {fmt_state(s)} the heuristic read from your labels is h = f - g = "
                f"{f[s]:.4g} - {g[s]:.4g} = {h[s]:.4g} < 0: f must be g + h with h >= 0.",
                negative_h=True, state=list(s), g=g[s], f=f[s]).naming(
                from_form(problem, g, f))
        if h[s] > true and not close(h[s], true):
            verdict = failed(
                f"At {fmt_state(s)} your heuristic is h = f - g = {h[s]:.4g}, but the true "
                f"cost-to-go is only h* = {true:.4g}: the heuristic overestimates, so it is "
                "not admissible (Ch. 4).", inadmissible=True, state=list(s), h=h[s],
                h_star=true, g=g[s], f=f[s])
            return verdict.naming(from_form(problem, g, f) or name_misconception(
                "overestimating_heuristic",
                f"h{fmt_state(s)} = {h[s]:.4g} > h* = {true:.4g}."))
    for s in labelled:
        for n, cost in problem.neighbors(s):
            if n in h and h[s] > cost + h[n] and not close(h[s], cost + h[n]):
                return failed(
                    f"Your heuristic is not consistent: h{fmt_state(s)} = {h[s]:.4g} > "
                    f"cost + h{fmt_state(n)} = {cost:.4g} + {h[n]:.4g} (Ch. 4).",
                    inconsistent=True, state=list(s))
    return passed(f"h = f - g is admissible and consistent on all {len(labelled)} labelled "
                  "states.")


# -- optimal paths, failure, edge cases -------------------------------------------

def _optimal_test(world) -> Test:
    resolution = world.resolution
    case = solve_case(f"optimal_res_{resolution:g}", world)

    def check(observations):
        return judge_optimal(observations[0], world)

    return Test(f"solve.optimal_res_{resolution:g}", GROUP, (case,), check)


def judge_optimal(observation: dict, world, own_distance: bool = False):
    """Returned True with a valid path of optimal cost on a rubric world.

    ``own_distance``: the run used the student's distance (integration), so
    a cost slip may be distance's as well as solve's.
    """
    problem = problem_of(world)
    blocked = solve_blocked(observation)
    if blocked:
        return _blame_neighbors(blocked, observation)
    if observation.get("returned") is not True:
        return failed(f"solve() returned {returned_text(observation)}, but a path from "
                      f"{problem.label(problem.start)} to {problem.label(problem.goal)} exists.",
                      returned=observation.get("returned")).naming(
            from_no_expansions(observation))
    verdict = check_path(problem, observation.get("path"), optimal_cost(world))
    verdict.message += return_note(observation)
    verdict.evidence.update(run_picture_facts(problem, observation, world))
    if not verdict.passed:
        verdict.naming(from_path(verdict.evidence)
                       or from_run(problem, observation, own_distance))
    return verdict


def _blame_neighbors(verdict, observation: dict):
    """Name get_neighbors when its answers broke the contract solve() relies on."""
    kind = observation.get("neighbors_returned")
    if isinstance(kind, str):
        verdict.message += (f"\n\nThe cause is likely `get_neighbors`, not `solve`: during "
                            f"the search it returned a {kind}, where the handout asks for a "
                            "list of tuples (see `get_neighbors.returns_tuples`).")
        verdict.evidence["neighbors_returned"] = kind
    return verdict


def run_picture_facts(problem: Problem, observation: dict, world) -> dict:
    """What a picture of the run needs: the world and where it lay, the path, the expansions."""
    path = decode_path(observation.get("path"))
    expanded = [e["x"] for e in observation.get("expansions", []) if isinstance(e.get("x"), list)]
    return {"world": problem.name, "shift": list(shift_of(world)),
            "path": None if isinstance(path, str) else
            [list(s) for s in path], "expanded": expanded, "expansions": len(expanded)}


def _judge_no_path(observation: dict, what: str):
    blocked = solve_blocked(observation)
    if blocked:
        blocked.message += (" When the open set runs empty, solve() must return False "
                            "(Ch. 6, completeness).")
        if blocked.evidence.get("raised") not in (None, "NotImplementedError",
                                                  "ExpansionLimit"):
            blocked.naming(name_misconception(
                "unreachable_exception", f"Your solve() raised {blocked.evidence['raised']} when "
                "no path existed."))
        return blocked
    if observation.get("returned") is not False:
        return failed(f"{what}, yet solve() returned {returned_text(observation)}.",
                      returned=observation.get("returned"))
    if observation.get("path") is not None:
        return failed(f"{what}; solve() returned {returned_text(observation)} but `path` is "
                      f"not None.")
    return None


# A solve that never finds a path says False everywhere: the failure cases count
# only beside these worlds, where a path exists and must be found.
WITNESSES = (OPTIMAL[1.0], OPTIMAL[0.5])


def _witness_cases(witnesses) -> tuple[Case, ...]:
    return tuple(solve_case(f"optimal_res_{w.resolution:g}", w) for w in witnesses)


def finds_paths(witnesses, observations: list[dict]) -> Verdict | None:
    """A failed verdict unless solve() found a valid path on some witness world."""
    for observation, world in zip(observations, witnesses, strict=True):
        raw = observation.get("path")
        if (observation.get("returned") is True and isinstance(raw, list) and len(raw) > 1
                and check_path(problem_of(world), raw, None).passed):
            return None
    return failed(f"Returning False counts only for a solve() that also finds paths: on the "
                  f"{len(witnesses)} worlds of this test where a path exists, yours found "
                  "none, so this test earns nothing yet.", finds_no_path=True)


def _check_unreachable(witnesses, observations):
    verdict = _judge_no_path(observations[0], "The goal is walled off")
    return verdict or finds_paths(witnesses, observations[1:]) or passed(
        f"Returned {returned_text(observations[0])} with `path` None on a walled-off goal.")


def _check_goal_blocked(witnesses, observations):
    whats = ("The goal lies inside an obstacle", "The goal lies outside the bounds")
    for observation, what in zip(observations, whats, strict=False):
        verdict = _judge_no_path(observation, what)
        if verdict:
            return verdict
    said = " and ".join(sorted({returned_text(o) for o in observations[:2]}))
    return finds_paths(witnesses, observations[2:]) or passed(
        f"Returned {said} for a goal inside an obstacle and one outside the bounds.")


def _check_path_order(witnesses, observations):
    judged = 0
    for observation, world in zip(observations, witnesses, strict=True):
        if solve_blocked(observation) or observation.get("returned") is not True:
            continue
        problem = problem_of(world)
        path = decode_path(observation.get("path"))
        if isinstance(path, str):
            return failed(f"solve() returned True but {path}.")
        route, slip = route_of(problem, path)
        if slip:
            return failed(f"On a world from {problem.label(problem.start)} to "
                          f"{problem.label(problem.goal)} the path {SLIPS[slip]}. `path` must "
                          "be the list of states from x_init to x_goal, both included.",
                          slip=slip).naming(from_slip(slip))
        if not route or route[0] != problem.start or route[-1] != problem.goal:
            return failed(f"On a world from {problem.label(problem.start)} to "
                          f"{problem.label(problem.goal)} the path does not run from x_init "
                          "to x_goal.")
        judged += 1
    if not judged:
        # The same cause as on the witness worlds' own tests, when they show one.
        cause = next((v.misconception for v in map(solve_blocked, observations)
                      if v is not None and v.misconception), None)
        return failed(f"solve() returned no path on the {len(witnesses)} worlds this test "
                      "reads, so the order of a path could not be judged.").naming(cause)
    return passed(f"The path runs from x_init to x_goal on all {judged} worlds.")


def _check_start_is_goal(world, observations):
    observation = observations[0]
    blocked = solve_blocked(observation)
    if blocked:
        return blocked
    problem = problem_of(world)
    start = problem.start
    path = decode_path(observation.get("path"))
    route = path if isinstance(path, str) else route_of(problem, path)[0]
    if observation.get("returned") is not True or route != [start]:
        shown = (f"and {path}" if isinstance(path, str) else
                 "with path [" + ", ".join(map(fmt_state, path)) + "]")
        return failed(f"With x_init == x_goal = {fmt_state(start)}, solve() must return True "
                      f"with path [{fmt_state(start)}]; it returned "
                      f"{returned_text(observation)} {shown}. {_what_it_expanded(observation)}")
    return passed("x_init == x_goal gives [x_init]." + return_note(observation))


def _what_it_expanded(observation: dict) -> str:
    """What the run did with a start that is the goal, in one sentence."""
    expanded = expanded_states(observation)
    if not expanded:
        return "It expanded no state before returning."
    return (f"It expanded {len(expanded)} state{'s' if len(expanded) > 1 else ''}, the first "
            f"{fmt_state(expanded[0])}: the goal test belongs to the popped state, before its "
            "neighbours are generated (Ch. 5).")


def expansions_seen(observation: dict, expanded: list) -> tuple[int, str]:
    """The fewest expansions the run's evidence allows, and the evidence that says so.

    Each is a lower bound of what the search did, whichever way it was
    written: the get_neighbors calls, the states it closed, and one
    expansion per 8 states it labelled (an expansion labels at most 8).
    """
    final = observation.get("final") or {}
    closed = final.get("closed") if isinstance(final.get("closed"), list) else []
    labelled = len(decode_labels(final.get("g")))
    counts = {"get_neighbors calls": len(expanded), "closed states": len(closed),
              "labelled states / 8": -(-max(0, labelled - 1) // 8)}
    best = max(counts, key=counts.get)
    return counts[best], f"{counts[best]} from its {best}"


def _check_efficiency(world, observations):
    observation = observations[0]
    blocked = solve_blocked(observation)
    if blocked:
        return blocked
    problem = problem_of(world)
    optimal = optimal_cost(world)
    reached = decode_labels(observation["final"].get("g")).get(problem.goal)
    # Few expansions are only worth points in a search that found the goal.
    if observation.get("returned") is not True or not isinstance(reached, float) or not close(
            reached, optimal):
        return failed(f"Efficiency counts only for a search that reaches the goal at the "
                      f"optimal cost {optimal:.4g}; this one returned "
                      f"{returned_text(observation)} with g(goal) = "
                      f"{reached if isinstance(reached, float) else 'no label'}.",
                      goal_reached=False).naming(
            from_step_costs(problem, observation.get("final") or {}))
    expanded = [tuple(e["x"]) for e in observation.get("expansions", [])
                if isinstance(e.get("x"), list)]
    repeated = sorted(s for s, count in Counter(expanded).items() if count > 1)
    if repeated:
        return failed(f"{fmt_state(repeated[0])} was expanded more than once "
                      f"({len(repeated)} states in all): a state is expanded at most once "
                      "(Ch. 5).", reexpanded=len(repeated), expansions=len(expanded)).naming(
            from_reexpansion(observation))
    g_star = cost_to_arrive(world)
    bound = sum(1 for v in g_star.values() if v <= optimal or close(v, optimal))
    counted, evidence = expansions_seen(observation, expanded)
    if counted > bound:
        return failed(f"solve() expanded at least {counted} states ({evidence}); Dijkstra "
                      f"expands at most {bound} here (the states no farther than the optimal "
                      f"cost {optimal:.4g}). A* with an admissible heuristic never needs more.",
                      expansions=counted, bound=bound)
    return passed(f"{counted} expansions (Dijkstra's bound: {bound}), none repeated.",
                  expansions=len(expanded), bound=bound)


def tests(w: Worlds) -> tuple[Test, ...]:
    """The tests of solve, with the worlds where ``w`` puts them (the lesson's stay put)."""
    witnesses = tuple(w[world] for world in WITNESSES)
    replay_world, heuristic_world = w[REPLAY_8], w[OPTIMAL[1.0]]
    return (
        _trace_test("trace_dijkstra_5node", lesson.DIJKSTRA_WORLD, tables.dijkstra_lesson_rows,
                    lesson.DIJKSTRA_COST, show_h=False,
                    algorithm="Dijkstra's algorithm (A* with h = 0)"),
        _trace_test("trace_astar_4x4", lesson.ASTAR_WORLD, tables.astar_lesson_rows,
                    lesson.ASTAR_COST, show_h=True, algorithm="A*"),
        Test("solve.replay_8connected", GROUP,
             (solve_case("replay_8connected", replay_world, record="full"),),
             partial(_check_replay, replay_world)),
        Test("solve.heuristic_admissible", GROUP,
             (solve_case("optimal_res_1", heuristic_world),),
             partial(_check_heuristic, heuristic_world)),
        *(_optimal_test(w[OPTIMAL[res]]) for res in (1.0, 0.5, 0.25, 0.125)),
        Test("solve.path_order", GROUP, _witness_cases(witnesses),
             partial(_check_path_order, witnesses)),
        Test("solve.unreachable_goal", GROUP,
             (solve_case("walled_off", w[WALLED_OFF]), *_witness_cases(witnesses)),
             partial(_check_unreachable, witnesses)),
        Test("solve.goal_blocked", GROUP,
             (solve_case("goal_in_obstacle", w[GOAL_IN_OBSTACLE]),
              solve_case("goal_out_of_bounds", w[GOAL_OUT_OF_BOUNDS]),
              *_witness_cases(witnesses)),
             partial(_check_goal_blocked, witnesses)),
        Test("solve.start_is_goal", GROUP, (solve_case("start_is_goal", w[START_IS_GOAL]),),
             partial(_check_start_is_goal, w[START_IS_GOAL])),
        Test("solve.efficiency", GROUP, (solve_case("optimal_res_0.25", w[EFFICIENCY]),),
             partial(_check_efficiency, w[EFFICIENCY])),
    )
