"""Grade a list of submissions into an output folder, resumably.

A student whose finished record is already in the folder, for the same file
and the same rubric, is skipped unless ``force`` is set; every other student
is graded and written as soon as they are done. grades.csv is then rebuilt
from the records, so a batch interrupted at any point and run again ends
with exactly one row per student.
"""

from __future__ import annotations

import hashlib
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from autograder import __version__
from autograder.judge.engine import Runner, SubmissionResult, grade_source
from autograder.judge.rubric import GROUPS, all_tests
from autograder.sandbox.limits import Limits
from autograder.sandbox.pool import ServerPool
from autograder.sandbox.runner import run_request

from .discover import Submission
from .outputs import atomic_write, grades_csv, read_record, write_student

MAX_SOURCE_BYTES = 1024 * 1024


def rubric_version() -> str:
    """A fingerprint of the rubric: names and points of every test."""
    text = "|".join(f"{t.name}:{t.points}" for t in all_tests()) + __version__
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def source_of(submission: Submission) -> tuple[bytes | None, str | None]:
    """The submission's bytes, or the reason it has none."""
    if submission.path is None:
        return None, submission.problem
    try:
        size = submission.path.stat().st_size
        if size > MAX_SOURCE_BYTES:
            return None, f"{submission.path.name} is {size} bytes; the limit is 1 MiB"
        return submission.path.read_bytes(), None
    except OSError as error:
        return None, f"cannot read {submission.path}: {error.strerror}"


def record_of(submission: Submission, source: bytes | None, result: SubmissionResult,
              seconds: float) -> dict:
    """The plain-data record of one graded student."""
    return {
        "student": submission.student,
        "origin": submission.origin,
        "note": submission.note,
        "source_sha256": hashlib.sha256(source).hexdigest() if source is not None else None,
        "rubric": rubric_version(),
        "status": result.status,
        "message": result.message,
        "total": round(result.total, 4),
        "max": result.max_total,
        "subtotals": {group: round(result.subtotal(group), 4) for group in GROUPS},
        "tests": [{
            "name": t.name, "stub": t.stub, "score": t.score, "max_score": t.max_score,
            "output": t.output, "hidden": t.hidden, "evidence": t.evidence,
            "misconception": t.misconception,
        } for t in result.tests],
        "seconds": round(seconds, 3),
    }


def no_submission_result(student: str, problem: str) -> SubmissionResult:
    """A result with every test at 0 for a student with nothing to grade."""
    from autograder.judge.engine import TestResult

    tests = [TestResult(t.name, t.stub, 0.0, t.points, f"Not graded: {problem}.", t.hidden)
             for t in all_tests()]
    return SubmissionResult(student, "no_submission", problem, tests)


def grade_one(submission: Submission, limits: Limits, runner: Runner = run_request) -> dict:
    """Grade one submission and return its record (never raises for the student)."""
    started = time.monotonic()
    source, problem = source_of(submission)
    if source is None:
        result = no_submission_result(submission.student, problem)
    else:
        try:
            result = grade_source(submission.student, source, limits, runner=runner)
        except Exception as error:  # noqa: BLE001 - the grader's fault, but keep the row
            result = no_submission_result(submission.student,
                                          f"the grader failed ({type(error).__name__}: "
                                          f"{error})")
            result.status = "grader_error"
    return record_of(submission, source, result, time.monotonic() - started)


def is_done(out: Path, submission: Submission) -> bool:
    """True if the folder holds a finished record for this very file and rubric."""
    record = read_record(out, submission.student)
    if record is None:
        return False
    source, _ = source_of(submission)
    digest = hashlib.sha256(source).hexdigest() if source is not None else None
    return record.get("source_sha256") == digest and record.get("rubric") == rubric_version()


def run_batch(submissions: list[Submission], out: Path, jobs: int, force: bool,
              limits: Limits | None = None,
              progress: Callable[[Submission, dict | None], None] | None = None,
              warm: bool = True) -> list[dict]:
    """Grade every submission not already done; return all records, sorted.

    With ``warm`` (the default) each job has a warm probe server that forks
    one child per run; without it every run starts a fresh interpreter.
    """
    limits = limits or Limits()
    out.mkdir(parents=True, exist_ok=True)
    todo = [s for s in submissions if force or not is_done(out, s)]
    for submission in submissions:
        if submission not in todo and progress:
            progress(submission, None)
    if todo:
        _grade_all(todo, out, jobs, limits, progress, warm)
    records = [read_record(out, s.student) for s in submissions]
    missing = [s.student for s, r in zip(submissions, records, strict=True) if r is None]
    if missing:  # cannot happen unless the folder is changed under us; say so loudly
        print(f"astar-kit: no record for {', '.join(missing)}", file=sys.stderr)
    records = [r for r in records if r is not None]
    atomic_write(out / "grades.csv", grades_csv(records))
    return sorted(records, key=lambda r: r["student"])


def _grade_all(todo, out: Path, jobs: int, limits: Limits, progress, warm: bool) -> None:
    jobs = max(1, min(jobs, len(todo)))
    servers = ServerPool(jobs) if warm else None
    runner = servers.run if servers else run_request
    try:
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            futures = {pool.submit(grade_one, s, limits, runner): s for s in todo}
            for future in as_completed(futures):
                record = future.result()
                write_student(out, record)
                if progress:
                    progress(futures[future], record)
    finally:
        if servers:
            servers.close()
