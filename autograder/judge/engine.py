"""Grade one submission: send each group's cases to the probe, judge the
observations, assemble the result.

Each group (one stub, or integration) is a separate run in fresh processes:
the stub under test comes from the student, the other stubs are the kit's
canonical versions, and no process holds a canonical twin of its stub.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from functools import cache

from autograder.assignment import (
    CALL_STUBS,
    FILENAME,
    GIVEN_ATTRIBUTES,
    GROUPS,
    STUBS,
    resource_path,
)
from autograder.limits import Limits
from autograder.sandbox.runner import RunOutcome, run_request

from . import validate
from .checks.common import raised_text
from .evidence import declare
from .gates import CALL_GROUPS, constant_answer
from .misconceptions import STUB_OF, Named, describe
from .misconceptions import name as name_misconception
from .result import SubmissionResult, TestResult
from .rubric import Test, cases_of
from .rubric_file import tests_in_force
from .snippets import rerun_snippet
from .verdict import Verdict, failed

Runner = Callable[[bytes, dict, Limits], RunOutcome]
CANONICAL = CALL_STUBS
# The stubs taken from the student in each group's run: its own, or all four.
STUDENT_STUBS = {**{stub: (stub,) for stub in STUBS}, "integration": STUBS}
# grader_error is written here (_kit_failure), missing by the checks (checks/common.py).
EVIDENCE_READ = declare(__name__, {"grader_error", "missing"})
# Status of a whole submission, most serious first.
STATUS_ORDER = ("grader_error", "syntax_error", "import_error", "missing_class", "crashed",
                "timeout", "missing_method", "ok")


def canonical_sources(exclude: tuple[str, ...]) -> dict[str, str]:
    """The kit's versions of the stubs not taken from the student."""
    return {name: _canonical_source(name) for name in CANONICAL if name not in exclude}


@cache
def _canonical_source(name: str) -> str:
    return resource_path("canonical", f"{name}.py").read_text()


def grade_source(student: str, source: bytes, limits: Limits | None = None,
                 tests: tuple[Test, ...] | None = None,
                 runner: Runner = run_request, seed: int | None = None) -> SubmissionResult:
    """Grade the bytes of a ``P1_astar.py``; never raises for what the file does.

    ``runner(source, request, limits) -> RunOutcome`` runs the probe: a fresh
    interpreter per run by default, or a warm server pool's ``run``. ``seed``
    places the hidden worlds (``judge/placement.py``); None keeps them where
    the rubric defines them.
    """
    limits = limits or Limits()
    tests = tests_in_force(seed) if tests is None else tests
    outcomes: dict[str, RunOutcome] = {}
    for group in GROUPS:
        cases = cases_of(tests, group)
        if not cases:
            continue
        request = {"student_stubs": list(STUDENT_STUBS[group]),
                   "canonical": canonical_sources(STUDENT_STUBS[group]),
                   "cases": [case.request() for case in cases]}
        outcome = runner(source, request, limits)
        outcomes[group] = outcome
        if outcome.load_error:
            break  # loading fails the same way for every group
    return _assemble(student, tests, outcomes)


def _assemble(student: str, tests, outcomes: dict[str, RunOutcome]) -> SubmissionResult:
    load_error = next((o.load_error for o in outcomes.values() if o.load_error), None)
    gates = {group: constant_answer(group, outcome.observations.values())
             for group, outcome in outcomes.items() if group in CALL_GROUPS}
    notes = constructor_notes(outcomes)
    last_of_group = {test.stub: test.name for test in tests}
    results = []
    for test in tests:
        outcome = outcomes.get(test.stub)
        results.append(_judge(test, outcome, load_error, gates.get(test.stub)))
        if outcome is not None and last_of_group[test.stub] == test.name:
            outcome.release()  # the group is judged: its observations are not kept
    if not load_error:  # nothing ran: no candidate to settle
        _settle_integration_candidates(results, gates)
    for result in results:  # the paragraph of the misconception as finally named
        if result.misconception:
            result.output += "\n\n" + describe(result.misconception)
    if not load_error:  # nothing ran: there is no stub to point at, no case to rerun
        _point_integration_at_stubs(results)
        _add_rerun_snippets(tests, results)
    status, message = _status(load_error, outcomes, results)
    return SubmissionResult(student, status, message, results, notes, _layers(outcomes))


def _layers(outcomes: dict[str, RunOutcome]) -> list[str] | None:
    """The sandbox layers every probe of the grading had."""
    reported = [set(o.layers) for o in outcomes.values() if o.layers is not None]
    return sorted(set.intersection(*reported)) if reported else None


def _settle_integration_candidates(results: list[TestResult], gates: dict) -> None:
    """Narrow an integration test's two candidate causes with the stubs' own tests.

    Integration runs all four of the student's stubs, so its evidence may fit
    two causes in two stubs; the stub tests, run one stub at a time, tell
    which stub is wrong. A candidate whose stub passes all its tests is
    dropped; a stub whose answers are a constant shows no rule, so nothing is
    named for it.
    """
    failing = {r.stub for r in results if r.score < r.max_score}
    for result in results:
        named = result.misconception
        if result.stub != "integration" or not named or not named.candidates:
            continue
        stubs = {c: STUB_OF[c] for c in named.candidates}
        if any(gates.get(stub) for stub in stubs.values()):
            kept = []
        else:
            kept = [c for c, stub in stubs.items() if stub in failing]
        result.misconception = (name_misconception(kept[0], named.evidence)
                                if len(kept) == 1 else named if len(kept) == 2 else None)


def _add_rerun_snippets(tests, results: list[TestResult]) -> None:
    """End each failed test's message with the code that reruns its first case."""
    for test, result in zip(tests, results, strict=True):
        snippet = rerun_snippet(test.cases[0]) if test.cases else ""
        if result.score < result.max_score and snippet:
            result.output += "\n\n" + snippet


def _point_integration_at_stubs(results: list[TestResult]) -> None:
    """Tell a failed integration test which of the student's stubs fail their own tests.

    Integration runs the four stubs together, so a stub that is wrong alone
    is the first suspect; the sentence is added only when one is.
    """
    failing = Counter(r.stub for r in results
                      if r.stub in CALL_GROUPS and r.score < r.max_score)
    if not failing:
        return
    listed = ", ".join(f"`{stub}` ({count} failing)" for stub, count in failing.items())
    for result in results:
        if result.stub == "integration" and result.score < result.max_score:
            result.output += (f"\n\nIntegration runs all four of your stubs together, and "
                              f"some fail their own tests: {listed}. Fix those first.")


def constructor_notes(outcomes: dict[str, RunOutcome]) -> list[str]:
    """What the student's constructor did that the student should know, as sentences."""
    raised, changed = None, set()
    for outcome in outcomes.values():
        for observation in outcome.observations.values():
            report = observation.get("constructor") if isinstance(observation, dict) else None
            if not isinstance(report, dict):
                continue
            raised = raised or (report.get("raised") if isinstance(report.get("raised"), dict)
                                else None)
            if isinstance(report.get("changed"), list):
                changed.update(n for n in report["changed"] if n in GIVEN_ATTRIBUTES)
    notes = []
    if raised:
        notes.append(f"Your constructor raised {raised_text(raised)}. The grader ran the "
                     "handout's constructor before and after it, so the handout's attributes "
                     "are set; attributes of your own assigned after that point are missing.")
    if changed:
        notes.append(f"Your constructor sets {', '.join(f'`{n}`' for n in sorted(changed))} "
                     "differently from the handout's constructor; the grader keeps the "
                     "handout's values of these, so code that relies on yours may behave "
                     "differently here than on your machine.")
    return notes


def _judge(test: Test, outcome: RunOutcome | None, load_error: dict | None,
           gate: Verdict | None = None) -> TestResult:
    if load_error:
        verdict = failed(f"Not graded: {load_error_message(load_error)}")
    else:
        verdict = _gated(_verdict(test, outcome), gate)
    score = round(test.points * max(0.0, min(1.0, verdict.fraction)), 4)
    # The misconception's paragraph is added by _assemble, once it is settled.
    return TestResult(test.name, test.stub, score, test.points, verdict.message, test.hidden,
                      verdict.evidence, verdict.misconception)


def _verdict(test: Test, outcome: RunOutcome) -> Verdict:
    for case in test.cases:
        failure = outcome.failures.get(case.id)
        if failure:
            verdict = failed(_failure_message(failure, case.budget),
                             case_failure=failure["kind"])
            return verdict.naming(_endless_on_failure(case, failure, outcome))
    observations = [outcome.observations.get(case.id) for case in test.cases]
    if any(not isinstance(o, dict) for o in observations):
        return failed("The probe sent no usable observation for this test.")
    broken = next((o["probe_error"] for o in observations if "probe_error" in o), None)
    if isinstance(broken, dict):
        return _kit_failure(f"in the probe, {str(broken.get('type'))[:80]}: "
                            f"{str(broken.get('message'))[:200]}")
    invalid = validate.problem(observations, test.cases)
    if invalid:
        return failed(invalid, invalid_observation=True)
    try:
        return test.check(observations)
    except MemoryError:
        raise  # the judge's budget, not a bug of the check
    except Exception as error:  # noqa: BLE001 - validated observations: the kit's own bug
        return _kit_failure(f"{type(error).__name__}: {str(error)[:200]}")


def _kit_failure(error: str) -> Verdict:
    return failed("The grader itself failed on this test (a fault in the grading kit, not in "
                  "your code); it scores 0 until your instructor regrades it.",
                  grader_error=error)


def _gated(verdict: Verdict, gate: Verdict | None) -> Verdict:
    """The test's verdict, unless its stub failed a gate (see gates.py)."""
    if gate is None or verdict.evidence.get("grader_error"):
        return verdict
    if verdict.fraction > 0:
        return Verdict(0.0, gate.message, dict(gate.evidence))
    # A constant shows no rule at all, so no misconception about a rule is named.
    return Verdict(0.0, f"{verdict.message}\n\n{gate.message}", {**verdict.evidence,
                                                                  **gate.evidence})


def _endless_on_failure(case, failure: dict, outcome: RunOutcome) -> Named | None:
    """Name the endless loop when only the unreachable worlds ran out of time."""
    if failure["kind"] != "timeout" or case.facts.get("reachable", True):
        return None
    finished = [o for o in outcome.observations.values() if o.get("returned") is True]
    if not finished:
        return None  # every solve misbehaves: the evidence does not single out failure
    return name_misconception("unreachable_loop", "Your solve() ran past its budget on a world "
                              "whose goal cannot be reached, while it finished where a path "
                              "exists.")


def _failure_message(failure: dict, budget: float) -> str:
    kind = failure["kind"]
    if kind == "timeout":
        return (f"The case did not finish within its {budget:g} s budget and was stopped "
                "(an endless loop? when the open set is empty, solve() must return False).")
    if kind == "crashed":
        return f"The process running the case ended early: {failure['detail']}."
    return f"Not run: {failure['detail']}."


def load_error_message(load_error: dict) -> str:
    """One sentence on why the submission could not be loaded."""
    kind, error = load_error.get("kind"), load_error.get("error") or {}
    detail = f"{error.get('type')}: {error.get('message')}"
    return {
        "syntax_error": f"{FILENAME} has a syntax error ({detail}).",
        "import_error": f"importing {FILENAME} raised {raised_text(error)}.",
        "missing_class": f"{error.get('message')}.",
        "crashed": f"the process importing the submission ended early "
                   f"({error.get('message')}).",
        "timeout": f"importing {FILENAME} did not finish in time (code at module level "
                   "that never ends?).",
    }.get(kind, f"the submission could not be loaded ({detail}).")


def _status(load_error, outcomes, results) -> tuple[str, str]:
    if load_error:
        return load_error.get("kind", "import_error"), load_error_message(load_error)
    broken = [(r.name, r.evidence["grader_error"]) for r in results
              if r.evidence.get("grader_error")]
    if broken:
        return "grader_error", ("graded, but the grader failed on "
                                + "; ".join(f"{name} ({error})" for name, error in broken)
                                + ": those tests scored 0 and need a regrade")
    seen = {"ok"}
    for outcome in outcomes.values():
        seen.update(f["kind"] for f in outcome.failures.values() if f["kind"] != "not_run")
        if any(f["kind"] == "not_run" for f in outcome.failures.values()):
            seen.add("timeout")
    if any(r.evidence.get("missing") for r in results):
        seen.add("missing_method")
    status = next(s for s in STATUS_ORDER if s in seen)
    messages = {
        "ok": "graded",
        "crashed": "graded; some cases crashed the process running them",
        "timeout": "graded; some cases ran out of time",
        "missing_method": "graded; the submission lacks some methods",
    }
    return status, messages[status]
