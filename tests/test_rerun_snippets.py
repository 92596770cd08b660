"""The snippets under failed tests run, in the student release, on the student's file.

A buggy solve is graded; every snippet of its feedback is run as a script in
a folder holding the release and that file, and must rebuild the case: the
lesson's worlds print the trace report that names the departing row, the
HW2 worlds print what solve() returned.
"""

from __future__ import annotations

import ast
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from corpus.materialize import source_of

from autograder.judge.engine import grade_source
from autograder.judge.rubric import all_tests
from autograder.sandbox.pool import ServerPool

RELEASE = Path(__file__).resolve().parents[1] / "assignment"
SNIPPET = re.compile(r"```python\n(.*?)```", re.S)


@pytest.fixture(scope="module")
def student_folder(tmp_path_factory):
    """The release with a solve that charges every move 1, as a student has it."""
    folder = tmp_path_factory.mktemp("student")
    for item in RELEASE.iterdir():
        if item.suffix in (".py", ".md", ".txt", ".ipynb"):
            shutil.copy(item, folder / item.name)
    (folder / "P1_astar.py").write_text(source_of("step_cost_one"))
    return folder


@pytest.fixture(scope="module")
def snippets(student_folder):
    """Failed test name -> (its rerun snippet, its whole message)."""
    tests = tuple(t for t in all_tests() if t.stub == "solve")
    with ServerPool(1) as pool:
        result = grade_source("ada", (student_folder / "P1_astar.py").read_bytes(),
                              tests=tests, runner=pool.run)
    found = {}
    for test in result.tests:
        if test.score < test.max_score:
            codes = SNIPPET.findall(test.output)
            assert len(codes) == 1, test.name
            found[test.name] = codes[0], test.output
    return found


def _run(folder: Path, code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=folder, capture_output=True,
                          text=True, timeout=60)


def test_every_failed_solve_test_has_a_snippet(snippets):
    assert set(snippets) == {"solve.trace_dijkstra_5node", "solve.replay_8connected",
                             "solve.optimal_res_1", "solve.optimal_res_0.125",
                             "solve.efficiency"}


def test_the_lesson_snippet_prints_the_students_departing_row(student_folder, snippets):
    done = _run(student_folder, snippets["solve.trace_dijkstra_5node"][0])
    assert done.returncode == 0, done.stderr
    assert "your g(A) = 1" in done.stdout
    assert "!!    1 | S       {A:1, B:1}" in done.stdout


@pytest.mark.parametrize("test", ["solve.replay_8connected", "solve.optimal_res_1",
                                  "solve.optimal_res_0.125", "solve.efficiency"])
def test_a_world_snippet_reruns_the_graded_world(student_folder, snippets, test):
    code, message = snippets[test]
    done = _run(student_folder, code)
    assert done.returncode == 0, done.stderr
    returned, path = done.stdout.split(" ", 1)
    assert returned == "True" and path.startswith("[(")
    graded_cost = re.search(r"The path is valid but costs ([\d.]+)", message)
    if graded_cost:  # the same world: the rerun's path costs what the grader saw
        states = ast.literal_eval(path.strip())
        cost = sum(math.dist(a, b) for a, b in zip(states, states[1:], strict=False))
        assert abs(cost - float(graded_cost.group(1))) < 1e-3


def test_the_optimal_tests_quote_the_cost_a_rerun_can_check(snippets):
    assert all("The path is valid but costs" in snippets[name][1]
               for name in ("solve.optimal_res_1", "solve.optimal_res_0.125"))
