"""Grading as an ordinary user: the namespaces it still gets, and the warning.

Run as root, the test becomes ``nobody`` for one batch of the sample class.
The interpreter and the kit may live where nobody cannot go (pyenv under a
0700 ``/root``), so the batch runs in a private mount namespace where only
those trees are bound back, as the probes themselves do when they drop
privileges; it then sees the machine as an ordinary user of it would.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from autograder.probe.confinement.confine import user_namespaces_allowed

REPO = Path(__file__).resolve().parents[1]
NOBODY = 65534

# Run by root: a mount namespace that keeps the interpreter and the kit
# reachable, then nobody, then the kit's command line.
BECOME_NOBODY = """
import os, sys
from autograder.probe.confinement import confine
from autograder.probe.confinement.fsview import interpreter_view
keep = [*interpreter_view().library, os.path.dirname(os.path.realpath(sys.executable)),
        sys.argv[1]]
covers = {}
for path in keep:
    top = confine.closed_ancestor(path, True)
    if top:
        covers.setdefault(top, []).append(path)
assert confine._unshare(confine._CLONE_NEWNS)
confine._keep_reachable(covers)
os.setgroups([])
os.setgid(UID)
os.setuid(UID)
os.environ["HOME"] = sys.argv[2]
os.execv(sys.executable, [sys.executable, "-m", "autograder.cli", *sys.argv[3:]])
"""


@pytest.fixture(scope="module")
def graded_as_nobody():
    if os.geteuid() != 0:
        pytest.skip("becoming an ordinary user needs root")
    place = Path(tempfile.mkdtemp(prefix="astar-kit-nobody-"))
    try:
        shutil.copytree(REPO / "examples" / "sample_class", place / "class")
        os.chmod(place, 0o755)
        for path in [place, *place.rglob("*")]:
            os.chown(path, NOBODY, NOBODY)
        done = subprocess.run(
            [sys.executable, "-c", BECOME_NOBODY.replace("UID", str(NOBODY)), str(REPO), str(place),
             "grade", str(place / "class"), "--out", str(place / "out"), "--fixed-worlds",
             "--jobs", "2"], capture_output=True, text=True, timeout=600)
        yield done, place / "out"
    finally:
        shutil.rmtree(place, ignore_errors=True)


COMPARED = ("reference", "parent_not_updated", "syntax_error")


@pytest.fixture(scope="module")
def graded_as_root():
    """Root's records of a few students of the class, on the same fixed worlds."""
    from autograder.grade.discover import discover
    from autograder.grade.records import grade_one
    from autograder.limits import Limits
    from autograder.sandbox.pool import ServerPool

    found = {s.student: s for s in discover([str(REPO / "examples" / "sample_class")])
             .submissions}
    with ServerPool(1) as pool:
        return {name: grade_one(found[name], Limits(), pool.run).to_json() for name in COMPARED}


@pytest.mark.parametrize("student", COMPARED)
def test_an_ordinary_user_grades_the_class_like_root(graded_as_nobody, graded_as_root,
                                                     student):
    done, out = graded_as_nobody
    assert done.returncode == 0, done.stderr
    theirs = json.loads((out / student / "grading.json").read_text())
    ours = graded_as_root[student]
    assert [t["score"] for t in theirs["tests"]] == [t["score"] for t in ours["tests"]]
    assert theirs["status"] == ours["status"]


def test_an_ordinary_user_gets_the_namespaces_where_the_kernel_allows(graded_as_nobody):
    done, out = graded_as_nobody
    record = json.loads((out / "reference" / "grading.json").read_text())
    in_force, missing = record["sandbox"]["in_force"], record["sandbox"]["missing"]
    assert {"audit_hook", "landlock", "seccomp", "reap_escapees"} <= set(in_force)
    if user_namespaces_allowed():
        assert {"private_network", "private_ipc"} <= set(in_force)
        assert missing == ["drop_privileges"]
    else:
        assert {"private_network", "private_ipc", "drop_privileges"} <= set(missing)


def test_an_ordinary_user_is_told_once_which_layers_were_off(graded_as_nobody):
    done, out = graded_as_nobody
    warnings = [line for line in done.stderr.splitlines() if "sandbox layers not in force" in line]
    assert len(warnings) == 1
    assert "drop_privileges (grading as an ordinary user" in warnings[0]
    assert "Sandbox:" in (out / "summary.md").read_text()
    assert "drop_privileges" in (out / "summary.html").read_text()


def test_root_grading_records_every_layer(tmp_path):
    if os.geteuid() != 0:
        pytest.skip("root's layers")
    from autograder.grade.records import grade_one
    from autograder.grade.submission import Submission
    from autograder.limits import Limits

    path = REPO / "solutions" / "P1_astar.py"
    record = grade_one(Submission("ada", path, str(path)), Limits())
    assert record.sandbox.missing == ()
    assert "drop_privileges" in record.sandbox.in_force
