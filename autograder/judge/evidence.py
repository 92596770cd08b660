"""The evidence keys each reader of a test's evidence relies on.

A test's ``evidence`` is a plain dict whose keys vary with the check that
wrote it (``judge/verdict.py``, ``judge/paths.py``, ``judge/checks/``), so a
reader that asks for a key under a name no check writes gets None and
silently does nothing (no picture, no misconception, no corroborated
trace). Each reader therefore declares the keys it reads, next to the code
that reads them (``EVIDENCE_READ = declare(__name__, {...})``), and the
corpus test checks that every declared key is written by some check on
some sample submission (``tests/test_grading_corpus.py``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

# Reader (module name) -> the keys it reads; filled as the readers are imported.
READERS: dict[str, frozenset[str]] = {}


def declare(reader: str, keys: Iterable[str]) -> frozenset[str]:
    """Record that ``reader`` reads ``keys`` of a test's evidence; return them.

    Parameters
    ----------
    reader : str
        Who reads them, usually the module's ``__name__``.
    keys : iterable of str
        The evidence keys it reads.

    Returns
    -------
    frozenset of str
        ``keys``, for the reader to keep as its ``EVIDENCE_READ``.
    """
    declared = frozenset(keys)
    READERS[reader] = declared
    return declared


def unwritten(declared: Mapping[str, Iterable[str]],
              evidences: Iterable[Mapping]) -> dict[str, list[str]]:
    """The declared keys that none of ``evidences`` holds, by reader.

    Parameters
    ----------
    declared : mapping of str to iterable of str
        Reader -> the keys it reads (``READERS``).
    evidences : iterable of mapping
        Tests' evidence, as the checks wrote it.

    Returns
    -------
    dict of str to list of str
        Reader -> its keys nobody wrote, sorted; readers with none are left out.
    """
    written: set[str] = set()
    for evidence in evidences:
        written.update(evidence)
    missing = {reader: sorted(set(keys) - written) for reader, keys in declared.items()}
    return {reader: keys for reader, keys in missing.items() if keys}
