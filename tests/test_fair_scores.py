"""Fair scores: no point for a constant stub, a kit bug is never the student's.

The corpus (tests/corpus) pins what each sample submission loses; these
tests cover what a corpus of fixed files cannot: constants of every type,
generated, for every stub; a check of the kit's that raises; what the
student's constructor did.
"""

from __future__ import annotations

import re
import sys

import pytest
from corpus.materialize import reference_namespace
from corpus.variants import REFERENCE
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from autograder.grade.records import record_of
from autograder.grade.submission import Submission
from autograder.grade.summary import attention
from autograder.judge.engine import grade_source
from autograder.judge.rubric import Test as RubricTest
from autograder.judge.rubric import all_tests
from autograder.judge.verdict import passed
from autograder.probe import compose
from autograder.sandbox.pool import ServerPool

STUBS = ("is_free", "distance", "get_neighbors", "solve")

# Python expressions of constants of many types; each is evaluated anew per call
# by the stub, and is the same value every time.
CONSTANT = st.one_of(
    st.booleans().map(repr),
    st.integers(-3, 3).map(repr),
    st.floats(-10, 10, allow_nan=False).map(lambda v: f"float({v!r})"),
    st.none().map(repr),
    st.text("ab ", max_size=3).map(repr),
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), max_size=3).map(repr),
    st.sampled_from(["float('inf')", "float('nan')", "np.zeros(2)", "np.bool_(True)",
                     "np.float64(2.5)", "(1.0, 2.0)", "{}", "set()", "[[0, 1]]"]),
)


@pytest.fixture(scope="module")
def pool():
    with ServerPool(1) as servers:
        yield servers


def with_body(stub: str, body: str) -> str:
    """The reference with the solution of ``stub`` replaced by ``body``."""
    pattern = rf"(def {stub}\(self.*?### BEGIN SOLUTION\n).*?(        ### END SOLUTION)"
    text, count = re.subn(pattern, lambda m: m.group(1) + body + m.group(2),
                          REFERENCE.read_text(), flags=re.S)
    assert count == 1
    return text


def stub_score(pool, stub: str, source: str) -> float:
    tests = tuple(t for t in all_tests() if t.stub == stub)
    return grade_source("constant", source.encode(), tests=tests, runner=pool.run).total


@pytest.mark.parametrize("stub", STUBS)
@settings(max_examples=10, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(constant=CONSTANT)
def test_a_stub_that_returns_a_constant_earns_none_of_its_points(pool, stub, constant):
    assert stub_score(pool, stub, with_body(stub, f"        return {constant}\n")) == 0


@pytest.mark.parametrize("stub", STUBS)
def test_the_reference_stub_earns_all_of_its_points(pool, stub):
    tests = [t for t in all_tests() if t.stub == stub]
    assert stub_score(pool, stub, REFERENCE.read_text()) == sum(t.points for t in tests)


def test_a_real_attempt_keeps_the_properties_it_has(pool):
    # Manhattan is the wrong length but a real rule: symmetric and zero for x == x.
    manhattan = with_body("distance", "        return float(abs(x1[0] - x2[0]) "
                                      "+ abs(x1[1] - x2[1]))\n")
    assert stub_score(pool, "distance", manhattan) == 6


# -------------------------------------------------------------- a kit bug


def _raising_check(observations):
    raise KeyError("a key the kit's check expected")


def test_a_check_that_raises_is_a_grader_error_not_the_students_failure(pool):
    good = next(t for t in all_tests() if t.name == "distance.fixed_pairs")
    broken = RubricTest("distance.broken_check", "distance", good.cases, _raising_check, points=3)
    result = grade_source("ada", REFERENCE.read_bytes(), tests=(good, broken),
                          runner=pool.run)
    scores = {t.name: t.score for t in result.tests}
    assert scores == {"distance.fixed_pairs": 4, "distance.broken_check": 0}
    assert result.status == "grader_error"
    assert result.message == ("graded, but the grader failed on distance.broken_check "
                              "(KeyError: \"a key the kit's check expected\"): those tests "
                              "scored 0 and need a regrade")
    broken_output = next(t.output for t in result.tests if t.name == "distance.broken_check")
    assert "not in your code" in broken_output
    record = record_of(Submission("ada", None, "ada/P1_astar.py"), b"x", result, 0.1)
    (row,) = attention([record])
    assert row["student"] == "ada" and row["status"] == "grader_error"
    assert "KeyError" in row["message"]


def test_a_passing_check_is_not_a_grader_error(pool):
    good = RubricTest("distance.fine", "distance",
                      next(t for t in all_tests() if t.name == "distance.fixed_pairs").cases,
                      lambda observations: passed("fine"), points=1)
    result = grade_source("ada", REFERENCE.read_bytes(), tests=(good,), runner=pool.run)
    assert result.status == "ok" and result.total == 1


# ------------------------------------------------- the student's constructor


def _student_module(init_source: str, folder) -> type:
    """The class of a P1_astar.py holding ``init_source``, loaded as the probe loads it."""
    from autograder.probe.session import load_module

    path = folder / "P1_astar.py"
    path.write_text("class AStar:\n" + init_source)
    saved = sys.modules.get("P1_astar")
    yield load_module("P1_astar", str(path)).AStar
    if saved is None:
        sys.modules.pop("P1_astar", None)
    else:
        sys.modules["P1_astar"] = saved


def _given() -> type:
    namespace = reference_namespace()
    return namespace["AStar"], namespace["DetOccupancyGrid2D"]


def _construct(student: type):
    given, grid = _given()
    cls = compose.graded_class(student, given, (), {name: vars(given)[name] for name in STUBS})
    compose.constructor_report.clear()
    return cls((0, 0), (5, 5), (1, 1), (4, 4), grid(5, 5, []), 1), dict(
        compose.constructor_report)


def test_the_students_extra_attributes_survive_and_given_ones_keep_the_kits_values(tmp_path):
    for student in _student_module(
            "    def __init__(self, lo, hi, x_init, x_goal, occupancy, resolution=1):\n"
            "        self.resolution = 2 * resolution\n"
            "        self.moves = [(1, 0), (0, 1)]\n", tmp_path):
        astar, report = _construct(student)
    assert astar.moves == [(1, 0), (0, 1)]
    assert astar.resolution == 1 and astar.x_offset == (1, 1)
    assert report == {"changed": ["resolution"]}


def test_a_constructor_that_raises_is_reported_with_its_line(tmp_path):
    for student in _student_module(
            "    def __init__(self, *args):\n"
            "        self.before = True\n"
            "        raise ValueError('not yet')\n"
            "        self.after = True\n", tmp_path):
        astar, report = _construct(student)
    assert astar.before is True and not hasattr(astar, "after")
    assert astar.open_set == {(1, 1)}
    assert report == {"raised": {"type": "ValueError", "message": "not yet", "line": 4,
                                 "code": "raise ValueError('not yet')",
                                     "function": "__init__"}}


def test_the_constructor_notes_reach_the_result(pool):
    source = REFERENCE.read_text().replace(
        "        self.path = None  # the final path as a list of states\n",
        "        self.path = None  # the final path as a list of states\n"
        "        self.resolution = 1.0 * round(resolution)\n"
        "        raise RuntimeError('stop here')\n")
    tests = tuple(t for t in all_tests() if t.stub == "distance")
    result = grade_source("ada", source.encode(), tests=tests, runner=pool.run)
    line = source.splitlines().index("        raise RuntimeError('stop here')") + 1
    assert result.total == 10
    assert result.notes == [
        f"Your constructor raised RuntimeError at line {line} of P1_astar.py, in `__init__`: "
        "`raise "
        "RuntimeError('stop here')`. The "
        "grader ran the handout's constructor before and after it, so the handout's "
        "attributes are set; attributes of your own assigned after that point are missing."]


def test_a_failure_of_the_probes_own_code_is_a_grader_error():
    # A case the probe's own code cannot run (a kind it does not know) fails
    # inside the kit, not inside the submission: the judge is told so.
    from autograder.probe import session
    from autograder.sandbox.runner import RunOutcome

    observation = session._observe({"kind": "no such kind"}, None, None)
    assert observation == {"probe_error": {"type": "KeyError", "message": "'no such kind'"}}

    def runner(source, request, limits):
        return RunOutcome(observations={case["id"]: observation for case in request["cases"]})

    tests = tuple(t for t in all_tests() if t.stub == "distance")
    result = grade_source("ada", REFERENCE.read_bytes(), tests=tests, runner=runner)
    assert result.status == "grader_error" and result.total == 0
    assert "in the probe, KeyError: 'no such kind'" in result.message
