"""Run a request in probe processes and gather the events they send.

A request lists cases. One process serves them in order; when a case
exceeds its budget or the process dies, the process group is killed, that
case is marked, and a fresh process takes the remaining cases. So a hanging
case costs its own points and the others still run. Only the observation
channel carries results; what the process prints is kept (capped) for the
instructor and never read as a result.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .limits import Limits, limits_to_dict
from .spawn import Child, spawn_interpreter
from .workdir import GIVEN, SUBMISSION, make_workdir, remove_workdir

Spawner = Callable[[Path, dict], Child]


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

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> RunOutcome:
        return cls(**data)


def run_request(submission: bytes, request: dict, limits: Limits,
                spawner: Spawner = spawn_interpreter) -> RunOutcome:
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
        served = _serve(submission, {**request, "cases": pending}, limits, outcome, deadline,
                        spawner)
        pending = pending[served:]
    return outcome


def _serve(submission: bytes, request: dict, limits: Limits, outcome: RunOutcome,
           deadline: float, spawner: Spawner) -> int:
    """Run one process on the request's cases; return how many it settled."""
    workdir = make_workdir(submission)
    payload = {**request, "workdir": str(workdir), "submission": str(workdir / SUBMISSION),
               "given": str(workdir / GIVEN), "limits": limits_to_dict(limits)}
    child = spawner(workdir, payload)
    collector = _Collector(child, limits.output_bytes)
    try:
        return collector.collect(request["cases"], limits, outcome, deadline)
    finally:
        child.kill()
        child.wait()
        outcome.output += collector.output()
        child.close()
        remove_workdir(workdir)


class _Collector:
    """Reads the channel (JSON lines) and the output pipe of one child."""

    MAX_LINE = 64 * 1024 * 1024

    def __init__(self, child: Child, keep: int):
        self.child = child
        self.keep = keep
        self.buffer = b""
        self.printed = bytearray()
        self.selector = selectors.DefaultSelector()
        self.selector.register(child.channel_fd, selectors.EVENT_READ, "channel")
        self.selector.register(child.output_fd, selectors.EVENT_READ, "output")

    def output(self) -> str:
        return self.printed.decode(errors="replace")

    def collect(self, cases: list[dict], limits: Limits, outcome: RunOutcome,
                deadline: float) -> int:
        """Read events until done, death or overrun; return the cases settled."""
        settled, current, loaded = 0, None, False
        budget_end = min(time.monotonic() + limits.load_seconds, deadline)
        while True:
            event = self.next_event(budget_end)
            if event in (_TIMEOUT, _CLOSED):
                kind = "timeout" if event is _TIMEOUT else "crashed"
                detail = self.failure_detail(kind, budget_end >= deadline)
                if not loaded:
                    outcome.load_error = {"kind": kind, "error": {"type": kind,
                                                                  "message": detail}}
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
            elif name == "case_start" and settled < len(cases):
                current = cases[settled]["id"]
                budget = cases[settled].get("budget", limits.case_seconds)
                budget_end = min(time.monotonic() + budget, deadline)
            elif name == "case_result" and current and event.get("id") == current:
                outcome.observations[current] = event.get("obs")
                settled, current = settled + 1, None
            elif name == "done":
                return settled

    def next_event(self, until: float):
        while b"\n" not in self.buffer:
            remaining = until - time.monotonic()
            if remaining <= 0:
                return _TIMEOUT
            ready = self.selector.select(remaining)
            if not ready:
                return _TIMEOUT
            for key, _ in ready:
                chunk = os.read(key.fd, 1 << 16)
                if key.data == "output":
                    self._keep_output(key.fd, chunk)
                elif not chunk:
                    return _CLOSED
                else:
                    self.buffer += chunk
            if len(self.buffer) > self.MAX_LINE:
                return _CLOSED
        line, self.buffer = self.buffer.split(b"\n", 1)
        try:
            event = json.loads(line)
        except ValueError:
            return {"event": "garbled"}
        return event if isinstance(event, dict) else {"event": "garbled"}

    def _keep_output(self, fd: int, chunk: bytes) -> None:
        if not chunk:
            self.selector.unregister(fd)
            return
        room = self.keep - len(self.printed)
        if room > 0:
            self.printed += chunk[:room]

    def failure_detail(self, kind: str, whole_budget: bool) -> str:
        if kind == "timeout":
            which = "the submission's" if whole_budget else "its"
            return f"stopped after exceeding {which} time budget"
        self.child.kill()
        code = self.child.wait()
        if code < 0:
            return f"the process was killed by signal {signal.Signals(-code).name}"
        return f"the process exited with code {code}"


_TIMEOUT = object()
_CLOSED = object()
