"""What the sandbox hardening costs honest submissions, measured in one run.

    /work/venv/bin/python benchmarks/hardening.py [--size 40] [--rounds 3] [--jobs 2]

Builds a class of ``--size`` honest submissions (the reference and the test
corpus's correct, buggy and broken variants, in turn; the two that hang are
left out: their fixed budgets say nothing about the sandbox), then grades it
with ``run_batch`` (warm probe servers, every file written, as
``astar-kit grade`` does) alternately with the hardening on
(``Limits()``: audit hook, Landlock, unprivileged user, network namespace,
reaping) and off (``Limits(hardened=False)``), ``--rounds`` times each, and
prints the median wall and CPU time of each and their ratios (the target is
at most 1.10). Then, because a shared machine's load drifts between batches,
it grades every submission in both modes back to back on one warm server
and reports the ratio pair by pair. It also reports the time the judge
spends validating observations (on in both modes: it is part of the judge,
not of the sandbox) and checks that both modes gave every student the same
score.

It asserts nothing: speed is measured here, not tested.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

from corpus.materialize import source_of  # noqa: E402
from corpus.variants import VARIANTS  # noqa: E402

from autograder.grade.batch import run_batch  # noqa: E402
from autograder.grade.discover import discover  # noqa: E402
from autograder.judge import validate  # noqa: E402
from autograder.judge.engine import grade_source  # noqa: E402
from autograder.limits import Limits  # noqa: E402
from autograder.probe.confinement import landlock  # noqa: E402
from autograder.sandbox.pool import ServerPool  # noqa: E402

HANGS = ("import_loop", "unreachable_loop")


def make_class(root: Path, size: int) -> Path:
    """``size`` student folders: the reference, then the corpus variants in turn."""
    names = ["reference", *(n for n in VARIANTS if n not in HANGS)]
    for index in range(size):
        name = names[index % len(names)]
        folder = root / f"s{index:03d}_{name}"
        folder.mkdir(parents=True)
        text = (REPO / "solutions" / "P1_astar.py").read_text() if name == "reference" \
            else source_of(name)
        (folder / "P1_astar.py").write_text(text)
    return root


class ValidationClock:
    """Wraps ``validate.problem`` to add up the time the judge spends in it."""

    def __init__(self):
        self.seconds = 0.0
        self.original = validate.problem

    def __enter__(self):
        def timed(*args):
            started = time.perf_counter()
            try:
                return self.original(*args)
            finally:
                self.seconds += time.perf_counter() - started

        validate.problem = timed
        return self

    def __exit__(self, *exc):
        validate.problem = self.original


def cpu_seconds() -> float:
    """CPU time of this process and of every reaped descendant (servers, probes)."""
    own, reaped = (resource.getrusage(who) for who in
                   (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + reaped.ru_utime + reaped.ru_stime


def grade(klass: Path, limits: Limits, jobs: int) -> tuple[float, float, dict[str, float]]:
    """Wall and CPU seconds of one batch, and each student's total.

    CPU time is the steadier measure on a shared machine: it counts the
    judge, the servers and every probe (the servers are reaped when the
    batch closes its pool, and they reap their probes).
    """
    submissions = discover([str(klass)]).submissions
    with tempfile.TemporaryDirectory(prefix="astar-bench-out-") as out:
        started, cpu = time.perf_counter(), cpu_seconds()
        records = run_batch(submissions, Path(out), jobs=jobs, force=True, limits=limits)
        seconds, cpu = time.perf_counter() - started, cpu_seconds() - cpu
    return seconds, cpu, {r.student: r.total for r in records}


def paired(klass: Path, modes: dict[str, Limits], rounds: int) -> dict[str, list[float]]:
    """Seconds per submission, each graded in both modes back to back.

    One warm server serves both modes (the limits travel with each request),
    the order alternates, and the comparison is made pair by pair: drift in
    the machine's load hits both halves of a pair alike.
    """
    seconds: dict[str, list[float]] = {mode: [] for mode in modes}
    folders = sorted(p for p in klass.iterdir() if p.is_dir())
    with ServerPool(1) as pool:
        for round_ in range(rounds):
            for index, folder in enumerate(folders):
                source = (folder / "P1_astar.py").read_bytes()
                order = list(modes) if (index + round_) % 2 == 0 else list(modes)[::-1]
                for mode in order:
                    started = time.perf_counter()
                    grade_source(folder.name, source, modes[mode], runner=pool.run)
                    seconds[mode].append(time.perf_counter() - started)
    return seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=40)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    modes = {"hardened": Limits(), "plain": Limits(hardened=False)}
    times: dict[str, list[float]] = {mode: [] for mode in modes}
    cpu: dict[str, list[float]] = {mode: [] for mode in modes}
    totals: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="astar-bench-class-") as root, \
            ValidationClock() as clock:
        klass = make_class(Path(root), args.size)
        grade(klass, modes["plain"], args.jobs)  # warm the caches of both
        clock.seconds = 0.0
        for _ in range(args.rounds):
            for mode, limits in modes.items():  # interleaved, so drift hits both
                seconds, used, totals[mode] = grade(klass, limits, args.jobs)
                times[mode].append(seconds)
                cpu[mode].append(used)
        validation = clock.seconds / (2 * args.rounds)
        pairs = paired(klass, modes, args.rounds)
    print(f"machine: {platform.platform()}, {platform.python_version()}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}, "
          f"root: {os.geteuid() == 0}, Landlock ABI {landlock.abi_version()}")
    print(f"class: {args.size} honest submissions, --jobs {args.jobs}, {args.rounds} rounds "
          "of each mode, interleaved")
    for label, measure in (("wall", times), ("CPU", cpu)):
        for mode in modes:
            runs = ", ".join(f"{t:.2f}" for t in measure[mode])
            median = statistics.median(measure[mode])
            print(f"{label:4} {mode:9} median {median:6.2f} s ({median / args.size * 1000:5.0f} "
                  f"ms per submission); runs: {runs}")
        ratio = statistics.median(measure["hardened"]) / statistics.median(measure["plain"])
        print(f"{label:4} ratio hardened / plain: {ratio:.3f} "
              f"({(ratio - 1) * 100:+.1f}%; target <= +10%)")
    ratios = [h / p for h, p in zip(pairs["hardened"], pairs["plain"], strict=True)]
    geometric = statistics.geometric_mean(ratios)
    print(f"paired, one warm server, {len(ratios)} submissions graded in both modes back to "
          f"back: median {statistics.median(pairs['hardened']) * 1000:.0f} ms hardened, "
          f"{statistics.median(pairs['plain']) * 1000:.0f} ms plain; ratio per pair: "
          f"median {statistics.median(ratios):.3f}, geometric mean {geometric:.3f} "
          f"({(geometric - 1) * 100:+.1f}%)")
    plain = statistics.median(times["plain"])
    print(f"observation validation (judge, both modes): {validation:.3f} s per batch "
          f"({validation / plain * 100:.1f}% of a plain batch)")
    same = totals["hardened"] == totals["plain"]
    print(f"same scores in both modes: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
