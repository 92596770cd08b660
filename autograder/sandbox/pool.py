"""Warm probe servers for the judge: one per concurrent grading job.

``ServerPool.run`` has the signature of ``runner.run_request``: it hands the
request to an idle server and waits for its answer. A server that dies (a
child may try to kill it) is replaced, and the request it was serving is
reported as crashed: nothing is lost and nothing hangs.
"""

from __future__ import annotations

import atexit
import base64
import json
import os
import queue
import select
import shutil
import subprocess
import sys
import tempfile
import time
from functools import cache

from autograder.limits import Limits, limits_to_dict

from . import reaper
from .runner import RunOutcome
from .server import STARTER_ENV
from .spawn import CHILD_ENV
from .workdir import PARENT_ENV, new_sandbox_parent

GRACE_SECONDS = 30.0
@cache
def _matplotlib_config() -> str:
    """One matplotlib configuration folder for every server of this process.

    Matplotlib builds its font list in it on first import; sharing the
    folder builds it once instead of at every server start.
    """
    path = tempfile.mkdtemp(prefix="astar-mpl-")
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


class ProbeServer:
    """One warm server process and its control pipes.

    The server dies with the thread that started it (``PR_SET_PDEATHSIG``):
    start servers from a thread that outlives them.
    """

    def __init__(self):
        config = _matplotlib_config()
        self.sandbox_dir = new_sandbox_parent()
        env = {"PATH": "/usr/bin:/bin", "HOME": config, "MPLCONFIGDIR": config,
               PARENT_ENV: str(self.sandbox_dir), STARTER_ENV: str(os.getpid()), **CHILD_ENV}
        self.process = subprocess.Popen(
            [sys.executable, "-I", "-m", "autograder.sandbox.server"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, start_new_session=True)

    def run(self, submission: bytes, request: dict, limits: Limits) -> RunOutcome:
        """Serve one request; a dead or stuck server yields a crashed outcome."""
        message = {"submission": base64.b64encode(submission).decode(), "request": request,
                   "limits": limits_to_dict(limits)}
        try:
            self.process.stdin.write(json.dumps(message).encode() + b"\n")
            self.process.stdin.flush()
            outcome = self._read_outcome(time.monotonic() + limits.run_seconds + GRACE_SECONDS)
        except (OSError, ValueError, KeyError, TypeError):  # not an outcome at all
            outcome = None
        if outcome is None:
            self.kill()  # a server that answered badly is not given another run
            return _crashed(request, "the process serving this run died or stopped "
                                     "answering (it was replaced)")
        return outcome

    def _read_outcome(self, deadline: float) -> RunOutcome | None:
        """The outcome the server writes (see ``RunOutcome.to_wire``), or None."""
        header = self._read_line(deadline)
        if not header.endswith(b"\n"):
            return None
        count = len(json.loads(header)["observations"])
        # The server writes the whole outcome at once: the rest follows at once.
        lines = [self.process.stdout.readline() for _ in range(count)]
        if not all(line.endswith(b"\n") for line in lines):
            return None
        return RunOutcome.from_wire(header, [line[:-1] for line in lines])

    def _read_line(self, deadline: float) -> bytes:
        stream = self.process.stdout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return b""
            ready, _, _ = select.select([stream], [], [], remaining)
            if ready:
                return stream.readline()

    def kill(self) -> None:
        """Stop the server at once (the pool then replaces it)."""
        reaper.kill_group(self.process.pid)
        self.process.wait()

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def close(self) -> None:
        if self.alive:
            self.process.stdin.close()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                reaper.kill_group(self.process.pid)
                self.process.wait()
        for stream in (self.process.stdin, self.process.stdout):
            try:
                stream.close()
            except OSError:
                pass
        shutil.rmtree(self.sandbox_dir, ignore_errors=True)


def run_fresh(submission: bytes, request: dict, limits: Limits) -> RunOutcome:
    """Serve one request in a server of its own, started for it and stopped after.

    This is the runner without a warm pool: it costs an interpreter start,
    and keeps every guarantee of the pool (the server forks the probes and
    reaps what they leave behind).
    """
    server = ProbeServer()
    try:
        return server.run(submission, request, limits)
    finally:
        server.close()


def _crashed(request: dict, detail: str) -> RunOutcome:
    failures = {case["id"]: {"kind": "crashed", "detail": detail} for case in request["cases"]}
    return RunOutcome(failures=failures)


class ServerPool:
    """A fixed number of warm servers shared by grading threads."""

    def __init__(self, size: int):
        self.idle: queue.Queue[ProbeServer] = queue.Queue()
        for _ in range(max(1, size)):
            self.idle.put(ProbeServer())

    def run(self, submission: bytes, request: dict, limits: Limits) -> RunOutcome:
        server = self.idle.get()
        try:
            outcome = server.run(submission, request, limits)
        finally:
            if not server.alive:
                server.close()
                server = ProbeServer()
            self.idle.put(server)
        return outcome

    def pids(self) -> list[int]:
        """The process ids of the idle servers (for measuring what they cost)."""
        return [server.process.pid for server in list(self.idle.queue)]

    def close(self) -> None:
        while not self.idle.empty():
            self.idle.get().close()

    def __enter__(self) -> ServerPool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
