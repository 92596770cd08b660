"""Write ``examples/sample_class/``: the bundled class the README grades.

    python examples/make_sample_class.py

Each student folder is a copy of a file of the repo (the reference, the
released skeleton) or of a variant of the test corpus (``tests/corpus``);
``tests/test_sample_class.py`` checks that every committed file still equals
its source, so run this again after changing one of them.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CLASS = REPO / "examples" / "sample_class"

# student folder -> (file name in the folder, where its text comes from):
# "file:<repo path>" or "corpus:<variant name>".
SOURCES = {
    "reference": ("P1_astar.py", "file:solutions/P1_astar.py"),
    "heapq_lazy": ("P1_astar.py", "corpus:heapq_lazy"),
    "skeleton": ("P1_astar.py", "file:assignment/P1_astar.py"),
    "manhattan_heuristic": ("P1_astar.py", "corpus:manhattan_heuristic"),
    "dijkstra": ("P1_astar.py", "corpus:dijkstra"),
    "greedy": ("P1_astar.py", "corpus:greedy"),
    "parent_not_updated": ("P1_astar.py", "corpus:parent_not_updated"),
    "path_reversed": ("P1_astar.py", "corpus:path_reversed"),
    "exclusive_bounds": ("P1_astar.py", "corpus:exclusive_bounds"),
    "syntax_error": ("P1_astar.py", "corpus:syntax_error"),
    "hangs_at_import": ("P1_astar.py", "corpus:import_loop"),
    # Handed in under the wrong name: graded all the same (the file defines
    # class AStar), with a note.
    "misnamed_file": ("astar_solution.py", "file:solutions/P1_astar.py"),
    # Only notes, no code: the grader finds nothing to grade here.
    "notes_only": ("notes.txt", "text:I could not get solve() to work, sorry.\n"),
}


def source_text(source: str) -> str:
    """The text a SOURCES entry points at."""
    kind, _, name = source.partition(":")
    if kind == "text":
        return name
    if kind == "file":
        return (REPO / name).read_text()
    sys.path.insert(0, str(REPO / "tests"))
    from corpus.materialize import source_of

    return source_of(name)


def main() -> int:
    if CLASS.exists():
        shutil.rmtree(CLASS)
    for student, (filename, source) in SOURCES.items():
        folder = CLASS / student
        folder.mkdir(parents=True)
        (folder / filename).write_text(source_text(source))
        print(f"{folder.relative_to(REPO)}/{filename}  <- {source}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
