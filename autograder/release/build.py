"""The release build: which files it makes from ``solutions/``, and writing them.

The build is planned in memory first (:func:`plan_release` returns every
output path with its bytes), so that writing (:func:`write_plan`) and checking
(:func:`stale_outputs`) are two ways of using the same plan: ``--check`` can
never disagree with what a build would write.

Outputs
-------
``<out>/P1_astar.py``
    The reference with each solution region replaced by a stub.
``<out>/LESSON.md``
    The source's page with its lesson tables filled in from the judge's
    transcription of the lesson (:mod:`.lesson_page`).
``<out>/<every other file of the source>``
    Copied byte for byte.
``<resources>/given/P1_astar.py``, ``<resources>/given/utils.py``
    The released skeleton and helpers: the grader's canonical given code.
``<resources>/canonical/<stub>.py``
    One reference stub as a module-level function, for each stub of
    :data:`CANONICAL`; never ``solve``.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from autograder.assignment import CALL_STUBS, FILENAME, STUBS

from . import leaks, lesson_page, markers

STUBBED = FILENAME
HELPERS = "utils.py"
# Release files rendered from their source text rather than copied.
RENDERED = {"LESSON.md": lesson_page.render}
# The grader grades one stub with the kit's versions of the others. solve is
# never among them: the reference search must not leave the repo.
CANONICAL = CALL_STUBS
# Left behind by running the code; never part of a release (nor are dot-files).
IGNORED_DIRS = frozenset({"__pycache__"})
IGNORED_SUFFIXES = (".pyc", ".pyo")
# Solution lines at least this long are looked for inside other lines as well.


class ReleaseError(Exception):
    """The source folder cannot be turned into a release."""


@dataclass(frozen=True)
class Layout:
    """Where the build reads and writes.

    Attributes
    ----------
    source : Path
        The master copy (``solutions/``).
    out : Path
        The student release (``assignment/``).
    resources : Path
        The grader's resources (``autograder/resources/``); the build owns
        its ``given/`` and ``canonical/`` folders only.
    """

    source: Path
    out: Path
    resources: Path

    def managed_dirs(self) -> tuple[Path, ...]:
        """Return the folders whose whole content the build decides."""
        return (self.out, self.resources / "given", self.resources / "canonical")


Plan = dict[Path, bytes]


def plan_release(layout: Layout) -> Plan:
    """Return every output file of the release build with its content.

    Raises
    ------
    ReleaseError
        If the source folder or one of its required files is missing, an
        output folder overlaps the source, a release file would carry a
        solution marker or line, or the stubs differ from the assignment's four.
    markers.MarkerError
        If the markers of ``P1_astar.py`` are malformed.
    """
    _reject_overlap(layout)
    sources = source_files(layout.source)
    for required in (STUBBED, HELPERS):
        if Path(required) not in sources:
            raise ReleaseError(f"{layout.source / required} is missing")
    name = str(layout.source / STUBBED)
    reference = _text(layout.source / STUBBED)
    _require_the_four_stubs(reference, name)
    skeleton = markers.stub_source(reference, name).encode("utf-8")

    plan = _student_files(layout, sources, skeleton)
    _reject_leaks(plan, markers.secret_lines(reference, name))
    plan.update(_grader_files(layout, reference, name, skeleton, plan[layout.out / HELPERS]))
    return plan


def _student_files(layout: Layout, sources: list[Path], skeleton: bytes) -> Plan:
    return {layout.out / relative: _student_file(layout, relative, skeleton)
            for relative in sources}


def _student_file(layout: Layout, relative: Path, skeleton: bytes) -> bytes:
    if relative == Path(STUBBED):
        return skeleton
    render = RENDERED.get(relative.as_posix())
    if render is None:
        return (layout.source / relative).read_bytes()
    try:
        return render(_text(layout.source / relative), str(layout.source / relative)).encode()
    except lesson_page.TemplateError as error:
        raise ReleaseError(str(error)) from error


def _grader_files(layout: Layout, reference: str, name: str, skeleton: bytes,
                  helpers: bytes) -> Plan:
    given, canonical = layout.resources / "given", layout.resources / "canonical"
    plan = {given / STUBBED: skeleton, given / HELPERS: helpers}
    for stub in CANONICAL:
        function = markers.extract_function(reference, name, stub)
        plan[canonical / f"{stub}.py"] = function.encode("utf-8")
    return plan


def _reject_overlap(layout: Layout) -> None:
    # Building into the master copy would overwrite the reference with stubs.
    source = layout.source.resolve()
    for folder in layout.managed_dirs():
        target = folder.resolve()
        if target == source or source in target.parents or target in source.parents:
            raise ReleaseError(f"{folder} overlaps the source folder {layout.source}: "
                               "the build would overwrite the master copy")


def source_files(folder: Path) -> list[Path]:
    """Return the files of ``folder`` that belong in a release, relative and sorted.

    Raises
    ------
    ReleaseError
        If ``folder`` is not a directory.
    """
    if not folder.is_dir():
        raise ReleaseError(f"no source folder {folder}/ (run from the repo root or pass --source)")
    return sorted(path.relative_to(folder) for path in _walk(folder))


def _walk(folder: Path):
    for path in folder.rglob("*"):
        relative = path.relative_to(folder)
        if path.is_file() and not _ignored(relative):
            yield path


def _ignored(relative: Path) -> bool:
    # Dot-files are editor swap files, .DS_Store and the like (and the build's
    # own temporary files): never part of a release.
    return (
        any(part in IGNORED_DIRS or part.startswith(".") for part in relative.parts)
        or relative.suffix in IGNORED_SUFFIXES
    )


def _text(path: Path) -> str:
    # newline="" keeps \r\n as it is, so that unmarked bytes survive unchanged.
    with open(path, encoding="utf-8", newline="") as handle:
        return handle.read()


def _require_the_four_stubs(reference: str, name: str) -> None:
    methods = [region.method for region in markers.find_regions(reference, name)]
    if sorted(methods) != sorted(STUBS):
        raise ReleaseError(f"{name}: the solution regions are in {methods or 'no method'}; "
                           f"the assignment's stubs are {list(STUBS)}")


def _reject_leaks(plan: Plan, secret: set[str]) -> None:
    """Raise ReleaseError if a planned file holds a marker or a solution line."""
    files = {str(path): content for path, content in plan.items()}
    found = leaks.scan(files, leaks.Secrets(frozenset(secret)))
    if found:
        leak = found[0]
        what = ("a solution marker" if leak.kind == "marker"
                else f"a line of the reference solution, {leak.text!r},")
        raise ReleaseError(f"{leak.path}: {leak.where}: {what} would ship to students")


def stale_outputs(plan: Plan, layout: Layout) -> list[str]:
    """Return one line for each output that differs from ``plan`` on disk.

    A file is stale if it is missing, has other bytes, or sits in a folder
    the build owns without being part of the plan.
    """
    problems = []
    for path, content in sorted(plan.items()):
        if not path.is_file():
            problems.append(f"{path} is missing")
        elif path.read_bytes() != content:
            problems.append(f"{path} differs from a fresh build")
    problems.extend(f"{path} is not produced by the build" for path in extra_files(plan, layout))
    return problems


def extra_files(plan: Plan, layout: Layout) -> list[Path]:
    """Return the files in the build's folders that the plan does not make."""
    extras = []
    for folder in layout.managed_dirs():
        if folder.is_dir():
            extras.extend(path for path in _walk(folder) if path not in plan)
    return sorted(extras)


def write_plan(plan: Plan) -> list[Path]:
    """Write each planned file whose content changed; return those written.

    Each file is replaced atomically, so an interrupted build never leaves a
    half-written skeleton behind.
    """
    written = []
    for path, content in sorted(plan.items()):
        if path.is_file() and path.read_bytes() == content:
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        _replace(path, content)
        written.append(path)
    return written


def _replace(path: Path, content: bytes) -> None:
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(content)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise
