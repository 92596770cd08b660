"""Grade a list of submissions into an output folder, resumably.

A student whose finished record is already in the folder, for the same file
and the same rubric, is skipped unless ``force`` is set; every other student
is graded and written as soon as they are done. The class files (grades.csv,
tests.csv) are then rebuilt from the records, so a batch interrupted at any
point and run again ends with exactly one row per student.

On an interrupt (Ctrl-C, SIGTERM) the batch stops at once: nothing more is
written (a student whose runs were cut short would otherwise be saved with
wrong scores), every probe process is killed, and the interrupt propagates.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from autograder.judge.engine import Runner
from autograder.sandbox.limits import Limits
from autograder.sandbox.pool import ServerPool
from autograder.sandbox.runner import run_request

from . import reap
from .outputs import read_record, write_class_files, write_student
from .records import digest, grade_one, rubric_version, source_of
from .submission import Submission

Progress = Callable[[Submission, "dict | None"], None]


class Interrupted(BaseException):
    """Raised in a grading thread once the batch is stopping.

    A BaseException, so that ``grade_one``'s guard (which turns the grader's
    own errors into a ``grader_error`` row) does not save a half-graded student.
    """


def is_done(out: Path, submission: Submission) -> bool:
    """True if the folder holds a finished record for this very file and rubric."""
    record = read_record(out, submission.student)
    if record is None:
        return False
    source, _ = source_of(submission)
    return (record.get("source_sha256") == digest(source)
            and record.get("rubric") == rubric_version()
            and record.get("duplicate_of") == submission.duplicate_of)


def pending(submissions: list[Submission], out: Path, force: bool) -> list[Submission]:
    """The submissions a run must grade (all of them with ``force``)."""
    return [s for s in submissions if force or not is_done(out, s)]


def run_batch(submissions: list[Submission], out: Path, jobs: int, force: bool,
              limits: Limits | None = None, progress: Progress | None = None,
              warm: bool = True, visibility: str = "visible") -> list[dict]:
    """Grade every submission not already done; return all records, sorted.

    With ``warm`` (the default) each job has a warm probe server that forks
    one child per run; without it every run starts a fresh interpreter.
    ``progress(submission, record)`` is called per student as they finish
    (``record`` None: skipped, already graded). ``visibility`` is that of
    hidden tests in results.json and the feedback pages (``visible`` or
    ``after_published``).
    """
    limits = limits or Limits()
    out.mkdir(parents=True, exist_ok=True)
    todo = pending(submissions, out, force)
    if progress:
        for submission in submissions:
            if submission not in todo:
                progress(submission, None)
    if todo:
        _grade_all(todo, out, jobs, limits, progress, warm, visibility)
    records = collect(out, submissions)
    write_class_files(out, records)
    return records


def collect(out: Path, submissions: list[Submission]) -> list[dict]:
    """The records of ``submissions``, sorted by student."""
    records = [read_record(out, s.student) for s in submissions]
    missing = [s.student for s, r in zip(submissions, records, strict=True) if r is None]
    if missing:  # cannot happen unless the folder is changed under us; say so loudly
        print(f"astar-kit: no record for {', '.join(missing)}", file=sys.stderr)
    return sorted((r for r in records if r is not None), key=lambda r: r["student"])


def _grade_all(todo: list[Submission], out: Path, jobs: int, limits: Limits,
               progress: Progress | None, warm: bool, visibility: str) -> None:
    jobs = max(1, min(jobs, len(todo)))
    spare = frozenset(reap.children())  # a host process's own children are not ours
    stop = threading.Event()
    servers = ServerPool(jobs) if warm else None
    runner = _stoppable(servers.run if servers else run_request, stop)
    executor = ThreadPoolExecutor(max_workers=jobs, thread_name_prefix="astar-grade")
    try:
        futures = {executor.submit(grade_one, s, limits, runner): s for s in todo}
        # Records are written here, in the main thread, and only here: once an
        # interrupt leaves this loop, nothing else reaches the disk.
        for future in as_completed(futures):
            record = future.result()
            write_student(out, record, visibility)
            if progress:
                progress(futures[future], record)
    except BaseException:
        stop.set()
        reap.kill_descendants(spare)  # in-flight runs end now, as crashes nobody saves
        executor.shutdown(wait=True, cancel_futures=True)
        reap.kill_descendants(spare)  # and the servers the pool started to replace them
        raise
    finally:
        executor.shutdown(wait=True, cancel_futures=True)
        if servers:
            servers.close()


def _stoppable(runner: Runner, stop: threading.Event) -> Runner:
    """``runner`` that refuses to start, or to return, once ``stop`` is set."""
    def run(source: bytes, request: dict, limits: Limits):
        if stop.is_set():
            raise Interrupted
        outcome = runner(source, request, limits)
        if stop.is_set():
            raise Interrupted
        return outcome

    return run
