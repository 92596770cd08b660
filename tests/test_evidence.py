"""The declared evidence keys: a reader's key that no check writes is caught.

The corpus test (``test_grading_corpus.py``) runs ``unwritten`` on the
evidence of every sample submission; these tests show what it reports.
"""

from __future__ import annotations

import pytest

from autograder.judge import evidence
from autograder.judge.evidence import declare, unwritten


@pytest.fixture
def readers(monkeypatch):
    """A registry of its own, so that a fake declaration does not reach the corpus test."""
    monkeypatch.setattr(evidence, "READERS", {})
    return evidence.READERS


def test_a_declared_key_nobody_writes_is_reported_with_its_reader(readers):
    declare("a.picture", {"world", "path"})
    declare("a.typo", {"wrold"})
    written = [{"world": "hw2_simple", "path": None}, {"replay": "illegal_pop"}]
    assert unwritten(readers, written) == {"a.typo": ["wrold"]}


def test_every_key_written_somewhere_reports_nothing(readers):
    declare("a.reader", {"state", "step"})
    assert unwritten(readers, [{"state": [1.0, 2.0]}, {"step": 3}]) == {}


def test_no_evidence_at_all_reports_every_declared_key(readers):
    keys = declare("a.reader", ["b", "a"])
    assert keys == frozenset({"a", "b"})
    assert unwritten(readers, []) == {"a.reader": ["a", "b"]}


def test_the_readers_of_evidence_declare_their_keys():
    from autograder.feedback import report
    from autograder.grade import similarity
    from autograder.judge import engine
    from autograder.judge.checks import diagnose_solve

    for module in (report, similarity, engine, diagnose_solve):
        assert evidence.READERS[module.__name__] == module.EVIDENCE_READ
        assert module.EVIDENCE_READ
