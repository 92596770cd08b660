"""Grading worker processes: each grades and renders students with its own probe server.

The batch's jobs run in worker processes (``python -m autograder.grade.workers``),
so the judge's share of the work (replays, pictures, pages) runs on every
core instead of in threads of one process under one interpreter lock. A
worker owns one warm probe server (or none, for cold runs) for its whole
life; it grades a student, renders their files and sends both back. It
never writes to the output folder: only the batch does.

Workers are trusted (they never run student code: their probe servers
do), and so is the channel: a pickled ``(submission, limits, visibility)``
on the worker's stdin, a pickled ``(record, files)`` back on its stdout.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import pickle
import queue
import resource
import signal
import subprocess
import sys
import time

from autograder.judge.engine import Runner
from autograder.limits import Limits
from autograder.record import GradingRecord

from .outputs import results_file, student_files
from .records import empty_result, grade_one, record_of, source_of
from .submission import Submission

Graded = tuple[GradingRecord, dict[str, bytes]]
# The judge's budgets for one student: what judging and drawing may cost in CPU
# time (waiting for the probe is not counted), and the memory of a worker. An
# honest submission needs a second or two and a few hundred MiB.
JUDGE_CPU_SECONDS = 120.0
WORKER_MEMORY_BYTES = 8 * 1024**3


class OverBudget(BaseException):
    """Raised in a worker when judging one student runs out of its CPU budget.

    A BaseException, so that no handler of the judge's turns it into a
    verdict: the student gets a ``judge_budget`` row.
    """


@contextlib.contextmanager
def cpu_budget(seconds: float):
    """Raise OverBudget in this thread once the process used ``seconds`` of CPU."""
    def expired(signum, frame):
        raise OverBudget

    previous = signal.signal(signal.SIGPROF, expired)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, previous)


class Stopped(BaseException):
    """Raised in a grading thread once the pool is stopping.

    A BaseException, so that nothing on the way turns it into a row: a
    student whose grading was cut short is graded again on the next run.
    """


def grade(submission: Submission, limits: Limits, visibility: str, runner: Runner,
          cpu_seconds: float = JUDGE_CPU_SECONDS, secret: bytes | None = None) -> Graded:
    """The record of ``submission`` and its rendered files (see ``student_files``).

    Drawing the feedback reads what the submission returned; should it fail
    (the kit's fault), the student keeps a ``grader_error`` row, the scores
    and results.json, and the batch goes on. Judging and drawing together
    have ``cpu_seconds`` of CPU and the worker's memory; a student who
    exhausts either gets a ``judge_budget`` row, and the worker goes on.
    """
    started = time.monotonic()
    try:
        with cpu_budget(cpu_seconds):
            return _drawn(grade_one(submission, limits, runner, secret), visibility)
    except (OverBudget, MemoryError) as error:
        what = "CPU time" if isinstance(error, OverBudget) else "memory"
        problem = (f"judging this submission ran out of the grader's {what} budget (what it "
                   "returned was too large to judge); nothing was graded")
        result = empty_result(submission.student, "judge_budget", problem)
        record = record_of(submission, source_of(submission)[0], result,
                           time.monotonic() - started)
        return record, results_file(record, visibility)


def _drawn(record: GradingRecord, visibility: str) -> Graded:
    try:
        return record, student_files(record, visibility)
    except Exception as error:  # noqa: BLE001 - keep the row, say why the pages are missing
        record = dataclasses.replace(
            record, status="grader_error",
            message=f"{record.message}; the feedback pages could not be drawn "
                    f"({type(error).__name__}: {error})")
        return record, results_file(record, visibility)


class Worker:
    """One worker process and its pipes (the batch's side)."""

    def __init__(self, warm: bool):
        self.process = subprocess.Popen(
            [sys.executable, "-m", "autograder.grade.workers", "warm" if warm else "cold"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def grade(self, submission: Submission, limits: Limits, visibility: str,
              secret: bytes | None = None) -> Graded | None:
        """Have the worker grade one student; None if it died on the way."""
        try:
            pickle.dump((submission, limits, visibility, secret), self.process.stdin)
            self.process.stdin.flush()
            return pickle.load(self.process.stdout)
        except (OSError, EOFError, pickle.UnpicklingError):
            return None

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def close(self) -> None:
        """Let the worker finish (it stops its server), or kill it if it will not."""
        try:
            self.process.stdin.close()
        except OSError:
            pass
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process.stdout.close()


class WorkerPool:
    """A fixed number of workers shared by the batch's grading threads."""

    def __init__(self, size: int, warm: bool = True):
        self.warm = warm
        self.stopping = False
        self.idle: queue.Queue[Worker] = queue.Queue()
        for _ in range(max(1, size)):
            self.idle.put(Worker(warm))

    def grade(self, submission: Submission, limits: Limits, visibility: str,
              secret: bytes | None = None) -> Graded:
        """Grade one student on an idle worker; a worker that dies is replaced.

        The student of a worker that died keeps a row: a ``grader_error``
        (not saved if the batch is being stopped, see ``batch``).
        """
        if self.stopping:
            raise Stopped
        worker = self.idle.get()
        if not worker.alive and not self.stopping:  # died while idle: nothing was lost
            worker.close()
            worker = Worker(self.warm)
        graded = None
        try:
            graded = worker.grade(submission, limits, visibility, secret)
        finally:
            if not worker.alive or graded is None:
                worker.close()
                if self.stopping:
                    raise Stopped  # the batch killed it: no row, and no replacement
                worker = Worker(self.warm)
            self.idle.put(worker)
        if self.stopping:
            raise Stopped
        if graded is None:
            result = empty_result(submission.student, "grader_error",
                                  "the grading worker died while grading this submission")
            record = record_of(submission, None, result, 0.0)
            return record, student_files(record, visibility)
        return graded

    def stop(self) -> None:
        """From now on, grade nothing more and return nothing more."""
        self.stopping = True

    def close(self) -> None:
        while not self.idle.empty():
            self.idle.get().close()


def serve(warm: bool) -> None:
    """The worker's loop: grade what comes on stdin until it closes."""
    requests = os.fdopen(os.dup(0), "rb")
    replies = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # whatever a library prints goes to stderr, not into the channel
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the batch handles Ctrl-C and stops us
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (WORKER_MEMORY_BYTES, hard))
    servers = None
    if warm:
        from autograder.sandbox.pool import ServerPool

        servers = ServerPool(1)
        runner = servers.run
    else:
        from autograder.sandbox.runner import run_request

        runner = run_request
    try:
        while True:
            try:
                submission, limits, visibility, secret = pickle.load(requests)
            except (EOFError, pickle.UnpicklingError):
                return  # the batch is done, or gone
            graded = grade(submission, limits, visibility, runner, secret=secret)
            try:
                pickle.dump(graded, replies)
                replies.flush()
            except BrokenPipeError:
                return  # the batch is gone: nobody is left to tell
    finally:
        if servers:
            servers.close()


if __name__ == "__main__":
    serve(sys.argv[1:] == ["warm"])
