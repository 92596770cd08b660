"""The grader on the sample-submission corpus: exact points, named misconceptions.

Every variant of tests/corpus is graded once, through the real sandbox (warm
probe servers, one forked child per run), and must lose exactly the tests
its entry predicts, name exactly the misconception it declares (or none),
and the correct variants must get full marks with nothing named.
"""

from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from corpus.materialize import source_of
from corpus.variants import RUBRIC, VARIANTS

from autograder.grade.records import record_of
from autograder.grade.submission import Submission
from autograder.judge.checks.common import fmt_state, fmt_value, returned_text
from autograder.judge.checks.solve import optimal_cost, problem_of
from autograder.judge.engine import _kit_failure, grade_source
from autograder.judge.evidence import READERS, unwritten
from autograder.judge.misconceptions import CATALOGUE, candidates
from autograder.judge.paths import check_path
from autograder.judge.rubric import all_tests
from autograder.judge.worlds import OPTIMAL
from autograder.rubric.page import bug_costs
from autograder.sandbox.pool import ServerPool

RUBRIC_PAGE = Path(__file__).resolve().parents[1] / "docs" / "rubric.md"
BROKEN_STATUS = {
    "syntax_error": "syntax_error", "missing_module": "import_error",
    "no_astar_class": "missing_class", "no_solve": "missing_method", "sys_exit": "crashed",
    "import_loop": "timeout", "skeleton": "ok",
}


@pytest.fixture(scope="module")
def graded_and_returned():
    """Every variant's SubmissionResult, and every value its stubs returned.

    The returned values are read from the observations as the probe sent
    them, before the judge sees them.
    """
    returned = {name: set() for name in VARIANTS}
    with ServerPool(2) as pool, ThreadPoolExecutor(2) as threads:
        def grade(name):
            def run(source, request, limits):
                outcome = pool.run(source, request, limits)
                for observation in outcome.observations.values():
                    returned[name] |= returned_values(observation)
                return outcome

            return name, grade_source(name, source_of(name).encode(), runner=run)

        return dict(threads.map(grade, VARIANTS)), returned


@pytest.fixture(scope="module")
def graded(graded_and_returned):
    return graded_and_returned[0]


def returned_values(observation: dict) -> set[str]:
    """Each value an observation holds as returned, written as feedback quotes it."""
    values = set()
    for result in observation.get("results", []):
        value = result.get("value")
        items = value if isinstance(value, list) else [value]
        values |= {fmt_value(v) if not isinstance(v, list) else fmt_state(v) for v in items}
        values.add(fmt_value(value))
    if "returned" in observation:
        values.add(returned_text(observation))
    return values


# "returned X" with X a bool, None, a number, a state or "a <type> (taken as ...)".
QUOTED = re.compile(r"returned (True|False|None|a \w+ \(taken as (?:True|False)\)"
                    r"|-?\d[\d.e+-]*|\([^()]*\))")


def test_every_value_quoted_as_returned_was_returned(graded_and_returned):
    results, returned = graded_and_returned
    for name, result in results.items():
        for test in result.tests:
            for quoted in QUOTED.findall(test.output):
                assert _among(quoted, returned[name]), (name, test.name, quoted)


def _among(quoted: str, values: set[str]) -> bool:
    """True if ``quoted`` is one of ``values`` (numbers and states compared as numbers)."""
    return quoted in values or any(_same_numbers(quoted, v) for v in values)


def _same_numbers(a: str, b: str) -> bool:
    numbers_a, numbers_b = _numbers(a), _numbers(b)
    return bool(numbers_a) and len(numbers_a) == len(numbers_b) and all(
        abs(x - y) <= 1e-4 * max(1.0, abs(x)) for x, y in zip(numbers_a, numbers_b, strict=False))


def _numbers(text: str) -> list[float]:
    """The numbers of a number or a state written ``(x, y)``; [] for anything else."""
    if not re.fullmatch(r"\(?-?[\d.e+-]+(, -?[\d.e+-]+)?\)?", text):
        return []
    try:
        return [float(part) for part in text.strip("()").split(", ")]
    except ValueError:
        return []


# A sentence that starts in lower case after a full stop (a code span may start one).
LOWER_AFTER_STOP = re.compile(r"[a-z0-9)]\. +([a-z]\w*)")


def test_every_sentence_of_feedback_starts_with_a_capital(graded):
    for name, result in graded.items():
        for test in result.tests:
            prose = re.sub(r"```.*?```|`[^`]*`", "Code", test.output, flags=re.S)
            assert not LOWER_AFTER_STOP.findall(prose), (name, test.name, prose)


def failed_tests(result) -> set[str]:
    return {t.name for t in result.tests if t.score < t.max_score}


def named(result) -> list[list[str]]:
    """The candidates of each misconception named (two when the evidence cannot tell)."""
    return [candidates(t.misconception) for t in result.tests if t.misconception]


def test_the_corpus_rubric_is_the_judges():
    assert RUBRIC == {t.name: t.points for t in all_tests()}


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_variant_loses_exactly_its_predicted_tests(graded, name):
    result = graded[name]
    variant = VARIANTS[name]
    assert failed_tests(result) == set(variant.fails), result.status
    assert result.total == sum(RUBRIC.values()) - sum(RUBRIC[t] for t in variant.fails)


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_variant_names_its_misconception_and_no_other(graded, name):
    variant = VARIANTS[name]
    names = named(graded[name])
    if variant.misconception is None:
        assert names == []
    else:
        # Every record names it, alone or beside the one cause it cannot be told from.
        assert names and all(variant.misconception in c for c in names), names
        assert variant.misconception in CATALOGUE


@pytest.mark.parametrize("name", sorted(BROKEN_STATUS))
def test_broken_submissions_get_their_status(graded, name):
    assert graded[name].status == BROKEN_STATUS[name]
    assert graded[name].message


def test_correct_variants_get_full_marks_and_status_ok(graded):
    for name, variant in VARIANTS.items():
        if variant.kind == "correct":
            assert graded[name].total == 100, name
            assert graded[name].status == "ok", name


def test_every_rubric_test_fails_on_a_variant_with_a_real_bug(graded):
    bugs = [n for n, v in VARIANTS.items() if v.kind == "bug"]
    for test in all_tests():
        assert any(test.name in failed_tests(graded[n]) for n in bugs), test.name


def test_every_bug_variant_loses_points(graded):
    for name, variant in VARIANTS.items():
        if variant.kind == "bug":
            assert graded[name].total < 100, name


def test_a_failed_test_says_what_was_expected(graded):
    # Messages are the student's feedback: never a bare "wrong answer".
    for name in ("diagonal_cost_one", "bfs_order", "four_connected", "unreachable_loop"):
        for test in graded[name].tests:
            if test.score < test.max_score:
                assert len(test.output) > 60, (name, test.name, test.output)


def evidence_no_sample_writes() -> list[dict]:
    """Evidence of two verdicts no sample can give, from the kit's own writers.

    No sample may make the kit fail; and every world a solve runs on has a
    dyadic resolution and start, so no sample's path drifts a rounding error
    off the grid (``test_diagnosis`` drifts one by hand, as here).
    """
    world = OPTIMAL[0.125]
    path = problem_of(world).oracle.optimal_path()
    x, y = path[3]
    drifted = [*path[:3], (x + 1e-12, y), *path[4:]]
    return [_kit_failure("a fault of the kit").evidence,
            check_path(problem_of(world), [list(s) for s in drifted], optimal_cost(world)).evidence]


def test_every_evidence_key_a_reader_declares_is_written_on_some_variant(graded):
    # The readers of a test's evidence, imported so that their declarations are in READERS.
    import autograder.feedback.report
    import autograder.grade.similarity
    import autograder.judge.checks.diagnose_solve
    import autograder.judge.engine  # noqa: F401

    evidences = [test.evidence for result in graded.values() for test in result.tests]
    assert unwritten(READERS, evidences + evidence_no_sample_writes()) == {}


def test_the_rubric_page_shows_what_a_fresh_grading_of_the_corpus_costs(graded):
    # docs/rubric.md's cost table was generated from a grading of the corpus;
    # it must be what grading it now gives, row for row.
    records = [record_of(Submission(name, None, name), None, graded[name], 0.0)
               for name in sorted(graded)]
    assert bug_costs(records) in RUBRIC_PAGE.read_text()


def test_a_search_that_is_not_astar_costs_more_than_a_slip_in_the_path(graded):
    def lost(name):
        return 100 - graded[name].total

    slips = max(lost(n) for n in ("path_reversed", "start_missing"))
    assert slips == 3
    assert min(lost(n) for n in ("bfs_order", "dijkstra", "greedy",
                                 "weighted_heuristic")) == 8 > slips


# One seed of per-submission worlds (judge/placement.py) on every run, beside
# the fixed worlds of the tests above; benchmarks/seed_invariance.py measures
# the same under 20 seeds.
SEEDS = (2**33 + 5,)


@pytest.fixture(scope="module")
def graded_seeded():
    """Every variant's SubmissionResult under each of SEEDS."""
    with ServerPool(2) as pool, ThreadPoolExecutor(2) as threads:
        def grade(job):
            seed, name = job
            return job, grade_source(name, source_of(name).encode(), runner=pool.run,
                                     seed=seed)

        return dict(threads.map(grade, [(s, n) for s in SEEDS for n in sorted(VARIANTS)]))


@pytest.mark.parametrize("seed", SEEDS)
def test_every_variant_loses_the_same_tests_wherever_its_worlds_lie(graded_seeded, seed):
    differ = {name: sorted(failed_tests(graded_seeded[seed, name]) ^ variant.fails)
              for name, variant in VARIANTS.items()
              if failed_tests(graded_seeded[seed, name]) != variant.fails}
    assert differ == {}
    for name, variant in VARIANTS.items():
        if variant.kind == "correct":
            assert graded_seeded[seed, name].total == 100, name


# -- the public checks and the grader agree ---------------------------------------

# What each public check (assignment/test_public.py) checks, as rubric tests: when
# a public check fails, the grader must fail at least one of these for the same
# file (the public checks never reject what the grader accepts).
PUBLIC_TO_RUBRIC = {
    "test_distance_is_euclidean": {"distance.fixed_pairs"},
    "test_is_free_tells_open_space_from_an_obstacle": {"is_free.inside",
                                                       "is_free.obstacle_interior"},
    # The public check runs the student's is_free too; the grader grades
    # get_neighbors with the kit's, and a wrong is_free costs is_free's tests.
    "test_get_neighbors_in_open_space_are_the_8_surrounding_states": {
        "get_neighbors.open_space", "get_neighbors.returns_tuples",
        "get_neighbors.no_self_no_duplicates", *(n for n in RUBRIC if n.startswith("is_free."))},
    "test_solve_finds_an_optimal_path_in_the_simple_environment": {
        "integration.hw2_simple", "solve.path_order"},
}
# The trap world runs the student's four stubs on a world of its own: a failure
# there is some stub's, so the grader must fail something.
PUBLIC_TO_RUBRIC["test_solve_finds_a_shortest_path_where_common_bugs_take_a_detour"] = set(RUBRIC)
# The lesson's two worked examples, judged by lesson.py as the grader judges them.
LESSON_TRACES = {"test_lesson_dijkstra_trace": "solve.trace_dijkstra_5node",
                 "test_lesson_astar_trace": "solve.trace_astar_4x4"}
PUBLIC_TO_RUBRIC.update({check: {test} for check, test in LESSON_TRACES.items()})
# A file the public checks cannot even import (or that exits while imported,
# which stops pytest itself) fails them all at once.
PUBLIC_TO_RUBRIC["test_public"] = PUBLIC_TO_RUBRIC["internal"] = set().union(
    *PUBLIC_TO_RUBRIC.values())
# The grader runs the handout's constructor before and after the student's and
# notes what the student's raised (the handout: "the grader uses its own copy
# of the given code"); the public checks run the file as it is. A file whose
# own constructor raises therefore fails every public check but not the grader.
RUNS_ITS_OWN_CONSTRUCTOR = {"constructor_raises_late"}


def public_outcomes(name: str, folder: Path) -> dict[str, bool]:
    """Public check (without its parameters) -> passed, for variant ``name``."""
    import shutil
    import subprocess
    import sys
    import xml.etree.ElementTree as ElementTree

    release = folder / name
    shutil.copytree(Path(__file__).resolve().parents[1] / "assignment", release,
                    ignore=shutil.ignore_patterns("__pycache__", ".*"))
    (release / "P1_astar.py").write_text(source_of(name))
    subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q",
                    "--junitxml", str(release / "report.xml")], cwd=release, timeout=300,
                   capture_output=True, env={"PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg",
                                             # a busy machine must not fail a check
                                             "PUBLIC_CHECK_SECONDS": "10"})
    outcomes: dict[str, bool] = {}
    for case in ElementTree.parse(release / "report.xml").iter("testcase"):
        check = case.get("name").split("[")[0]
        ok = not any(child.tag in ("failure", "error") for child in case)
        outcomes[check] = outcomes.get(check, True) and ok
    return outcomes


@pytest.fixture(scope="module")
def public(tmp_path_factory):
    folder = tmp_path_factory.mktemp("public")
    with ThreadPoolExecutor(2) as threads:
        return dict(zip(sorted(VARIANTS), threads.map(
            lambda name: public_outcomes(name, folder), sorted(VARIANTS)), strict=True))


def test_the_public_checks_never_reject_what_the_grader_accepts(graded, public):
    disagree = []
    for name, outcomes in public.items():
        if name in RUNS_ITS_OWN_CONSTRUCTOR:
            assert not any(outcomes.values()) and graded[name].notes, name
            continue
        failed = failed_tests(graded[name])
        for check, ok in outcomes.items():
            if not ok and not PUBLIC_TO_RUBRIC[check] & failed:
                disagree.append((name, check))
    assert disagree == []


def test_the_public_solve_check_and_the_graded_run_on_its_world_agree(graded, public):
    # Both run the student's four stubs on the handout's simple environment.
    for name, outcomes in public.items():
        if name in RUNS_ITS_OWN_CONSTRUCTOR:
            continue  # see RUNS_ITS_OWN_CONSTRUCTOR
        if "test_solve_finds_an_optimal_path_in_the_simple_environment" in outcomes:
            public_ok = outcomes["test_solve_finds_an_optimal_path_in_the_simple_environment"]
            graded_ok = not {"integration.hw2_simple", "solve.path_order"} & failed_tests(
                graded[name])
            assert public_ok == graded_ok, name


# What docs/instructor.md says the public checks catch. bfs_order keeps the
# optimal cost on both public worlds and its FIFO order is a legal A* run on the
# lesson's two (only the graded 8-connected replay shows it); the unreachable
# and is_free-edge bugs are about cases the public checks do not have.
PUBLIC_MISSES = {"bfs_order", "bounds_ignored", "constructor_raises_early", "margin_ignored",
                 "margin_too_large", "no_snapping", "start_goal_special", "swapped_axes",
                 "unreachable_exception", "unreachable_loop", "neighbors_unit_step",
                 "start_is_goal_false"}


def test_the_public_checks_catch_what_the_instructor_guide_says(public):
    bugs = {name for name, variant in VARIANTS.items() if variant.kind == "bug"}
    missed = {name for name in bugs if all(public[name].values())}
    assert missed == PUBLIC_MISSES
    assert (len(bugs) - len(missed), len(bugs)) == (37, 49)
    for name, variant in VARIANTS.items():
        if variant.kind == "correct" and name not in RUNS_ITS_OWN_CONSTRUCTOR:
            assert all(public[name].values()), name


def test_every_failed_trace_table_marks_a_row_of_the_students_run(graded):
    # The arrow points at the student's departing row, never at a row only
    # the lesson's table has.
    checked = 0
    for name, result in graded.items():
        for test in result.tests:
            kind = test.evidence.get("replay")
            if (not test.name.startswith("solve.trace_") or test.score == test.max_score
                    or kind in (None, "no_observation")):
                continue
            marked = [line for line in test.output.splitlines() if line.startswith("| -> |")]
            assert len(marked) == 1, (name, test.name)
            you_popped = marked[0].split("|")[3].strip()
            assert you_popped != "-", (name, test.name, marked[0])
            checked += 1
    assert checked >= 20  # the corpus has 25 such tables


def test_every_bug_that_changes_a_lesson_trace_fails_its_public_trace_check(graded, public):
    bugs = [name for name, variant in VARIANTS.items() if variant.kind == "bug"]
    changed = 0
    for name in bugs:
        for check, test in LESSON_TRACES.items():
            if test in failed_tests(graded[name]):
                changed += 1
                assert public[name][check] is False, (name, check)
    assert changed == 25  # the two traces of the 17 bugs that change them (8 change both)
