"""The bundled sample class cannot drift from the files it copies."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from autograder.grade.discover import discover

REPO = Path(__file__).resolve().parents[1]
CLASS = REPO / "examples" / "sample_class"


def _maker():
    spec = importlib.util.spec_from_file_location("make_sample_class",
                                                  REPO / "examples" / "make_sample_class.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MAKER = _maker()


@pytest.mark.parametrize("student", sorted(MAKER.SOURCES))
def test_each_file_equals_its_source(student):
    filename, source = MAKER.SOURCES[student]
    files = sorted(p.name for p in (CLASS / student).iterdir())
    assert files == [filename], f"{student}: run python examples/make_sample_class.py"
    assert (CLASS / student / filename).read_text() == MAKER.source_text(source), (
        f"{student} differs from {source}: run python examples/make_sample_class.py")


def test_no_student_without_a_source():
    assert sorted(p.name for p in CLASS.iterdir()) == sorted(MAKER.SOURCES)


def test_the_class_has_what_the_readme_promises():
    found = {s.student: s for s in discover([str(CLASS)]).submissions}
    assert len(found) == len(MAKER.SOURCES) >= 10
    assert found["misnamed_file"].path.name == "astar_solution.py"
    assert "defines class AStar" in found["misnamed_file"].note
    assert found["notes_only"].path is None
    assert all(s.path is not None for name, s in found.items() if name != "notes_only")
    kinds = {source for _, source in MAKER.SOURCES.values()}
    assert {"file:solutions/P1_astar.py", "file:assignment/P1_astar.py",
            "corpus:syntax_error", "corpus:import_loop"} <= kinds
