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
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from autograder.limits import Limits, limits_to_dict

from . import reaper
from .spawn import Child
from .workdir import GIVEN, SUBMISSION, make_workdir, remove_workdir

Spawner = Callable[[Path, dict], Child]


def decode_observation(raw: bytes) -> dict:
    """The observation a probe sent as one JSON line, or a marker of why not."""
    try:
        value = json.loads(raw)
    except (ValueError, RecursionError):  # garbage, or nesting beyond any need
        return {"unencodable_observation": "not valid JSON"}
    return value if isinstance(value, dict) else {
        "unencodable_observation": "not a JSON object"}


class RawObservations(Mapping):
    """Case id -> observation, kept as the bytes the probe sent.

    The sandbox passes observations on without reading them (a probe
    server neither decodes nor re-encodes hundreds of kilobytes of trace);
    each is decoded, once, when the judge first reads it.
    """

    def __init__(self, raw: dict[str, bytes] | None = None):
        self.raw: dict[str, bytes] = dict(raw or {})
        self._decoded: dict[str, dict] = {}

    def __getitem__(self, case_id: str) -> dict:
        if case_id not in self._decoded:
            self._decoded[case_id] = decode_observation(self.raw[case_id])
        return self._decoded[case_id]

    def __iter__(self) -> Iterator[str]:
        return iter(self.raw)

    def __len__(self) -> int:
        return len(self.raw)


def encoded_observation(observations: Mapping, case_id: str) -> bytes:
    """The JSON bytes of one observation: as received, or encoded now."""
    if isinstance(observations, RawObservations):
        return observations.raw[case_id]
    return json.dumps(observations[case_id]).encode()


@dataclass
class RunOutcome:
    """What a request produced.

    Attributes
    ----------
    load_error : dict or None
        ``{"kind": ..., "error": {...}}`` when the submission could not be
        loaded (then no case ran).
    observations : Mapping
        Case id -> the observation the probe sent (``RawObservations`` when
        it comes from a probe: decoded on first read).
    failures : dict
        Case id -> ``{"kind": "timeout" | "crashed" | "not_run", "detail": str}``.
    output : str
        The first bytes of what the processes printed (for the instructor).
    layers : list of str or None
        The hardening layers that were in force in every process of the
        request (as the probe reported them before running student code).
    """

    load_error: dict | None = None
    observations: Mapping[str, dict] = field(default_factory=RawObservations)
    failures: dict[str, dict] = field(default_factory=dict)
    output: str = ""
    layers: list[str] | None = None

    def release(self) -> None:
        """Forget the observations once judged (the failures and the rest stay)."""
        self.observations = RawObservations()

    def to_wire(self) -> bytes:
        """The outcome as a header line, then one line per observation.

        The observations travel as the probe encoded them: a server never
        decodes or re-encodes them (each is one line: JSON escapes newlines).
        """
        ids = list(self.observations)
        header = {"load_error": self.load_error, "failures": self.failures,
                  "output": self.output, "layers": self.layers, "observations": ids}
        lines = [json.dumps(header).encode()]
        lines += [encoded_observation(self.observations, i) for i in ids]
        return b"\n".join(lines) + b"\n"

    @classmethod
    def from_wire(cls, header: bytes, lines: list[bytes]) -> RunOutcome:
        """The outcome ``to_wire`` wrote: its header and its observation lines."""
        data = json.loads(header)
        ids = data.pop("observations")
        return cls(observations=RawObservations(dict(zip(ids, lines, strict=True))), **data)


def run_request(submission: bytes, request: dict, limits: Limits,
                spawner: Spawner | None = None) -> RunOutcome:
    """Serve every case of ``request`` on ``submission``; never raises for
    anything the submission does.

    Without a ``spawner``, the request goes to a fresh probe server (a new
    interpreter that forks the probes and reaps what they leave behind);
    with one (``spawn.spawn_fork`` in a server, ``spawn.spawn_interpreter``)
    this process starts the probes itself.
    """
    if spawner is None:
        from .pool import run_fresh  # the pool imports this module

        return run_fresh(submission, request, limits)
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
        if served == 0 and outcome.load_error is None:
            # The process ended (or forged "done") before settling a case:
            # that case fails, so every process makes progress.
            outcome.failures.setdefault(pending[0]["id"], {
                "kind": "crashed", "detail": "the process stopped before finishing the case"})
            served = 1
        pending = pending[served:]
    return outcome


def _serve(submission: bytes, request: dict, limits: Limits, outcome: RunOutcome,
           deadline: float, spawner: Spawner) -> int:
    """Run one process on the request's cases; return how many it settled."""
    dropping = limits.layer("drop_privileges") and os.geteuid() == 0
    workdir = make_workdir(submission, (limits.sandbox_uid, limits.sandbox_gid)
                           if dropping else None)
    payload = {**request, "workdir": str(workdir), "submission": str(workdir / SUBMISSION),
               "given": str(workdir / GIVEN), "limits": limits_to_dict(limits),
               "parent": os.getpid()}
    reaping = limits.layer("reap_escapees") and reaper.is_subreaper()
    child = spawner(workdir, payload)
    collector = _Collector(child, limits.output_bytes)
    try:
        return collector.collect(request["cases"], limits, outcome, deadline)
    finally:
        child.kill()
        child.wait()
        if reaping:
            reaper.reap_children()
        _merge_layers(outcome, collector.layers, reaping)
        outcome.output += collector.output()
        # Close the selector now: left to the garbage collector, its epoll
        # descriptor would be closed by number later, in a forked probe,
        # where that number may by then belong to something else.
        collector.selector.close()
        child.close()
        remove_workdir(workdir)


def _merge_layers(outcome: RunOutcome, reported: list[str] | None, reaping: bool) -> None:
    """Keep the layers every process of the request had."""
    if reported is None:
        return  # the process died before reporting (it ran no student code)
    layers = sorted({*reported, *(["reap_escapees"] if reaping else [])})
    outcome.layers = layers if outcome.layers is None else [
        name for name in outcome.layers if name in layers]


class _Collector:
    """Reads the channel (JSON lines) and the output pipe of one child."""

    # The largest answer a rubric case can have is a few hundred kilobytes (a
    # full trace of the 8-connected replay); a line far beyond that is no
    # answer, and is never decoded.
    MAX_LINE = 4 * 1024 * 1024

    def __init__(self, child: Child, keep: int):
        self.child = child
        self.keep = keep
        self.buffer = bytearray()
        self.start = self.scanned = 0
        self.printed = bytearray()
        self.layers: list[str] | None = None
        self.overflowed = False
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
            if name == "sandbox" and not loaded and self.layers is None:
                # Sent before any student code runs; a later copy is forged.
                reported = event.get("layers")
                self.layers = [str(x) for x in reported] if isinstance(reported, list) else []
            elif name == "loaded":
                loaded = True
            elif name == "load_error":
                outcome.load_error = _load_error(event)
                return len(cases)
            elif name == "case_start" and settled < len(cases):
                current = cases[settled]["id"]
                budget = cases[settled].get("budget", limits.case_seconds)
                budget_end = min(time.monotonic() + budget, deadline)
            elif name == "case_result" and current and event.get("id") == current:
                # The observation is the next line, kept as sent (see RawObservations).
                line = self.next_line(budget_end)
                if not isinstance(line, bytes):
                    continue  # the next round reports the overrun or the death
                outcome.observations.raw[current] = line
                settled, current = settled + 1, None
            elif name == "done":
                return settled

    def next_event(self, until: float):
        """The next event of the channel, decoded, or _TIMEOUT / _CLOSED."""
        line = self.next_line(until)
        return _decode(line) if isinstance(line, bytes) else line

    def next_line(self, until: float):
        """The next line of the channel (bytes), or _TIMEOUT / _CLOSED.

        The deadline is checked before every line, so a child that floods
        the channel cannot outlive its budget; the buffer is scanned once
        (a bytearray and a read position), so a flood costs linear time.
        """
        while True:
            if time.monotonic() >= until:
                return _TIMEOUT
            end = self.buffer.find(b"\n", max(self.start, self.scanned))
            if end >= 0:
                line = bytes(self.buffer[self.start:end])
                self.start = self.scanned = end + 1
                if self.start > (1 << 20):
                    del self.buffer[:self.start]
                    self.start = self.scanned = 0
                return line
            self.scanned = len(self.buffer)
            if len(self.buffer) - self.start > self.MAX_LINE:
                self.overflowed = True
                return _CLOSED
            ready = self.selector.select(until - time.monotonic())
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
        if self.overflowed:
            return (f"it sent a line of more than {self.MAX_LINE // 2**20} MiB, more than any "
                    "answer of a case can be, and was stopped")
        if code < 0:
            return f"the process was killed by signal {signal.Signals(-code).name}"
        return f"the process exited with code {code}"


LOAD_ERROR_KINDS = ("syntax_error", "import_error", "missing_class", "crashed",
                    "sandbox_error")


def _load_error(event: dict) -> dict:
    """A load error as plain, known data: the submission can forge the event."""
    kind = event.get("kind")
    error = event.get("error")
    error = error if isinstance(error, dict) else {}
    return {"kind": kind if kind in LOAD_ERROR_KINDS else "import_error",
            "error": {"type": str(error.get("type"))[:100],
                      "message": str(error.get("message"))[:500]}}


def _decode(line: bytes) -> dict:
    try:
        event = json.loads(line)
    except (ValueError, RecursionError):  # garbage, or nesting beyond any need
        return {"event": "garbled"}
    return event if isinstance(event, dict) else {"event": "garbled"}


_TIMEOUT = object()
_CLOSED = object()
