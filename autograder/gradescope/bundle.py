"""Build the autograder zip Gradescope expects.

Layout of the zip (Gradescope reads ``setup.sh`` and ``run_autograder`` at
its root)::

    setup.sh                        installs the wheel (and wheels/, if any)
    run_autograder                  grades /autograder/submission
    astar_kit-<version>-py3-none-any.whl   the engine, the rubric and its hidden cases
    course-secret                   optional: places each submission's hidden worlds
    wheels/*.whl                    optional: dependency wheels for an offline install
"""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

import jinja2

import autograder

from .wheel import DATE, build_wheel, wheel_name

SCRIPTS = ("setup.sh", "run_autograder")


def build_bundle(out: Path, wheelhouse: Path | None = None,
                 secret: bytes | None = None, rubric: bytes | None = None) -> list[str]:
    """Write the autograder zip to ``out``; return the names it holds.

    Parameters
    ----------
    out : Path
        The zip to write (replaced if it exists).
    wheelhouse : Path, optional
        A folder of dependency wheels (``pip download astar-kit-deps -d DIR``)
        to ship under ``wheels/``, so that setup.sh installs offline.
    secret : bytes, optional
        The course secret (``judge/placement.py``): with it, every submission
        is graded on hidden worlds of its own, as ``astar-kit grade`` does.
        The bundle stays private to the course staff, and no result shows it.
    rubric : bytes, optional
        An instructor's rubric file (``judge/rubric_file.py``), already
        checked, shipped as ``rubric.toml`` and put in force when grading.
    """
    with tempfile.TemporaryDirectory() as scratch:
        wheel = build_wheel(Path(scratch))
        members = [(name, render(name).encode(), 0o755) for name in SCRIPTS]
        members.append((wheel.name, wheel.read_bytes(), 0o644))
        if secret is not None:
            members.append(("course-secret", secret + b"\n", 0o600))
        if rubric is not None:
            members.append(("rubric.toml", rubric, 0o644))
        for dependency in sorted(wheelhouse.glob("*.whl")) if wheelhouse else ():
            members.append((f"wheels/{dependency.name}", dependency.read_bytes(), 0o644))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as bundle:
        for name, data, mode in members:
            entry = zipfile.ZipInfo(name, DATE)
            entry.external_attr = (0o100000 | mode) << 16  # a regular file, with its mode
            entry.compress_type = zipfile.ZIP_DEFLATED
            bundle.writestr(entry, data)
    tmp.replace(out)
    return [name for name, _, _ in members]


def render(script: str) -> str:
    """The text of ``setup.sh`` or ``run_autograder`` for this version of the kit."""
    env = jinja2.Environment(loader=jinja2.PackageLoader("autograder.gradescope", "templates"),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return env.get_template(f"{script}.j2").render(version=autograder.__version__,
                                                   wheel=wheel_name())
