"""What ``run_autograder`` runs on Gradescope: grade one submission, write results.json.

    python -m autograder.gradescope.run

reads ``$ROOT/submission`` and writes ``$ROOT/results/results.json``, where
``ROOT`` is ``$ASTAR_KIT_AUTOGRADER_ROOT`` or ``/autograder``. The
``P1_astar.py`` is found wherever the student put it (the shallowest one
wins; ``P1_astar-1.py`` and the like count too). Whatever happens, a
results.json is written: a student never sees Gradescope's bare "the
autograder failed".
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT_ENV = "ASTAR_KIT_AUTOGRADER_ROOT"
DEFAULT_ROOT = "/autograder"


def root() -> Path:
    """The Gradescope folder: ``/autograder`` unless the environment says otherwise."""
    return Path(os.environ.get(ROOT_ENV) or DEFAULT_ROOT)


def grade_folder(folder: Path) -> dict:
    """Grade the submission in ``folder``; return its Gradescope results."""
    from autograder.grade.layouts import student_folder
    from autograder.grade.outputs import gradescope_results
    from autograder.grade.records import grade_one
    from autograder.grade.submission import Submission
    from autograder.limits import Limits
    from autograder.sandbox.pool import ServerPool

    if folder.is_dir():
        submission = student_folder(folder, "submission")
    else:
        submission = Submission("submission", None, str(folder),
                                f"there is no submission folder {folder}")
    with ServerPool(1) as servers:
        record = grade_one(submission, Limits(), servers.run, bundled_secret())
    results = gradescope_results(record)
    if record.note:
        results["output"] = f"{results['output']}\n\n({record.note})"
    results["execution_time"] = record.seconds
    return results


def bundled_secret() -> bytes | None:
    """The course secret shipped in the bundle (never made here: it must not change)."""
    from autograder.judge.placement import SECRET_ENV

    path = os.environ.get(SECRET_ENV)
    if not path or not Path(path).is_file():
        return None
    return Path(path).read_bytes().strip()


def failure_results(error: BaseException) -> dict:
    """results.json for when the grader itself fails."""
    return {"score": 0.0, "output_format": "md", "tests": [],
            "output": f"The autograder itself failed ({type(error).__name__}: {error}). "
                      "This is not your fault: please tell the course staff."}


def main() -> int:
    from autograder.grade.outputs import atomic_write, dumps

    base = root()
    try:
        results = grade_folder(base / "submission")
    except Exception as error:  # noqa: BLE001 - always leave a results.json behind
        results = failure_results(error)
    atomic_write(base / "results" / "results.json", dumps(results))
    print(f"score {results['score']:g}; results in {base / 'results' / 'results.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
