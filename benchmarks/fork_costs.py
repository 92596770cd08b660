"""Where one isolated run's time goes: a timeline of a warm server's fork.

    /work/venv/bin/python benchmarks/fork_costs.py [--group is_free] [--runs 40]

This process becomes a probe server (the same preload, subreaper, shared
namespaces and frozen heap as ``autograder.sandbox.server``) and serves
``--runs`` requests of one rubric group on the reference with
``run_request`` and ``spawn_fork``, as the server does, but without the
control pipe. Time stamps are taken in the server (around the working
directory, the fork, the wait) and in the probe (each step of its start and
each event it sends; ``perf_counter`` is one clock for both processes). The
same requests are then served in process (``throughput.inprocess_runner``,
no isolation) for comparison. It prints the median of each step; it asserts
nothing.
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))

from throughput import REFERENCE, inprocess_runner  # noqa: E402

from autograder.judge.engine import STUDENT_STUBS, canonical_sources  # noqa: E402
from autograder.judge.rubric import all_tests, cases_of  # noqa: E402
from autograder.limits import Limits  # noqa: E402
from autograder.probe import session  # noqa: E402
from autograder.probe.confinement.confine import prepare_namespaces  # noqa: E402
from autograder.sandbox import runner, server, spawn  # noqa: E402
from autograder.sandbox.reaper import become_subreaper  # noqa: E402
from autograder.sandbox.workdir import sandbox_parent  # noqa: E402

_stamps: list[tuple[str, float]] = []
_started_probe: list[float] = []
# Milestones of a run, each with what happened since the previous one.
STEPS = {
    "workdir": "the server takes the request",
    "fork": "working directory made",
    "fork returned": "fork, in the server",
    "probe runs": "the forked probe gets to run",
    "serve starts": "probe start: descriptors, environment, stdio",
    "sends sandbox": "confinement, rlimits, canonical stubs, audit hook",
    "sends loaded": "the submission imported (compiled and run)",
    "sends done": "the cases",
    "wait for the exit": "the server reads the last events",
    "probe reaped": "the probe exits and is torn down",
    "run returns": "leftovers reaped, working directory removed",
}


def _stamped(function, before: str, after: str | None = None):
    """``function`` with a stamp before (and after) each call, in this process."""
    def call(*args, **kwargs):
        _stamps.append((before, time.perf_counter()))
        try:
            return function(*args, **kwargs)
        finally:
            if after:
                _stamps.append((after, time.perf_counter()))
    return call


def _probe_stamp(label: str) -> None:
    """A stamp written by the probe to its output (the runner keeps it)."""
    sys.__stdout__.write(f"@{label} {time.perf_counter()}\n")
    sys.__stdout__.flush()


def instrument() -> None:
    """Put stamps on the server's and the probe's steps."""
    runner.make_workdir = _stamped(runner.make_workdir, "workdir")
    os_fork = os.fork

    def fork():
        _stamps.append(("fork", time.perf_counter()))
        pid = os_fork()
        if pid:
            _stamps.append(("fork returned", time.perf_counter()))
        return pid

    os.fork = fork
    spawn.Child.wait = _stamped(spawn.Child.wait, "wait for the exit", "probe reaped")
    become = session.serve_forked

    def become_probe(*args):
        _started_probe.append(time.perf_counter())  # stdout is not the probe's yet
        become(*args)

    session.serve_forked = become_probe
    serve = session.serve

    def serve_stamped(request, fd):
        sys.__stdout__.write(f"@probe runs {_started_probe[-1]}\n")
        _probe_stamp("serve starts")
        serve(request, fd)

    session.serve = serve_stamped
    send = session.Channel.send

    def send_stamped(self, event, *more):
        _probe_stamp(f"sends {event.get('event')}")
        send(self, event, *more)

    session.Channel.send = send_stamped


def timeline(outcome, started: float, ended: float) -> list[tuple[str, float]]:
    """The run's milestones, both processes, in order, relative to its start (ms)."""
    probe = [(line[1:].rsplit(" ", 1)[0], float(line.rsplit(" ", 1)[1]))
             for line in outcome.output.splitlines() if line.startswith("@")]
    merged = sorted([("run starts", started), *_stamps, *probe, ("run returns", ended)],
                    key=lambda stamp: stamp[1])
    return [(label, 1000 * (at - started)) for label, at in merged
            if label in STEPS or label == "run starts"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--group", default="is_free", choices=sorted(STUDENT_STUBS))
    parser.add_argument("--runs", type=int, default=40)
    args = parser.parse_args(argv)
    stubs = STUDENT_STUBS[args.group]
    request = {"student_stubs": list(stubs), "canonical": canonical_sources(stubs),
               "cases": [case.request() for case in cases_of(all_tests(), args.group)]}
    source, limits = REFERENCE.read_bytes(), Limits()
    server._preload()
    become_subreaper()
    prepare_namespaces(str(sandbox_parent()))
    instrument()
    gc.freeze()
    steps: dict[str, list[float]] = {}
    totals = []
    for index in range(args.runs + 3):
        _stamps.clear()
        started = time.perf_counter()
        outcome = runner.run_request(source, request, limits, spawner=spawn.spawn_fork)
        ended = time.perf_counter()
        if index < 3:
            continue  # warm-up
        totals.append(1000 * (ended - started))
        previous = 0.0
        for label, at in timeline(outcome, started, ended)[1:]:
            steps.setdefault(label, []).append(at - previous)
            previous = at
    floor = []
    for _ in range(args.runs):
        started = time.perf_counter()
        inprocess_runner(source, request, limits)
        floor.append(1000 * (time.perf_counter() - started))
    print(f"Group {args.group!r} on the reference, {args.runs} runs, medians (ms); "
          f"layers: {', '.join(outcome.layers or [])}.\n")
    print("| step | ms |\n|---|---:|")
    for label, description in STEPS.items():
        print(f"| {description} | {statistics.median(steps[label]):.2f} |")
    print(f"| **whole run, isolated** | **{statistics.median(totals):.1f}** |")
    print(f"| the same request in process | {statistics.median(floor):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
