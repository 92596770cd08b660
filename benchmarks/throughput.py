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
  and warm isolation on the same reference requests, the two in turns, so
  that the median of the paired differences is the isolation overhead per
  submission (wall clock and CPU);
- for each batch, the share of CPU time the hypervisor stole (a virtual
  machine's second core may be worth much less than a core);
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
import statistics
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
from autograder.limits import Limits  # noqa: E402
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
        counters = cpu_times()
        started = time.perf_counter()
        records = run_batch(submissions, Path(out), jobs=jobs, force=True, warm=warm)
        graded = time.perf_counter() - started
        steal = steal_share(counters, cpu_times())
        write_summary(Path(out), records)
        summary = time.perf_counter() - started - graded
        grades = (Path(out) / "grades.csv").read_text()
    return {"n": len(submissions), "seconds": graded, "summary": summary, "grades": grades,
            "steal": steal}


def inprocess_runner(source: bytes, request: dict, limits: Limits):
    """Serve a request the way the probe does, but in this process: no isolation.

    The same loading, class composition, case runner and JSON encoding as a
    probe process, and, like a warm server, the kit's given code imported
    once; only the process, the sandbox and the limits are missing.
    """
    from autograder.probe.cases import run_case
    from autograder.probe.compose import canonical_functions, graded_class, student_class
    from autograder.probe.session import GIVEN_MODULE, load_module
    from autograder.sandbox.runner import RawObservations, RunOutcome
    from autograder.sandbox.server import preload_given
    from autograder.sandbox.workdir import SUBMISSION, make_workdir, remove_workdir

    if GIVEN_MODULE not in sys.modules:
        preload_given()
    workdir = make_workdir(source)
    sys.path.insert(0, str(workdir))
    try:
        given = sys.modules[GIVEN_MODULE]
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


def compare_isolation(count: int, servers: ServerPool) -> dict:
    """Grade the reference ``count`` times in process and through a warm server, in turns.

    Runs alternate (floor, warm, floor, warm, ...), so a change of load on
    the machine hits both alike; the overhead is the median of the paired
    differences. CPU is counted too: this process's, plus, for the warm
    runs, the server's and that of the probes it forked and reaped.
    """
    submission = Submission("reference", REFERENCE, str(REFERENCE))
    runners = {"floor": inprocess_runner, "warm": servers.run}
    for runner in runners.values():  # warm-up: imports, caches, first fork
        grade_one(submission, Limits(), runner)
    (server,) = servers.pids()
    wall = {name: [] for name in runners}
    cpu = {name: [] for name in runners}
    totals = {name: set() for name in runners}
    for _ in range(count):
        for name, runner in runners.items():
            cpu_before = time.process_time() + process_cpu(server)
            started = time.perf_counter()
            totals[name].add(grade_one(submission, Limits(), runner).total)
            wall[name].append(time.perf_counter() - started)
            cpu[name].append(time.process_time() + process_cpu(server) - cpu_before)
    if totals["floor"] != totals["warm"] or len(totals["floor"]) != 1:
        print(f"WARNING: the floor and the warm runs scored differently: {totals}",
              file=sys.stderr)
    pairs = [w - f for w, f in zip(wall["warm"], wall["floor"], strict=True)]
    cpu_pairs = [w - f for w, f in zip(cpu["warm"], cpu["floor"], strict=True)]
    return {"n": count, "floor": statistics.median(wall["floor"]),
            "warm": statistics.median(wall["warm"]), "overhead": statistics.median(pairs),
            "floor_cpu": statistics.median(cpu["floor"]),
            "warm_cpu": statistics.median(cpu["warm"]),
            "overhead_cpu": statistics.median(cpu_pairs)}


def process_cpu(pid: int) -> float:
    """CPU seconds of ``pid`` and of the children it has reaped (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    ticks = sum(int(value) for value in fields[11:15])  # utime stime cutime cstime
    return ticks / os.sysconf("SC_CLK_TCK")


def cpu_times() -> list[int]:
    """The machine's CPU counters (the first line of /proc/stat)."""
    return [int(value) for value in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]


def steal_share(before: list[int], after: list[int]) -> float:
    """The share of CPU time the hypervisor took (steal) between two readings."""
    deltas = [b - a for a, b in zip(before, after, strict=False)]
    return deltas[7] / max(1, sum(deltas[:8]))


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


def report(args, kinds, batches, isolation, nb) -> str:
    lines = [f"Class: {args.size} submissions ({', '.join(f'{v} {k}' for k, v in kinds.items())})"
             f"; machine: {os.cpu_count()} cores, Python {platform.python_version()}, "
             f"{platform.machine()}.", "",
             "| mode | submissions | seconds | submissions/s | ms/submission | CPU steal |",
             "|---|---:|---:|---:|---:|---:|"]
    for label, result in batches:
        lines.append(f"| {label} | {result['n']} | {result['seconds']:.1f} | {rate(result)} | "
                     f"{per_sub(result)} | {100 * result['steal']:.0f}% |")
    ms = {key: 1000 * value for key, value in isolation.items() if key != "n"}
    lines += ["", f"The reference graded {isolation['n']} times in process (no isolation) and "
                  "through a warm server, in turns; medians per submission:", "",
              "| | wall ms | CPU ms |", "|---|---:|---:|",
              f"| in-process floor | {ms['floor']:.0f} | {ms['floor_cpu']:.0f} |",
              f"| warm isolation | {ms['warm']:.0f} | {ms['warm_cpu']:.0f} |",
              f"| **isolation overhead** (median of paired differences) | "
              f"**{ms['overhead']:.0f}** | **{ms['overhead_cpu']:.0f}** |", "",
              f"Summary page: {batches[0][1]['summary']:.2f} s. CPU steal: the share of the "
              "machine's CPU time its hypervisor gave to others during the mode."]
    if nb is None:
        lines.append("nbgrader comparison: skipped (--skip-nbgrader).")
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
        with ServerPool(1) as servers:
            isolation = compare_isolation(args.sample, servers)
        nb = None
        if nbgrader_available() and not args.skip_nbgrader:
            print("timing: nbgrader autograde ...", file=sys.stderr, flush=True)
            nb = time_nbgrader(class_dir, args.size, jobs=2)
    print(report(args, kinds, batches, isolation, nb))
    return 0


if __name__ == "__main__":
    sys.exit(main())
