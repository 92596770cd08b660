"""docs/rubric.md lists exactly the tests that are graded, with their points."""

from pathlib import Path

from autograder.judge.rubric import all_tests
from autograder.rubric.page import table

DOC = Path(__file__).resolve().parents[1] / "docs" / "rubric.md"


def test_the_rubric_page_holds_the_current_table():
    assert table() in DOC.read_text()


def test_every_test_has_an_example_failure_message():
    text = DOC.read_text()
    for test in all_tests():
        assert f"### `{test.name}` (sample" in text, test.name


def test_points_add_up_to_100():
    assert sum(t.points for t in all_tests()) == 100
