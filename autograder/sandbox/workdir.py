"""A fresh working directory for each probe process."""

from __future__ import annotations

import shutil
import tempfile
from importlib import resources
from pathlib import Path

SUBMISSION = "P1_astar.py"
GIVEN = "astar_kit_given.py"


def resource_path(*parts: str) -> Path:
    """Return the path of a file shipped in ``autograder/resources``."""
    return Path(str(resources.files("autograder").joinpath("resources", *parts)))


def make_workdir(submission: bytes) -> Path:
    """Create a directory holding only the submission and what it needs.

    It holds the student's ``P1_astar.py``, the kit's ``utils.py`` (students
    rarely hand theirs in, and theirs must not change the helpers) and the
    kit's given code under a name the student does not import.
    """
    path = Path(tempfile.mkdtemp(prefix="astar-sandbox-"))
    (path / SUBMISSION).write_bytes(submission)
    shutil.copyfile(resource_path("given", "utils.py"), path / "utils.py")
    shutil.copyfile(resource_path("given", "P1_astar.py"), path / GIVEN)
    return path


def remove_workdir(path: Path) -> None:
    """Delete a working directory and everything the run left in it."""
    shutil.rmtree(path, ignore_errors=True)
