"""Throughput of batch grading, measured in one run on one machine.

    /work/venv/bin/python benchmarks/throughput.py [--size 100] [--sample 20]

Builds a class of ``--size`` submissions from the test corpus (every variant
in turn: correct, buggy and broken files; the two that hang are left out
unless ``--with-hangs``, since each costs a fixed 15-20 s budget that says
nothing about the grader) and reports:

- the class graded by ``run_batch`` with ``--jobs 1`` and ``--jobs 2`` (warm
  probe servers; results, feedback pages and the class files written, as
  ``astar-kit grade`` does), and the summary page;
- the same with cold interpreters (``warm=False``) on the first ``--sample``
  submissions, for comparison;
- the in-process floor: the very same requests on the reference, run by the
  probe's case runner inside this process (no isolation at all), then judged;
  and warm isolation on the same reference requests, so that the difference
  is the isolation overhead per submission;
- when the kit has ``astar-kit nbgrader init``: ``nbgrader autograde`` on the
  same submissions (the kit's course, whose cells call the same judge) against
  ``astar-kit grade`` on that same nbgrader tree, as a ratio.

It prints a Markdown table (paste it into benchmarks/README.md) and asserts
nothing: speed is measured here, not tested.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

from corpus.materialize import source_of  # noqa: E402
from corpus.variants import VARIANTS  # noqa: E402

from autograder.cli import COMMANDS  # noqa: E402
from autograder.grade.batch import run_batch  # noqa: E402
from autograder.grade.discover import discover  # noqa: E402
from autograder.grade.records import grade_one  # noqa: E402
from autograder.grade.report import write_summary  # noqa: E402
from autograder.grade.submission import Submission  # noqa: E402
from autograder.sandbox.limits import Limits  # noqa: E402
from autograder.sandbox.pool import ServerPool  # noqa: E402

REFERENCE = REPO / "solutions" / "P1_astar.py"
HANGS = ("import_loop", "unreachable_loop")


# ------------------------------------------------------------------ the class


def build_class(dest: Path, size: int, with_hangs: bool) -> dict[str, int]:
    """``dest/sNNN_<variant>/P1_astar.py`` for ``size`` students; return kind counts."""
    names = ["reference", *sorted(n for n in VARIANTS if with_hangs or n not in HANGS)]
    kinds: dict[str, int] = {}
    for index in range(size):
        name = names[index % len(names)]
        folder = dest / f"s{index:03d}_{name}"
        folder.mkdir(parents=True)
        text = REFERENCE.read_text() if name == "reference" else source_of(name)
        (folder / "P1_astar.py").write_text(text)
        kind = "correct" if name == "reference" else VARIANTS[name].kind
        kinds[kind] = kinds.get(kind, 0) + 1
    return kinds


# ------------------------------------------------------------------ measures


def time_batch(class_dir: Path, jobs: int, warm: bool, limit: int | None = None) -> dict:
    """Grade the class into a fresh folder, as ``astar-kit grade`` does; time it."""
    submissions = discover([str(class_dir)]).submissions[:limit]
    with tempfile.TemporaryDirectory(prefix="astar-bench-") as out:
        started = time.perf_counter()
        records = run_batch(submissions, Path(out), jobs=jobs, force=True, warm=warm)
        graded = time.perf_counter() - started
        write_summary(Path(out), records)
        summary = time.perf_counter() - started - graded
        grades = (Path(out) / "grades.csv").read_text()
    return {"n": len(submissions), "seconds": graded, "summary": summary, "grades": grades}


def inprocess_runner(source: bytes, request: dict, limits: Limits):
    """Serve a request the way the probe does, but in this process: no isolation.

    The same loading, class composition, case runner and JSON encoding as a
    probe process; only the process, the sandbox and the limits are missing.
    """
    from autograder.probe.cases import run_case
    from autograder.probe.compose import canonical_functions, graded_class, student_class
    from autograder.probe.session import load_module
    from autograder.sandbox.runner import RawObservations, RunOutcome
    from autograder.sandbox.workdir import GIVEN, SUBMISSION, make_workdir, remove_workdir

    workdir = make_workdir(source)
    sys.path.insert(0, str(workdir))
    try:
        given = load_module("astar_kit_given", str(workdir / GIVEN))
        canonical = canonical_functions(request["canonical"])
        cls = student_class(load_module("P1_astar", str(workdir / SUBMISSION)))
        stubs = tuple(request["student_stubs"])

        def build(overrides):
            return graded_class(cls, given.AStar, stubs, canonical, overrides)

        # Encoded as the probe sends them; the judge decodes each on first read.
        observations = {
            case["id"]: json.dumps(run_case(case, build, given.DetOccupancyGrid2D),
                                   separators=(",", ":"), allow_nan=False).encode()
            for case in request["cases"]}
        return RunOutcome(observations=RawObservations(observations))
    finally:
        sys.path.remove(str(workdir))
        remove_workdir(workdir)


def time_reference(count: int, runner) -> tuple[float, list[float]]:
    """Grade the reference ``count`` times with ``runner`` (no files written)."""
    submission = Submission("reference", REFERENCE, str(REFERENCE))
    grade_one(submission, Limits(), runner)  # warm-up: imports, caches, first fork
    started = time.perf_counter()
    totals = [grade_one(submission, Limits(), runner)["total"] for _ in range(count)]
    return time.perf_counter() - started, totals


def check_same_grades(batches: list[tuple[str, dict]]) -> None:
    """Warn when two modes graded the same students differently (then timing is moot)."""
    reference = batches[0][1]["grades"].splitlines()
    for label, result in batches[1:]:
        rows = result["grades"].splitlines()
        if rows != reference[:len(rows)]:
            print(f"WARNING: {label} gave other grades than {batches[0][0]}", file=sys.stderr)


# ------------------------------------------------------------------ nbgrader


def nbgrader_available() -> bool:
    return "nbgrader" in COMMANDS


def time_nbgrader(class_dir: Path, count: int, jobs: int) -> dict:
    """``nbgrader autograde`` vs ``astar-kit grade`` on the same nbgrader tree."""
    with tempfile.TemporaryDirectory(prefix="astar-bench-nb-") as scratch:
        course = Path(scratch) / "course"
        _kit("nbgrader", "init", str(course))
        assignment = _only_dir(course / "source").name
        _run(["nbgrader", "generate_assignment", assignment, "--force"], course)
        released = course / "release" / assignment
        students = sorted(p for p in class_dir.iterdir() if p.is_dir())[:count]
        for folder in students:
            target = course / "submitted" / folder.name / assignment
            shutil.copytree(released, target)
            shutil.copyfile(folder / "P1_astar.py", target / "P1_astar.py")
            (target / "timestamp.txt").write_text("2024-01-01 00:00:00.000000 UTC")
        started = time.perf_counter()
        _run(["nbgrader", "autograde", assignment, "--force"], course)
        nbgrader = time.perf_counter() - started
        started = time.perf_counter()
        _kit("grade", str(course / "submitted"), "--assignment", assignment,
             "--out", str(Path(scratch) / "kit"), "--jobs", str(jobs))
        kit = time.perf_counter() - started
    return {"n": len(students), "nbgrader": nbgrader, "kit": kit, "jobs": jobs}


def _kit(*args: str) -> None:
    _run([sys.executable, "-m", "autograder.cli", *args], REPO)


def _run(command: list[str], cwd: Path) -> None:
    bin_dir = str(Path(sys.executable).parent)
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ.get('PATH', '')}"}
    subprocess.run(command, cwd=cwd, env=env, check=True, capture_output=True, timeout=3600)


def _only_dir(path: Path) -> Path:
    (only,) = [p for p in path.iterdir() if p.is_dir() and not p.name.startswith(".")]
    return only


# ------------------------------------------------------------------ report


def rate(result: dict) -> str:
    return f"{result['n'] / result['seconds']:.2f}"


def per_sub(result: dict) -> str:
    return f"{1000 * result['seconds'] / result['n']:.0f}"


def report(args, kinds, batches, floor, warm_ref, nb) -> str:
    lines = [f"Class: {args.size} submissions ({', '.join(f'{v} {k}' for k, v in kinds.items())})"
             f"; machine: {os.cpu_count()} cores, Python {platform.python_version()}, "
             f"{platform.machine()}.", "",
             "| mode | submissions | seconds | submissions/s | ms/submission |",
             "|---|---:|---:|---:|---:|"]
    for label, result in batches:
        lines.append(f"| {label} | {result['n']} | {result['seconds']:.1f} | {rate(result)} | "
                     f"{per_sub(result)} |")
    for label, (seconds, count) in (("in-process floor, reference, no isolation", floor),
                                    ("warm isolation, reference, --jobs 1", warm_ref)):
        lines.append(f"| {label} | {count} | {seconds:.1f} | {count / seconds:.2f} | "
                     f"{1000 * seconds / count:.0f} |")
    overhead = 1000 * (warm_ref[0] / warm_ref[1] - floor[0] / floor[1])
    lines += ["", f"Isolation overhead per submission (warm - floor, same reference requests): "
                  f"{overhead:.0f} ms. Summary page: {batches[0][1]['summary']:.2f} s."]
    if nb is None:
        lines.append("nbgrader comparison: skipped (`astar-kit nbgrader init` is not there yet"
                     " or --skip-nbgrader).")
    else:
        lines.append(f"nbgrader autograde on the same {nb['n']} submissions: "
                     f"{nb['nbgrader']:.1f} s; astar-kit grade --jobs {nb['jobs']} on that "
                     f"tree: {nb['kit']:.1f} s; ratio {nb['nbgrader'] / nb['kit']:.1f}x.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=100, help="students in the class")
    parser.add_argument("--sample", type=int, default=20,
                        help="submissions for the cold mode and the reference runs")
    parser.add_argument("--with-hangs", action="store_true",
                        help="keep the variants that hang (fixed 15-20 s budgets each)")
    parser.add_argument("--skip-nbgrader", action="store_true")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="astar-bench-class-") as scratch:
        class_dir = Path(scratch)
        kinds = build_class(class_dir, args.size, args.with_hangs)
        batches = []
        for label, jobs, warm, limit in (("warm servers, --jobs 1", 1, True, None),
                                         ("warm servers, --jobs 2", 2, True, None),
                                         ("cold interpreters, --jobs 1", 1, False, args.sample)):
            print(f"timing: {label} ...", file=sys.stderr, flush=True)
            batches.append((label, time_batch(class_dir, jobs, warm, limit)))
        check_same_grades(batches)
        print("timing: reference in process and warm ...", file=sys.stderr, flush=True)
        floor_seconds, floor_totals = time_reference(args.sample, inprocess_runner)
        with ServerPool(1) as servers:
            warm_seconds, warm_totals = time_reference(args.sample, servers.run)
        if floor_totals != warm_totals:
            print("WARNING: the floor and the warm runs scored differently", file=sys.stderr)
        nb = None
        if nbgrader_available() and not args.skip_nbgrader:
            print("timing: nbgrader autograde ...", file=sys.stderr, flush=True)
            nb = time_nbgrader(class_dir, args.size, jobs=2)
    print(report(args, kinds, batches, (floor_seconds, args.sample),
                 (warm_seconds, args.sample), nb))
    return 0


if __name__ == "__main__":
    sys.exit(main())
