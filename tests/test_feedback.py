"""Per-student feedback pages: every message, decodable pictures, visibility, escaping."""

from __future__ import annotations

import base64
import dataclasses
import html
import io
import re
from pathlib import Path

import pytest
from corpus.materialize import source_of
from PIL import Image

from autograder.feedback.priorities import Failing, Priority, fix_first
from autograder.feedback.report import write_feedback
from autograder.grade.records import grade_one
from autograder.grade.submission import Submission
from autograder.judge.misconceptions import Named
from autograder.judge.result import TestResult
from autograder.limits import Limits
from autograder.record import GradingRecord
from autograder.sandbox.pool import ServerPool

NAMES = ("reference", "four_connected", "own_tie_break", "bfs_order", "script_injection",
         "syntax_error")
REFERENCE = Path(__file__).resolve().parents[1] / "solutions" / "P1_astar.py"
INJECTION = 'raise ValueError("<script>alert(1)</script>")'


def _source(name: str) -> str:
    if name == "reference":
        return REFERENCE.read_text()
    if name == "script_injection":  # is_free raises with markup in its message
        text = REFERENCE.read_text()
        marker = "        for coordinate, low, high in zip("
        return text.replace(marker, f"        {INJECTION}\n{marker}", 1)
    return source_of(name)


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    folder = tmp_path_factory.mktemp("submissions")
    graded = {}
    with ServerPool(1) as pool:
        for name in NAMES:
            path = folder / name / "P1_astar.py"
            path.parent.mkdir()
            path.write_text(_source(name))
            graded[name] = grade_one(Submission(name, path, str(path)), Limits(), pool.run)
    return graded


def _page(tmp_path: Path, record: GradingRecord,
          visibility: str = "visible") -> tuple[str, str, Path]:
    folder = tmp_path / record.student
    write_feedback(folder, record, visibility)
    return (folder / "feedback.html").read_text(), (folder / "feedback.md").read_text(), folder


def _visible_text(page: str) -> str:
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", page)).split())


def _plain(markdown: str) -> str:
    first = markdown.split("\n\n")[0]
    return " ".join(re.sub(r"[`*>|]", " ", first).split())[:60]


def _decode(data: bytes) -> Image.Image:
    image = Image.open(io.BytesIO(data))
    image.load()
    return image


@pytest.mark.parametrize("name", NAMES)
def test_every_message_is_on_the_page_and_in_the_markdown(tmp_path, records, name):
    page, markdown, _ = _page(tmp_path, records[name])
    text = " ".join(re.sub(r"[`*>|]", " ", _visible_text(page)).split())
    for test in records[name].tests:
        assert test.name in page
        assert _plain(test.output) in text, test.name
        assert test.output in markdown, test.name


def test_pictures_are_embedded_and_decode(tmp_path, records):
    page, markdown, folder = _page(tmp_path, records["four_connected"])
    uris = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    files = sorted((folder / "img").glob("*.png"))
    # both integration worlds fail for 4-connected neighbours: one picture each
    assert {p.name for p in files} == {"integration.hw2_simple.png",
                                       "integration.cluttered.png"}
    assert len(uris) == len(files)
    for uri in uris:
        assert _decode(base64.b64decode(uri)).size[0] > 100
    for path in files:
        assert _decode(path.read_bytes()).format == "PNG"
        assert f"img/{path.name}" in markdown


def test_a_correct_submission_gets_the_picture_of_its_hw2_run(tmp_path, records):
    page, _, folder = _page(tmp_path, records["reference"])
    assert [p.name for p in (folder / "img").glob("*.png")] == ["integration.hw2_simple.png"]
    assert page.count("data:image/png;base64,") == 1


def test_hidden_details_wait_for_publication(tmp_path, records):
    record = records["four_connected"]
    page, markdown, folder = _page(tmp_path, record, "after_published")
    hidden = [t for t in record.tests if t.hidden and t.score < t.max_score]
    assert hidden
    for test in hidden:
        assert test.output not in markdown
        assert _plain(test.output) not in _visible_text(page)
    assert "shown when grades are published" in page
    assert not (folder / "img").exists() or not any(
        (folder / "img" / f"{t.name}.png").exists() for t in hidden)


def test_trace_feedback_tells_a_tie_break_from_an_illegal_pop(records):
    by_name = {t.name: t for t in records["own_tie_break"].tests}
    assert "legal tie-break" in by_name["solve.trace_astar_4x4"].output
    assert "->" in by_name["solve.trace_astar_4x4"].output  # the first differing row
    bfs = {t.name: t for t in records["bfs_order"].tests}
    message = bfs["solve.replay_8connected"].output
    assert "was open with the lower f" in message


def test_student_text_is_escaped(tmp_path, records):
    page, _, _ = _page(tmp_path, records["script_injection"])
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;" in page


# The "Fix first" list, on hand-made records: the grouping rules one by one.

FOUR = Named("four_connected", "Only the 4 axis-aligned neighbours", "Ch. 2", "", "")
BFS = Named("bfs_order", "Breadth-first (FIFO) order that ignores costs", "Ch. 3", "", "")


def _test(name: str, score: float, max_score: float,
          misconception: Named | None = None) -> TestResult:
    return TestResult(name, name.split(".")[0], score, max_score, f"What {name} found.", False,
                     misconception=misconception)


def _record(*tests: TestResult, message: str = "graded") -> GradingRecord:
    return GradingRecord("ada", message=message, tests=tests)


def test_fix_first_groups_failures_by_misconception_most_points_first():
    record = _record(
        _test("get_neighbors.open_space", 0, 5, FOUR),
        _test("get_neighbors.bounds_excluded", 4, 4),
        _test("solve.replay_8connected", 2, 8, BFS),  # partial credit: 6 lost
        _test("solve.optimal_res_1", 0, 2, BFS),
        _test("solve.path_order", 0, 3),
        _test("integration.hw2_simple", 0, 5),
    )
    assert fix_first(record, withheld=()) == [
        Priority("misconception", BFS.title, "Ch. 3", 8,
                 (Failing("solve.replay_8connected", 6), Failing("solve.optimal_res_1", 2))),
        Priority("misconception", FOUR.title, "Ch. 2", 5,
                 (Failing("get_neighbors.open_space", 5),)),
        Priority("unnamed", "integration", None, 5, (Failing("integration.hw2_simple", 5),)),
        Priority("unnamed", "solve", None, 3, (Failing("solve.path_order", 3),)),
    ]  # the two 5-point entries keep rubric order


def test_fix_first_names_nothing_for_a_withheld_test():
    record = _record(_test("solve.replay_8connected", 0, 8, BFS),
                     _test("solve.optimal_res_1", 0, 2, BFS),
                     _test("solve.path_order", 0, 3))
    entries = fix_first(record, withheld={"solve.replay_8connected", "solve.path_order"})
    assert entries == [
        Priority("hidden", "solve.replay_8connected", None, 8,
                 (Failing("solve.replay_8connected", 8),)),
        Priority("hidden", "solve.path_order", None, 3, (Failing("solve.path_order", 3),)),
        Priority("misconception", BFS.title, "Ch. 3", 2, (Failing("solve.optimal_res_1", 2),)),
    ]


def test_fix_first_gives_the_one_cause_when_no_test_could_run():
    message = "P1_astar.py has a syntax error (SyntaxError: line 3: invalid syntax)."
    tests = [_test("is_free.inside", 0, 2), _test("solve.path_order", 0, 3)]
    record = _record(*(dataclasses.replace(test, output=f"Not graded: {message}")
                       for test in tests), message=message)
    assert fix_first(record, withheld={"solve.path_order"}) == [
        Priority("ungraded", message.rstrip("."), None, 5,
                 (Failing("is_free.inside", 2), Failing("solve.path_order", 3)))]
    record = dataclasses.replace(record, tests=(  # two causes now
        dataclasses.replace(record.tests[0], output="Not graded: is_free is missing."),
        *record.tests[1:]))
    assert [entry.kind for entry in fix_first(record, withheld=())] == ["unnamed", "unnamed"]


def test_fix_first_is_empty_when_everything_passed():
    assert fix_first(_record(_test("distance.symmetric", 3, 3, None)), withheld=()) == []


# The "Fix first" list and the order of the sections on real pages.

def _fix_first_html(page: str) -> str:
    return page.split('id="fix-first"', 1)[1].split("</section>", 1)[0]


def test_the_fix_first_list_links_every_failure_before_any_test(tmp_path, records):
    record = records["four_connected"]
    page, markdown, _ = _page(tmp_path, record)
    failing = [t.name for t in record.tests if t.score < t.max_score]
    listed = _fix_first_html(page)
    assert page.index('id="fix-first"') < page.index('class="test ')
    assert "Only the 4 axis-aligned neighbours</strong> <span class=\"chapter\">(Ch. 2)" in listed
    assert "no single cause named" in listed
    assert sorted(re.findall(r'href="#([^"]+)"', listed)) == sorted(failing)
    for name in failing:
        assert f'id="{name}"' in page  # each link has its target
    top = markdown.split("## Fix first", 1)[1].split("\n## ", 1)[0]
    assert "1. `integration`: 2 failing tests, no single cause named: 10 points lost" in top
    assert "2. **Only the 4 axis-aligned neighbours** (Ch. 2): 5 points lost" in top
    assert all(f"`{name}` (-5)" in top for name in failing)


def test_withheld_failures_are_listed_without_their_misconception(tmp_path, records):
    record = records["four_connected"]
    page, markdown, _ = _page(tmp_path, record, "after_published")
    title = "Only the 4 axis-aligned neighbours"
    assert any(t.misconception and t.misconception.title == title for t in record.tests)
    assert title not in page and title not in markdown
    assert "no single cause named" not in page + markdown  # nor the absence of one
    assert "hidden test <a href=\"#get_neighbors.open_space\">" in _fix_first_html(page)
    assert "1. hidden test `get_neighbors.open_space`: 5 points lost" in markdown


def test_a_clean_run_has_nothing_to_fix(tmp_path, records):
    page, markdown, _ = _page(tmp_path, records["reference"])
    assert "Nothing to fix: every test passed." in _fix_first_html(page)
    assert "Nothing to fix: every test passed." in markdown


def test_a_file_that_does_not_load_has_one_thing_to_fix(tmp_path, records):
    record = records["syntax_error"]
    page, markdown, _ = _page(tmp_path, record)
    listed = _fix_first_html(page)
    assert listed.count("<li>") == 1 and "href=" not in listed
    assert "Nothing was graded:</strong> P1_astar.py has a syntax error" in listed
    assert f"All {len(record.tests)} tests failed for that reason" in listed
    assert "1. **Nothing was graded:** P1_astar.py has a syntax error" in markdown


def _order_in_html(page: str, stub: str) -> list[tuple[str, bool]]:
    """(test name, shown open) of a stub's section, in page order."""
    section = page.split(f'<section id="stub-{stub}">', 1)[1].split("</section>", 1)[0]
    return [(name, bool(is_open)) for name, is_open in re.findall(
        r'<details class="test (?:pass|fail)" id="([^"]+)"( open)?>', section)]


def test_failures_come_first_open_and_passes_are_folded(tmp_path, records):
    record = records["bfs_order"]  # fails solve.replay_8connected, third in the rubric
    page, markdown, _ = _page(tmp_path, record)
    tests = [t for t in record.tests if t.stub == "solve"]
    failed = [t.name for t in tests if t.score < t.max_score]
    passed = [t.name for t in tests if t.score >= t.max_score]
    assert failed + passed != [t.name for t in tests]  # the page does reorder
    expected = [(name, True) for name in failed] + [(name, False) for name in passed]
    assert _order_in_html(page, "solve") == expected
    headings = re.findall(r"^### (?:PASS|FAIL) `(solve\.[^`]+)`", markdown, re.M)
    assert headings == failed + passed
    assert "<script" not in page


def test_the_stub_scores_are_the_records_subtotals(records):
    from autograder.feedback.report import stub_rows

    record = records["bfs_order"]
    moved = dataclasses.replace(record, subtotals={**record.subtotals, "solve": 1.5})
    solve = next(row for row in stub_rows(moved) if row["stub"] == "solve")
    assert solve == {"stub": "solve", "score": 1.5, "max": record.max_of("solve")}
