"""The feedback page in a real browser: headless Chromium loads it, draws it, logs nothing.

Chromium comes from the system (Debian's ``chromium``). Without it these
tests skip, except under CI (``CI`` set), where a missing browser fails
them: ``.ci/run`` installs it, so CI cannot pass by skipping.
"""

from __future__ import annotations

import html
import os
import re
import shutil
import signal
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest
from corpus.materialize import source_of
from PIL import Image

from autograder.feedback.report import write_feedback
from autograder.grade.records import grade_one
from autograder.grade.submission import Submission
from autograder.limits import Limits
from autograder.record import GradingRecord
from autograder.sandbox.pool import ServerPool

BUGGY = "four_connected"  # one named misconception, and failures it does not explain
WINDOW = (1280, 2000)
FIX_FIRST_BACKGROUND = (0xFD, 0xF3, 0xF2)  # .fix-first in feedback.html.j2
# Chromium logs each console message (errors and uncaught exceptions included)
# to stderr as "INFO:CONSOLE:1] ..." (older builds: "INFO:CONSOLE(1)] ...").
CONSOLE = re.compile(r"CONSOLE[(:]|Uncaught")
TIMEOUT = 120  # seconds; a first start on a busy machine can take a while


@dataclass
class Visit:
    """What Chromium made of a page."""

    dom: str  # the DOM after loading, serialized
    console: list[str]  # the console lines it logged
    screenshot: Path


@pytest.fixture(scope="module")
def chromium() -> str:
    """The browser's executable; skips without one, but fails under CI."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found:
        return found
    if os.environ.get("CI"):
        pytest.fail("chromium is not installed; CI must install it (.ci/run does)")
    pytest.skip("chromium is not installed (apt-get install chromium)")


@pytest.fixture(scope="module")
def record(tmp_path_factory) -> dict:
    """The record of a buggy corpus submission, graded by the real grader."""
    path = tmp_path_factory.mktemp("submission") / BUGGY / "P1_astar.py"
    path.parent.mkdir()
    path.write_text(source_of(BUGGY))
    with ServerPool(1) as pool:
        return grade_one(Submission(BUGGY, path, str(path)), Limits(), pool.run)


def visit(chromium: str, page: Path, scratch: Path) -> Visit:
    """Load ``page`` in headless Chromium: its DOM, its console lines, a screenshot.

    Parameters
    ----------
    chromium : str
        The browser's executable.
    page : Path
        The HTML file to load.
    scratch : Path
        A folder for the browser's profile and the screenshot.

    Returns
    -------
    Visit
        The serialized DOM, the console lines and the screenshot's path.
    """
    screenshot = scratch / "screenshot.png"
    command = [chromium, "--headless", "--no-sandbox", "--disable-gpu",
               "--disable-background-networking", "--no-first-run",
               f"--user-data-dir={scratch / 'profile'}", "--enable-logging=stderr", "--v=0",
               "--dump-dom", f"--screenshot={screenshot}",
               f"--window-size={WINDOW[0]},{WINDOW[1]}", page.resolve().as_uri()]
    # its own session, so a hung browser is ended with all its helper processes
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    try:
        dom, log = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        pytest.fail(f"chromium did not finish loading {page} in {TIMEOUT} s")
    assert process.returncode == 0, log
    return Visit(dom, [line for line in log.splitlines() if CONSOLE.search(line)], screenshot)


@pytest.fixture(scope="module")
def seen(chromium, record, tmp_path_factory) -> Visit:
    """The buggy submission's feedback page as Chromium loaded it."""
    folder = tmp_path_factory.mktemp("feedback")
    write_feedback(folder, record)
    return visit(chromium, folder / "feedback.html", folder)


def _failing(record: GradingRecord) -> list[str]:
    return [t.name for t in record.tests if not t.passed]


def test_the_loaded_page_opens_with_the_fix_first_list(seen, record):
    assert seen.console == []
    fix_first = seen.dom.split('id="fix-first"', 1)[1].split("</section>", 1)[0]
    assert "<h2>Fix first</h2>" in fix_first
    assert "Only the 4 axis-aligned neighbours" in fix_first
    links = re.findall(r'<a href="#([^"]+)">', fix_first)
    assert sorted(links) == sorted(_failing(record))
    assert seen.dom.index('id="fix-first"') < seen.dom.index("<details")


def test_passes_are_folded_and_failures_open_in_the_browser(seen, record):
    folds = re.findall(r'<details class="test (pass|fail)" id="([^"]+)"( open="?"?)?>', seen.dom)
    assert len(folds) == len(record.tests)
    assert sorted(name for _, name, is_open in folds if is_open) == sorted(_failing(record))
    assert all(kind == "fail" for kind, _, is_open in folds if is_open)


def test_the_page_needs_nothing_but_itself(seen):
    assert "<script" not in seen.dom and "<link" not in seen.dom
    sources = [html.unescape(s) for s in re.findall(r'\ssrc="([^"]*)"', seen.dom)]
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    assert all(h.startswith("#") for h in re.findall(r'\shref="([^"]*)"', seen.dom))


def test_the_screenshot_shows_the_fix_first_box_near_the_top(seen):
    with Image.open(seen.screenshot) as image:
        assert image.format == "PNG" and image.size == WINDOW
        top = image.convert("RGB").crop((0, 0, WINDOW[0], WINDOW[1] // 3))
        colours = {colour for _, colour in top.getcolors(maxcolors=WINDOW[0] * WINDOW[1])}
    assert FIX_FIRST_BACKGROUND in colours


def test_the_console_check_catches_a_script_error(chromium, tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<!DOCTYPE html><html><body><p>broken</p>"
                    "<script>throw new Error('injected-x')</script></body></html>")
    lines = visit(chromium, page, tmp_path).console
    assert any("Uncaught Error: injected-x" in line for line in lines), lines
