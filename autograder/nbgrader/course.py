"""``astar-kit nbgrader init``: write an nbgrader course for the homework.

The course is planned in memory (:func:`plan_course` returns every file
with its bytes), checked, then written, in small steps:

1. :func:`read_release` takes the student release that ``astar-kit
   release`` built (``assignment/``): the stubbed ``P1_astar.py``, never
   the reference in ``solutions/``, because nbgrader copies every
   non-notebook file of ``source/`` into the release verbatim;
2. :func:`driver_notebook` appends the autograded cells (:mod:`.cells`) to
   the release's notebook, with the points of the course's rubric file
   when one is given (copied to the course as ``rubric.toml``);
3. :func:`config_text` renders ``nbgrader_config.py``;
4. :func:`plan_course` refuses a plan whose student files leak (:mod:`.leaks`);
5. :func:`write_course` writes it, refusing to replace existing work unless
   forced.

The notebook's worlds are written in its cells and drawn by ``utils.py``;
it reads no map file, so the course needs none of ``maps/``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import nbformat

from autograder.judge.rubric import all_tests
from autograder.judge.rubric_file import RUBRIC_ENV, RubricError, applied, read_settings
from autograder.release.build import source_files

from . import leaks
from .cells import (
    COURSE_RUBRIC,
    DRIVER_TIMEOUT,
    EXECUTE_TIMEOUT,
    NOTEBOOK,
    SUBMISSION,
    GradeCell,
    grade_cells,
    notebook_cell,
    section_intro,
)
from .templating import render

REPO = Path(__file__).resolve().parents[2]
DEFAULT_RELEASE = REPO / "assignment"
DEFAULT_SOLUTION = REPO / "solutions" / SUBMISSION
CONFIG = "nbgrader_config.py"
# The first line of a config this command wrote; a config without it is
# the instructor's and is never replaced without --force.
CONFIG_MARK = "# nbgrader configuration of the A* homework course"
NBGRADER_VERSION = "0.9.6"  # pinned in pyproject.toml; the version these files are tested with


class CourseError(Exception):
    """The course cannot be written as asked."""


@dataclass(frozen=True)
class CourseSpec:
    """What ``init`` writes.

    Attributes
    ----------
    root : Path
        The course folder (nbgrader's ``CourseDirectory.root``).
    assignment : str
        The assignment id (the folder under ``source/``).
    course_id : str
        nbgrader's ``CourseDirectory.course_id``.
    exchange : Path
        nbgrader's ``Exchange.root``.
    release : Path
        The student release to take the files from.
    same_user : bool
        Whether all students submit as one OS user (turns off collect's
        owner check).
    rubric : Path or None
        An instructor's rubric file (``astar-kit rubric --init``): copied to
        the course as ``rubric.toml``, and the graded cells carry its points.
    """

    root: Path
    assignment: str
    course_id: str
    exchange: Path
    release: Path
    same_user: bool = False
    rubric: Path | None = None

    @property
    def source(self) -> Path:
        return self.root / "source" / self.assignment


def read_release(release: Path) -> dict[str, bytes]:
    """Return the files of the student release (relative POSIX name -> bytes).

    Raises
    ------
    CourseError
        If the folder, its notebook or its ``P1_astar.py`` is missing.
    """
    if not release.is_dir():
        raise CourseError(f"no student release at {release}/: build it with `astar-kit "
                          "release` or pass --release")
    files = {path.as_posix(): (release / path).read_bytes() for path in source_files(release)}
    for required in (NOTEBOOK, SUBMISSION):
        if required not in files:
            raise CourseError(f"{release / required} is missing from the student release")
    return files


def driver_notebook(release_notebook: bytes, cells: tuple[GradeCell, ...] | None = None
                    ) -> bytes:
    """Return the release's notebook with the autograded section appended.

    ``cells`` are the graded cells (default: those of the rubric in force).
    Outputs are cleared and any nbgrader metadata already in the notebook
    is dropped: only the kit's cells are graded.
    """
    cells = grade_cells() if cells is None else cells
    notebook = nbformat.reads(release_notebook.decode("utf-8"), as_version=4)
    for cell in notebook.cells:
        cell.metadata.pop("nbgrader", None)
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    notebook.cells.append(section_intro(cells))
    notebook.cells.extend(notebook_cell(cell) for cell in cells)
    nbformat.validate(notebook)
    return (nbformat.writes(notebook) + "\n").encode("utf-8")


def config_text(spec: CourseSpec) -> str:
    """Return the course's ``nbgrader_config.py``."""
    return render("nbgrader_config.py.j2", course_id=spec.course_id, rubric=COURSE_RUBRIC,
                  rubric_env=RUBRIC_ENV,
                  exchange=str(spec.exchange.resolve()), same_user=spec.same_user,
                  submission=SUBMISSION, execute_timeout=EXECUTE_TIMEOUT,
                  driver_timeout=DRIVER_TIMEOUT,
                  nbgrader_version=NBGRADER_VERSION)


def plan_course(spec: CourseSpec, solution: Path | None = DEFAULT_SOLUTION) -> dict[Path, bytes]:
    """Return every file of the course with its content.

    Parameters
    ----------
    spec : CourseSpec
        The course to write.
    solution : Path, optional
        The reference ``P1_astar.py``; when it exists, the student files are
        checked against its solution lines before anything is planned.

    Raises
    ------
    CourseError
        If the release is missing a file or its files leak a solution.
    """
    release = read_release(spec.release)
    student = {name: content for name, content in release.items() if name != NOTEBOOK}
    student[NOTEBOOK] = driver_notebook(release[NOTEBOOK], grade_cells(_rubric_tests(spec)))
    _reject_leaks(student, solution)
    plan = {spec.source / name: content for name, content in student.items()}
    plan[spec.root / CONFIG] = config_text(spec).encode("utf-8")
    if spec.rubric is not None:
        plan[spec.root / COURSE_RUBRIC] = spec.rubric.read_bytes()
    return plan


def _rubric_tests(spec: CourseSpec):
    """The tests the course grades: the kit's, weighed by the course's rubric file if any.

    Raises
    ------
    CourseError
        If the rubric file cannot be used (the message names its line).
    """
    if spec.rubric is None:
        return all_tests()
    try:
        return applied(all_tests(), read_settings(spec.rubric, all_tests()))
    except RubricError as error:
        raise CourseError(str(error)) from None


def _reject_leaks(student: dict[str, bytes], solution: Path | None) -> None:
    # The release build already refuses leaks; checking again here means a
    # stale or hand-edited assignment/ can never become an nbgrader source.
    solution_lines = leaks.solution_secrets(solution) if solution and solution.is_file() else []
    found = leaks.scan(student, leaks.Secrets(frozenset(solution_lines), frozenset()))
    # The driver notebook's own hidden-test markers are expected here:
    # generate_assignment removes them, and verify-release checks that.
    found = [leak for leak in found if not (leak.path == NOTEBOOK and leak.kind == "marker"
                                            and "HIDDEN" in leak.text.upper())]
    if found:
        raise CourseError("the student release leaks; it must not become an nbgrader "
                          "source:\n" + "\n".join(f"  {leak}" for leak in found))


def write_course(spec: CourseSpec, plan: dict[Path, bytes], force: bool) -> list[str]:
    """Write ``plan``; return notes for the instructor.

    An existing ``source/<assignment>/`` is replaced only with ``force``. An
    existing config written by this command is kept (it already covers
    every assignment under ``source/``); one written by anyone else is
    replaced only with ``force``.

    Raises
    ------
    CourseError
        If writing would replace work without ``force``.
    """
    notes = []
    config = spec.root / CONFIG
    if config.exists() and not force:
        if not config.read_text(encoding="utf-8", errors="replace").startswith(CONFIG_MARK):
            raise CourseError(f"{config} exists and was not written by astar-kit: pass "
                              "--force to replace it, or add the settings of "
                              "docs/nbgrader.md to it")
        plan = {path: content for path, content in plan.items() if path != config}
        notes.append(f"kept the existing {config} (pass --force to rewrite it)")
    if spec.source.exists() and not force:
        raise CourseError(f"{spec.source} exists: pass --force to replace it")
    if spec.source.exists():
        shutil.rmtree(spec.source)
    kept_rubric = spec.root / COURSE_RUBRIC
    if spec.rubric is None and kept_rubric.exists():
        # The cells now carry the kit's points; a rubric file left in force
        # would make every command refuse them.
        kept_rubric.unlink()
        notes.append(f"removed {kept_rubric}: the course now grades by the kit's rubric "
                     "(pass --rubric to keep one)")
    for path, content in sorted(plan.items()):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content)
    return notes


def check_alembic() -> str | None:
    """Return why nbgrader could not create the course's gradebook, or None.

    nbgrader's first command in a course creates ``gradebook.db`` and runs
    the ``alembic`` command, found on PATH, to stamp it; without it that
    command fails (generate_assignment: "No such file or directory:
    'alembic'").
    """
    if shutil.which("alembic"):
        return None
    return (f"the `alembic` command is not on PATH; nbgrader needs it to create the gradebook "
            f"(activate the environment, e.g. PATH={Path(sys.executable).parent}:$PATH)")


def check_cell_interpreter(python: str = sys.executable) -> str | None:
    """Return why the graded cells could not run the judge with ``python``, or None.

    The cells start ``python -I -m autograder.nbgrader.run_cell``; ``-I``
    ignores PYTHONPATH, so a kit reachable only through it would score every
    cell 0.
    """
    try:
        probe = subprocess.run([python, "-I", "-c", "import autograder.nbgrader.run_cell"],
                               capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as error:
        return f"{python} could not be started: {error}"
    if probe.returncode != 0:
        last = (probe.stderr.strip().splitlines() or ["no message"])[-1]
        return (f"`{python} -I` cannot import the kit ({last}); install it into the "
                "environment nbgrader runs in (pip install -e .)")
    return None
