"""Run a request in probe processes and gather the events they send.

A request lists cases. One process serves them in order; when a case
exceeds its budget or the process dies, the process group is killed, that
case is marked, and a fresh process takes the remaining cases. So a hanging
case costs its own points and the others still run.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from .limits import Limits, apply_limits
from .workdir import GIVEN, SUBMISSION, make_workdir, remove_workdir


@dataclass
class RunOutcome:
    """What a request produced.

    Attributes
    ----------
    load_error : dict or None
        ``{"kind": ..., "error": {...}}`` when the submission could not be
        loaded (then no case ran).
    observations : dict
        Case id -> the observation the probe sent.
    failures : dict
        Case id -> ``{"kind": "timeout" | "crashed" | "not_run", "detail": str}``.
    output : str
        The first bytes of what the processes printed (for the instructor).
    """

    load_error: dict | None = None
    observations: dict[str, dict] = field(default_factory=dict)
    failures: dict[str, dict] = field(default_factory=dict)
    output: str = ""


def run_request(submission: bytes, request: dict, limits: Limits) -> RunOutcome:
    """Serve every case of ``request`` on ``submission``; never raises for
    anything the submission does."""
    outcome = RunOutcome()
    pending = list(request["cases"])
    deadline = time.monotonic() + limits.run_seconds
    while pending and outcome.load_error is None:
        if time.monotonic() >= deadline:
            for case in pending:
                outcome.failures[case["id"]] = {
                    "kind": "not_run", "detail": "the submission's time budget ran out"}
            break
        served = _serve(submission, {**request, "cases": pending}, limits, outcome, deadline)
        pending = pending[served:]
    return outcome


def _serve(submission: bytes, request: dict, limits: Limits, outcome: RunOutcome,
           deadline: float) -> int:
    """Run one process on the request's cases; return how many it settled."""
    workdir = make_workdir(submission)
    read_fd, write_fd = os.pipe()
    try:
        process = _start(workdir, write_fd, limits)
        os.close(write_fd)
        output = _OutputSink(process, limits.output_bytes)
        try:
            _send_request(process, request, workdir)
            return _collect(process, read_fd, request["cases"], limits, outcome, deadline)
        finally:
            _kill_group(process)
            process.wait()
            outcome.output += output.text()
    finally:
        os.close(read_fd)
        remove_workdir(workdir)


def _start(workdir: Path, channel_fd: int, limits: Limits) -> subprocess.Popen:
    env = {
        "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
        "HOME": str(workdir),
        "MPLBACKEND": "Agg",
        "MPLCONFIGDIR": str(workdir / ".matplotlib"),
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "PYTHONHASHSEED": "0",
        "PYTHONDONTWRITEBYTECODE": "1",
    }
    return subprocess.Popen(
        [sys.executable, "-I", "-m", "autograder.probe", str(channel_fd)],
        cwd=workdir, env=env, pass_fds=(channel_fd,),
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        preexec_fn=lambda: apply_limits(limits),
    )


def _send_request(process: subprocess.Popen, request: dict, workdir: Path) -> None:
    payload = {**request, "workdir": str(workdir), "submission": str(workdir / SUBMISSION),
               "given": str(workdir / GIVEN)}
    try:
        process.stdin.write(json.dumps(payload).encode())
        process.stdin.close()
    except (BrokenPipeError, OSError):
        pass  # the process died at start; _collect reports it


def _collect(process, read_fd: int, cases: list[dict], limits: Limits,
             outcome: RunOutcome, deadline: float) -> int:
    """Read events until the process is done, dies or overruns; return the
    number of cases settled (observed or failed)."""
    reader = _LineReader(read_fd)
    settled = 0
    current = None
    budget_end = min(time.monotonic() + limits.load_seconds, deadline)
    loaded = False
    while True:
        event = reader.next_event(budget_end)
        if event is _TIMEOUT or event is _CLOSED:
            kind = "timeout" if event is _TIMEOUT else "crashed"
            detail = _failure_detail(kind, process, budget_end, deadline)
            if not loaded:
                outcome.load_error = {"kind": kind, "error": {"type": kind, "message": detail}}
                return len(cases)
            if current is None:
                return settled
            outcome.failures[current] = {"kind": kind, "detail": detail}
            return settled + 1
        name = event.get("event")
        if name == "loaded":
            loaded = True
        elif name == "load_error":
            outcome.load_error = {"kind": event.get("kind"), "error": event.get("error")}
            return len(cases)
        elif name == "case_start":
            current = event.get("id")
            budget = cases[settled].get("budget", limits.case_seconds)
            budget_end = min(time.monotonic() + budget, deadline)
        elif name == "case_result" and event.get("id") == cases[settled]["id"]:
            outcome.observations[event["id"]] = event.get("obs")
            settled += 1
            current = None
        elif name == "done":
            return settled


def _failure_detail(kind: str, process, budget_end: float, deadline: float) -> str:
    if kind == "timeout":
        which = "the submission's" if budget_end >= deadline else "its"
        return f"stopped after exceeding {which} time budget"
    code = process.poll()
    if code is None:
        _kill_group(process)
        code = process.wait()
    if code < 0:
        return f"the process was killed by signal {signal.Signals(-code).name}"
    return f"the process exited with code {code}"


def _kill_group(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


_TIMEOUT = object()
_CLOSED = object()


class _LineReader:
    """Reads JSON lines from the channel with a deadline per event."""

    MAX_LINE = 64 * 1024 * 1024

    def __init__(self, fd: int):
        self.fd = fd
        self.buffer = b""
        self.selector = selectors.DefaultSelector()
        self.selector.register(fd, selectors.EVENT_READ)

    def next_event(self, until: float):
        while b"\n" not in self.buffer:
            remaining = until - time.monotonic()
            if remaining <= 0 or not self.selector.select(remaining):
                return _TIMEOUT
            chunk = os.read(self.fd, 1 << 16)
            if not chunk:
                return _CLOSED
            self.buffer += chunk
            if len(self.buffer) > self.MAX_LINE:
                return _CLOSED
        line, self.buffer = self.buffer.split(b"\n", 1)
        try:
            event = json.loads(line)
        except ValueError:
            return {"event": "garbled"}
        return event if isinstance(event, dict) else {"event": "garbled"}


class _OutputSink:
    """Drains the process's stdout so it never blocks; keeps the first bytes."""

    def __init__(self, process: subprocess.Popen, keep: int):
        self.keep = keep
        self.data = bytearray()
        self.thread = threading.Thread(target=self._drain, args=(process.stdout,), daemon=True)
        self.thread.start()

    def _drain(self, stream) -> None:
        fd = stream.fileno()
        for chunk in iter(lambda: os.read(fd, 1 << 16), b""):
            room = self.keep - len(self.data)
            if room > 0:
                self.data += chunk[:room]

    def text(self) -> str:
        self.thread.join(timeout=5)
        return self.data.decode(errors="replace")
