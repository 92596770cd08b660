"""pytest setup for the public checks: a plotting backend and an honest summary."""

import os

import pytest

# P1_astar imports pyplot; the checks draw nothing, so never open a window.
os.environ.setdefault("MPLBACKEND", "Agg")

_COLLECTED = pytest.StashKey[int]()


def pytest_collection_finish(session):
    session.config.stash[_COLLECTED] = len(session.items)


# An outer wrapper, so that this comes after pytest's own summaries and just
# before the final "N passed" line.
@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """End the report by saying what passing these checks does and does not mean."""
    yield
    total = config.stash.get(_COLLECTED, 0)
    failed = len(terminalreporter.stats.get("failed", [])) + len(
        terminalreporter.stats.get("error", []))
    terminalreporter.section("public checks")
    if failed:
        terminalreporter.write_line(f"{failed} of the public checks failed: read the messages "
                                    "above, fix, and run pytest again.")
    terminalreporter.write_line(f"These were the {total} public checks only. More checks, "
                                "which you do not see, run when your submission is graded.")
