"""Per-submission hidden worlds: seeded, deterministic, and worth nothing to a lookup table."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest
from corpus.materialize import reference_namespace

from autograder.grade.records import grade_one
from autograder.grade.submission import Submission
from autograder.judge.engine import grade_source
from autograder.judge.placement import MAX_SHIFT, course_secret, seed_for, shifts
from autograder.judge.rubric import all_tests
from autograder.judge.worlds import HIDDEN, by_name, hidden_worlds
from autograder.sandbox.pool import ServerPool

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO / "solutions" / "P1_astar.py"


@pytest.fixture(scope="module")
def pool():
    with ServerPool(1) as servers:
        yield servers


def test_the_seed_depends_on_secret_student_and_file_alone():
    seed = seed_for(b"secret", "ada", b"code")
    assert seed == seed_for(b"secret", "ada", b"code")
    others = {seed_for(b"other", "ada", b"code"), seed_for(b"secret", "bo", b"code"),
              seed_for(b"secret", "ada", b"code "), seed}
    assert len(others) == 4


def test_the_course_secret_is_made_once_readable_by_its_owner_only(tmp_path):
    path = tmp_path / "config" / "course-secret"
    first = course_secret(path)
    assert len(first) == 64 and stat.S_IMODE(path.stat().st_mode) == 0o600
    assert course_secret(path) == first


def test_every_hidden_world_moves_by_the_same_whole_amount_on_both_axes():
    for seed in range(50):
        for name, (dx, dy) in shifts(seed, [w.name for w in HIDDEN]).items():
            assert dx == dy and 1 <= dx <= MAX_SHIFT, name


def _calls(seed):
    """(world spec, call) of every call case of the rubric placed by ``seed``, in order."""
    return [(case.payload["world"], call) for test in all_tests(seed) for case in test.cases
            if case.payload.get("kind") == "call" for call in case.payload["calls"]]


def _world(spec):
    from autograder.world import RectWorld

    return RectWorld("asked", spec["width"], spec["height"],
                     tuple(tuple(map(tuple, ob)) for ob in spec["obstacles"]),
                     tuple(spec["start"]), tuple(spec["goal"]), spec["resolution"],
                     tuple(spec["lo"]), tuple(spec["hi"]))


@pytest.mark.parametrize("seed", [1, 99, 2**40 + 7])
def test_each_asked_state_is_as_free_in_a_placed_world_as_in_the_rubrics(seed):
    # The hand-written answers of is_free and get_neighbors hold wherever the
    # world is put: the judge's own geometry agrees state by state.
    placed, fixed = _calls(seed), _calls(None)
    assert len(placed) == len(fixed)
    moved = 0
    for (spec, call), (spec0, call0) in zip(placed, fixed, strict=True):
        for state, state0 in zip(call, call0, strict=True):
            assert _world(spec).is_free(state) == _world(spec0).is_free(state0)
            moved += state != state0
    assert moved == sum(len(call) for _, call in fixed)  # every asked state moved


def test_the_same_file_regrades_the_same_and_a_resubmission_gets_other_worlds(pool, tmp_path):
    folder = tmp_path / "ada"
    folder.mkdir()
    (folder / "P1_astar.py").write_bytes(REFERENCE.read_bytes())
    submission = Submission("ada", folder / "P1_astar.py", str(folder))

    def graded():
        record = grade_one(submission, None or _limits(), pool.run, b"course secret")
        return {k: v for k, v in record.to_json().items() if k != "seconds"}

    first, again = graded(), graded()
    assert first == again and first["total"] == 100
    (folder / "P1_astar.py").write_bytes(REFERENCE.read_bytes() + b"\n# resubmitted\n")
    second = graded()
    assert second["total"] == 100 and second["world_seed"] != first["world_seed"]
    assert hidden_worlds(second["world_seed"]).shift != hidden_worlds(first["world_seed"]).shift


def _limits():
    from autograder.limits import Limits

    return Limits()


# ------------------------------------------------------------- a lookup table


def _planner(ref, spec):
    grid = ref["DetOccupancyGrid2D"](spec["width"], spec["height"],
                                     [tuple(map(tuple, ob)) for ob in spec["obstacles"]])
    return ref["AStar"](tuple(spec["lo"]), tuple(spec["hi"]), tuple(spec["start"]),
                        tuple(spec["goal"]), grid, spec["resolution"])


def table_submission(seed) -> str:
    """A file with no logic: every answer the reference gives to the cases of ``seed``."""
    ref = reference_namespace()
    answers, paths = {}, {}
    for test in all_tests(seed):
        for case in test.cases:
            payload = case.payload
            if payload["kind"] == "call":
                for call in payload["calls"]:
                    value = getattr(_planner(ref, payload["world"]), payload["method"])(
                        *map(tuple, call))
                    answers[repr((payload["method"], *map(tuple, call)))] = value
            elif payload["kind"] == "solve" and not payload.get("geometry"):
                planner = _planner(ref, payload["world"])
                found = planner.solve()
                paths[repr((tuple(payload["world"]["start"]), tuple(payload["world"]["goal"])))
                      ] = (found, planner.path)
    return f"""
ANSWERS = {answers!r}
PATHS = {paths!r}


class AStar:
    def __init__(self, lo, hi, x_init, x_goal, occupancy, resolution=1):
        self.x_init, self.x_goal, self.path = tuple(x_init), tuple(x_goal), None

    def is_free(self, x):
        return ANSWERS.get(repr(("is_free", tuple(x))), False)

    def distance(self, x1, x2):
        return ANSWERS.get(repr(("distance", tuple(x1), tuple(x2))), 0.0)

    def get_neighbors(self, x):
        return [tuple(s) for s in ANSWERS.get(repr(("get_neighbors", tuple(x))), [])]

    def solve(self):
        found, path = PATHS.get(repr((self.x_init, self.x_goal)), (False, None))
        self.path = path
        return found
"""


def test_a_lookup_table_of_one_submissions_cases_earns_nothing_on_the_next(pool):
    table = table_submission(seed=11).encode()
    own = grade_source("table", table, runner=pool.run, seed=11)
    other = grade_source("table", table, runner=pool.run, seed=12)
    assert own.total >= 50  # the table works where it was made...
    assert other.total == 0  # ...and nowhere else
    assert json.dumps(hidden_worlds(11).shift) != json.dumps(hidden_worlds(12).shift)


def test_the_lesson_worlds_stay_put():
    assert all(by_name(w.name) is w for w in HIDDEN)
    traces = [t for t in all_tests(5) if t.name.startswith("solve.trace_")]
    fixed = [t for t in all_tests(None) if t.name.startswith("solve.trace_")]
    assert [c.payload for t in traces for c in t.cases] == [
        c.payload for t in fixed for c in t.cases]


def test_grade_makes_the_secret_resumes_with_it_and_regrades_under_another(tmp_path,
                                                                         monkeypatch, capsys):
    from autograder.cli import main

    (tmp_path / "class" / "ada").mkdir(parents=True)
    (tmp_path / "class" / "ada" / "P1_astar.py").write_bytes(REFERENCE.read_bytes())
    secret = tmp_path / "secret"
    monkeypatch.setenv("ASTAR_KIT_SECRET", str(secret))
    out = tmp_path / "out"
    args = ["grade", str(tmp_path / "class"), "--out", str(out), "--jobs", "1"]
    assert main(args) == 0
    seed = json.loads((out / "ada" / "grading.json").read_text())["world_seed"]
    assert secret.is_file() and seed == seed_for(
        course_secret(secret), "ada", REFERENCE.read_bytes())
    capsys.readouterr()
    assert main(args) == 0
    assert "1 already graded (skipped)" in capsys.readouterr().err
    assert main([*args, "--secret", str(tmp_path / "another")]) == 0
    assert "1 to grade" in capsys.readouterr().err
    assert main([*args, "--fixed-worlds"]) == 0
    assert json.loads((out / "ada" / "grading.json").read_text())["world_seed"] is None


def test_a_world_made_without_hidden_cannot_be_used():
    from dataclasses import replace

    from autograder.judge.worlds import HW2_SIMPLE, hidden_worlds

    stray = replace(HW2_SIMPLE, name="stray")
    for seed in (None, 7):
        with pytest.raises(KeyError, match="not registered"):
            hidden_worlds(seed)[stray]
    assert hidden_worlds(7)[HW2_SIMPLE].name == HW2_SIMPLE.name
