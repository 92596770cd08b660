"""An instructor's rubric file: written by --init, read by grade --rubric, errors by line."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
from corpus.materialize import source_of

from autograder.judge.rubric import all_tests
from autograder.judge.rubric_file import RubricError, applied, read_settings, table_text

REFERENCE = Path(__file__).resolve().parents[1] / "solutions" / "P1_astar.py"


def kit(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "autograder.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


def edited(text: str, name: str, key: str, value: str) -> str:
    """``text`` with ``key = value`` in the section of test ``name``."""
    head = f'[tests."{name}"]\n'
    start = text.index(head) + len(head)
    end = text.index("\n\n", start)
    lines = [f"{key} = {value}" if line.startswith(f"{key} =") else line
             for line in text[start:end].split("\n")]
    return text[:start] + "\n".join(lines) + text[end:]


def test_the_written_table_reads_back_as_the_kits_rubric(tmp_path):
    path = tmp_path / "rubric.toml"
    assert kit("rubric", "--init", str(path)).returncode == 0
    settings = read_settings(path, all_tests())
    assert applied(all_tests(), settings) == all_tests()
    assert kit("rubric", "--init", str(path)).returncode == 2  # never overwritten


@pytest.mark.parametrize(("name", "key", "value", "words"), [
    ("solve.efficiency", "points", "-1", "line {line}: points of solve.efficiency must be a "
                                         "number >= 0"),
    ("solve.efficiency", "points", '"four"', "line {line}: points of solve.efficiency"),
    ("solve.efficiency", "hidden", "1", "line {line}: hidden of solve.efficiency must be true"),
])
def test_a_bad_value_is_named_with_its_line(tmp_path, name, key, value, words):
    text = edited(table_text(all_tests()), name, key, value)
    path = tmp_path / "rubric.toml"
    path.write_text(text)
    line = text.splitlines().index(f'[tests."{name}"]') + 1
    with pytest.raises(RubricError, match=words.format(line=line)):
        read_settings(path, all_tests())


def test_an_unknown_test_or_key_is_named_with_its_line(tmp_path):
    path = tmp_path / "rubric.toml"
    path.write_text('[tests."solve.fast"]\npoints = 3\n')
    with pytest.raises(RubricError, match="line 1: no test is called 'solve.fast'"):
        read_settings(path, all_tests())
    path.write_text('\n[tests."solve.efficiency"]\nweight = 3\n')
    with pytest.raises(RubricError, match="line 2: .* not weight"):
        read_settings(path, all_tests())


def test_a_stub_left_without_a_test_is_refused(tmp_path):
    text = table_text(all_tests())
    for test in all_tests():
        if test.stub == "distance":
            text = edited(text, test.name, "enabled", "false")
    path = tmp_path / "rubric.toml"
    path.write_text(text)
    with pytest.raises(RubricError, match="every test of distance is turned off"):
        read_settings(path, all_tests())


def test_a_file_that_is_not_toml_is_refused(tmp_path):
    path = tmp_path / "rubric.toml"
    path.write_text("points: 3\n")
    with pytest.raises(RubricError, match="not a TOML file"):
        read_settings(path, all_tests())


@pytest.fixture(scope="module")
def two_students(tmp_path_factory):
    folder = tmp_path_factory.mktemp("class")
    for name, text in (("ada", REFERENCE.read_text()), ("bo", source_of("path_reversed"))):
        (folder / name).mkdir()
        (folder / name / "P1_astar.py").write_text(text)
    return folder


def _grades(out: Path) -> dict[str, dict]:
    with open(out / "grades.csv", newline="") as handle:
        return {row["student"]: row for row in csv.DictReader(handle)}


def test_grading_with_an_edited_rubric_uses_its_points_and_regrades(tmp_path, two_students):
    text = edited(table_text(all_tests()), "solve.path_order", "points", "10")
    text = edited(text, "solve.efficiency", "enabled", "false")
    text = edited(text, "solve.path_order", "hidden", "false")
    rubric = tmp_path / "rubric.toml"
    rubric.write_text(text)
    out = tmp_path / "out"
    first = kit("grade", str(two_students), "--out", str(out), "--fixed-worlds")
    assert first.returncode == 0, first.stderr
    assert _grades(out)["ada"]["total"] == "100"
    done = kit("grade", str(two_students), "--out", str(out), "--fixed-worlds", "--rubric",
               str(rubric))
    assert done.returncode == 0, done.stderr
    assert "2 to grade, 0 already graded" in done.stderr  # the rubric is in the fingerprint
    grades = _grades(out)
    assert grades["ada"]["total"] == "103" and grades["ada"]["max"] == "103"
    assert grades["bo"]["total"] == "93"  # path_order, now worth 10, is what it loses
    record = json.loads((out / "bo" / "grading.json").read_text())
    names = [t["name"] for t in record["tests"]]
    assert "solve.efficiency" not in names
    order = next(t for t in record["tests"] if t["name"] == "solve.path_order")
    assert order["max_score"] == 10 and order["hidden"] is False
    page = kit("rubric", "--rubric", str(rubric))
    assert "| `solve.path_order` | 10 |" in page.stdout and "solve.efficiency" not in page.stdout


def test_a_bad_rubric_file_grades_nothing(tmp_path, two_students):
    rubric = tmp_path / "rubric.toml"
    rubric.write_text('[tests."solve.fast"]\npoints = 3\n')
    out = tmp_path / "out"
    done = kit("grade", str(two_students), "--out", str(out), "--rubric", str(rubric))
    assert done.returncode == 2
    assert "line 1: no test is called 'solve.fast'" in done.stderr
    assert not out.exists()
