"""The similarity report's two rates, on files whose history is known.

- False flags: pairs of correct solutions written independently of each
  other. The four files here were written apart from the reference; the
  corpus's correct variants are patches of the reference (one family), and
  its two files built on HW2's original skeleton share the reference's
  solve (a family of their own that is not independent of the reference
  either). Every pair across the independent files and those families counts.
- Detection: each independent solution and the reference, disguised in each
  way of ``copies.COPIES``, against its source; plus the hand-made copy.

``tests/test_similarity.py`` asserts the numbers, ``benchmarks/similarity.py``
prints them, ``docs/instructor-grading.md`` quotes them.
"""

from __future__ import annotations

from itertools import combinations

from corpus.materialize import source_of
from corpus.variants import REFERENCE, VARIANTS

from autograder.grade.similarity import Report, find_similar
from autograder.grade.similarity_report import skeleton_source

from .copies import COPIES, HAND_MADE_COPY, INDEPENDENT

HW2_FAMILY = ("hw2_original_skeleton", "hw2_skeleton_own_attribute")


def correct_files() -> dict[str, tuple[str, str]]:
    """Every correct file, by name: (family, text)."""
    files = {p.stem: (p.stem, p.read_text()) for p in INDEPENDENT}
    files["reference"] = ("reference", REFERENCE.read_text())
    for name, variant in VARIANTS.items():
        if variant.kind == "correct":
            family = "hw2" if name in HW2_FAMILY else "reference"
            files[f"corpus_{name}"] = (family, source_of(name))
    return files


def independent_pairs(files: dict[str, tuple[str, str]]) -> set[frozenset[str]]:
    """The pairs written independently: an independent file and any file of another family."""
    mine = {p.stem for p in INDEPENDENT}
    return {frozenset((a, b)) for a, b in combinations(sorted(files), 2)
            if files[a][0] != files[b][0] and (a in mine or b in mine)}


def copies() -> dict[str, tuple[str, str]]:
    """Disguised copies, by name: (the name of their source, text)."""
    sources = {p.stem: p.read_text() for p in INDEPENDENT}
    sources["reference"] = REFERENCE.read_text()
    made = {f"{base}~{kind}": (base, disguise(text))
            for base, text in sources.items() for kind, disguise in COPIES.items()}
    made["copy_of_independent_heapq"] = ("independent_heapq", HAND_MADE_COPY.read_text())
    return made


def flagged(report: Report) -> set[frozenset[str]]:
    """The pairs a report flags (strong ones: weak pairs need traces)."""
    return {frozenset((p.a, p.b)) for p in report.pairs if p.strength == "strong"}


def false_flags() -> tuple[set[frozenset[str]], set[frozenset[str]]]:
    """(the independent pairs flagged, all independent pairs), correct files only."""
    files = correct_files()
    report = find_similar({n: text.encode() for n, (_, text) in files.items()},
                          skeleton_source())
    pairs = independent_pairs(files)
    return flagged(report) & pairs, pairs


def detections() -> tuple[set[frozenset[str]], set[frozenset[str]]]:
    """(the copy-source pairs flagged, all copy-source pairs).

    Each copy is compared in a class of its own source and the independent
    files, so a copy is found against its source and not by way of a sibling.
    """
    sources = {p.stem: p.read_text() for p in INDEPENDENT}
    sources["reference"] = REFERENCE.read_text()
    found, wanted = set(), set()
    for name, (base, text) in sorted(copies().items()):
        report = find_similar({**{n: t.encode() for n, t in sources.items()},
                               name: text.encode()}, skeleton_source())
        wanted.add(frozenset((name, base)))
        found |= flagged(report) & {frozenset((name, base))}
    return found, wanted


def margins() -> tuple[float, float]:
    """(the highest score of an independent pair, the lowest of a copy and its source)."""
    files = correct_files()
    independent = find_similar({n: text.encode() for n, (_, text) in files.items()},
                               skeleton_source(), all_pairs=True, keep_scores=True)
    pairs = independent_pairs(files)
    highest = max(score for pair, score in independent.scores.items() if pair in pairs)
    lowest = 1.0
    sources = {p.stem: p.read_text() for p in INDEPENDENT}
    sources["reference"] = REFERENCE.read_text()
    for name, (base, text) in sorted(copies().items()):
        report = find_similar({base: sources[base].encode(), name: text.encode()},
                              skeleton_source(), all_pairs=True, keep_scores=True)
        lowest = min(lowest, report.scores[frozenset((base, name))])
    return highest, lowest
