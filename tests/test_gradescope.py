"""The Gradescope bundle: its layout, and run_autograder on a fake /autograder."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from autograder.gradescope.bundle import build_bundle
from autograder.gradescope.wheel import wheel_name

REFERENCE = Path(__file__).resolve().parents[1] / "solutions" / "P1_astar.py"


@pytest.fixture(scope="module")
def bundle(tmp_path_factory) -> Path:
    """The bundle, unpacked as Gradescope unpacks it into /autograder/source."""
    folder = tmp_path_factory.mktemp("bundle")
    build_bundle(folder / "autograder.zip")
    source = folder / "source"
    with zipfile.ZipFile(folder / "autograder.zip") as archive:
        for info in archive.infolist():
            target = source / info.filename
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(archive.read(info))
            target.chmod(info.external_attr >> 16 & 0o777)
    return source


def fake_autograder(root: Path, files: dict[str, bytes]) -> Path:
    for name, data in files.items():
        (root / "submission" / name).parent.mkdir(parents=True, exist_ok=True)
        (root / "submission" / name).write_bytes(data)
    (root / "submission").mkdir(parents=True, exist_ok=True)
    (root / "results").mkdir(parents=True, exist_ok=True)
    return root


def run_autograder(bundle: Path, root: Path, python: str = sys.executable) -> dict:
    env = {**os.environ, "ASTAR_KIT_AUTOGRADER_ROOT": str(root), "ASTAR_KIT_PYTHON": python}
    subprocess.run([str(bundle / "run_autograder")], env=env, check=True, timeout=300,
                   capture_output=True)
    return json.loads((root / "results" / "results.json").read_text())


def check_schema(results: dict) -> None:
    """What Gradescope reads from results.json."""
    assert isinstance(results["score"], float | int)
    for test in results["tests"]:
        assert isinstance(test["name"], str) and isinstance(test["output"], str)
        assert 0 <= test["score"] <= test["max_score"]
        assert test["tags"] and isinstance(test["tags"], list)
    assert results["score"] == pytest.approx(sum(t["score"] for t in results["tests"]))


def test_bundle_layout(bundle):
    names = sorted(p.relative_to(bundle).as_posix() for p in bundle.rglob("*") if p.is_file())
    assert names == sorted(["setup.sh", "run_autograder", wheel_name()])
    for script in ("setup.sh", "run_autograder"):
        assert os.access(bundle / script, os.X_OK)
        assert (bundle / script).read_text().startswith("#!/usr/bin/env bash")
    with zipfile.ZipFile(bundle / wheel_name()) as wheel:
        inside = set(wheel.namelist())
    for needed in ("autograder/judge/rubric.py", "autograder/judge/rubric.toml",
                   "autograder/probe/session.py",
                   "autograder/probe/confinement/confine.py", "autograder/limits.py",
                   "autograder/resources/given/P1_astar.py",
                   "autograder/resources/canonical/is_free.py",
                   "autograder/grade/templates/summary.html.j2",
                   "astar_kit-0.1.0.dist-info/RECORD"):
        assert needed in inside, needed
    assert not any("__pycache__" in name for name in inside)


def test_run_autograder_finds_a_nested_submission(bundle, tmp_path):
    root = fake_autograder(tmp_path, {"hw2/code/P1_astar.py": REFERENCE.read_bytes(),
                                      "hw2/notes.txt": b"hi"})
    results = run_autograder(bundle, root)
    check_schema(results)
    assert results["score"] == 100
    assert {t["tags"][0] for t in results["tests"]} == {
        "is_free", "distance", "get_neighbors", "solve", "integration"}


def test_run_autograder_without_a_file_still_writes_results(bundle, tmp_path):
    root = fake_autograder(tmp_path, {"astar.py": b"print('wrong name')\n"})
    results = run_autograder(bundle, root)
    check_schema(results)
    assert results["score"] == 0 and "no P1_astar.py" in results["output"]


def test_setup_sh_installs_the_wheel_offline(bundle, tmp_path):
    """setup.sh into a fresh venv (dependencies borrowed from this one), then a grading."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_path("
                           "'purelib'))"], capture_output=True, text=True, check=True)
    # A plain path entry: this venv's packages (numpy...) but not its editable kit.
    (Path(site.stdout.strip()) / "deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    env = {**os.environ, "ASTAR_KIT_PYTHON": str(python), "PIP_NO_INDEX": "1",
           "PIP_NO_DEPS": "1"}
    setup = subprocess.run(["bash", str(bundle / "setup.sh")], env=env, capture_output=True,
                           text=True, timeout=300)
    assert setup.returncode == 0, setup.stderr
    where = subprocess.run([str(python), "-c", "import autograder; print(autograder.__file__)"],
                           capture_output=True, text=True, check=True, cwd=tmp_path)
    assert where.stdout.startswith(str(venv))
    root = fake_autograder(tmp_path / "autograder", {"P1_astar-1.py": REFERENCE.read_bytes()})
    results = run_autograder(bundle, root, python=str(python))
    check_schema(results)
    assert results["score"] == 100


def test_a_bundle_with_the_course_secret_grades_each_file_on_its_own_worlds(tmp_path):
    source = tmp_path / "source"
    names = build_bundle(tmp_path / "autograder.zip", secret=b"course secret")
    assert "course-secret" in names
    with zipfile.ZipFile(tmp_path / "autograder.zip") as archive:
        assert archive.getinfo("course-secret").external_attr >> 16 & 0o777 == 0o600
        archive.extractall(source)
    for script in ("run_autograder", "setup.sh"):
        (source / script).chmod(0o755)
    skeleton = (REFERENCE.parents[1] / "assignment" / "P1_astar.py").read_bytes()
    seeded = run_autograder(source, fake_autograder(tmp_path / "a", {"P1_astar.py": skeleton}))
    (source / "course-secret").unlink()
    fixed = run_autograder(source, fake_autograder(tmp_path / "b", {"P1_astar.py": skeleton}))
    inside = [t["output"] for t in fixed["tests"] if t["name"] == "is_free.inside"][0]
    moved = [t["output"] for t in seeded["tests"] if t["name"] == "is_free.inside"][0]
    assert "`is_free((1, 1))`" in inside and "`is_free((1, 1))`" not in moved
    assert seeded["score"] == fixed["score"] == 0
