"""Per-student feedback pages: every message, decodable pictures, visibility, escaping."""

from __future__ import annotations

import base64
import html
import io
import re
from pathlib import Path

import pytest
from corpus.materialize import source_of
from PIL import Image

from autograder.feedback.report import write_feedback
from autograder.grade.records import grade_one
from autograder.grade.submission import Submission
from autograder.sandbox.limits import Limits
from autograder.sandbox.pool import ServerPool

NAMES = ("reference", "four_connected", "own_tie_break", "bfs_order", "script_injection")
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


def _page(tmp_path: Path, record: dict, visibility: str = "visible") -> tuple[str, str, Path]:
    folder = tmp_path / record["student"]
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
    for test in records[name]["tests"]:
        assert test["name"] in page
        assert _plain(test["output"]) in text, test["name"]
        assert test["output"] in markdown, test["name"]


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
    hidden = [t for t in record["tests"] if t["hidden"] and t["score"] < t["max_score"]]
    assert hidden
    for test in hidden:
        assert test["output"] not in markdown
        assert _plain(test["output"]) not in _visible_text(page)
    assert "shown when grades are published" in page
    assert not (folder / "img").exists() or not any(
        (folder / "img" / f"{t['name']}.png").exists() for t in hidden)


def test_trace_feedback_tells_a_tie_break_from_an_illegal_pop(records):
    by_name = {t["name"]: t for t in records["own_tie_break"]["tests"]}
    assert "legal tie-break" in by_name["solve.trace_astar_4x4"]["output"]
    assert "->" in by_name["solve.trace_astar_4x4"]["output"]  # the first differing row
    bfs = {t["name"]: t for t in records["bfs_order"]["tests"]}
    message = bfs["solve.replay_8connected"]["output"]
    assert "was open with the lower f" in message


def test_student_text_is_escaped(tmp_path, records):
    page, _, _ = _page(tmp_path, records["script_injection"])
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;" in page
