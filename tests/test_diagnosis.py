"""Fingerprints read from evidence the checks really write (no key read that nobody sets)."""

from __future__ import annotations

from autograder.judge.checks.diagnose_solve import from_path
from autograder.judge.checks.solve import optimal_cost, problem_of
from autograder.judge.paths import check_path
from autograder.judge.worlds import OPTIMAL


def _drifted(path, at: int, by: float):
    x, y = path[at]
    return [*path[:at], (x + by, y), *path[at + 1:]]


def _optimal_path(world):
    return problem_of(world).oracle.optimal_path()


def test_a_path_a_rounding_error_off_the_grid_names_float_drift():
    world = OPTIMAL[0.125]
    path = _drifted(_optimal_path(world), 3, 1e-12)
    verdict = check_path(problem_of(world), [list(s) for s in path], optimal_cost(world))
    assert verdict.evidence["path_problem"] == "off_grid"
    assert verdict.evidence["near_grid"] is True
    assert from_path(verdict.evidence).id == "float_drift"


def test_a_path_far_off_the_grid_names_nothing():
    world = OPTIMAL[0.125]
    path = _drifted(_optimal_path(world), 3, 0.05)
    verdict = check_path(problem_of(world), [list(s) for s in path], optimal_cost(world))
    assert verdict.evidence["path_problem"] == "off_grid"
    assert verdict.evidence["near_grid"] is False
    assert from_path(verdict.evidence) is None
