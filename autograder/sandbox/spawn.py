"""Two ways to start a probe process for one run.

``spawn_interpreter`` starts a fresh Python (``python -I -m autograder.probe``):
simple and independent, but each run pays for the interpreter and numpy.
``spawn_fork`` forks the current process, which must be the warm probe
server (numpy, matplotlib and the probe already imported, no thread
running): isolation then costs a fork, and the child goes straight to the
probe's side (``probe.session.serve_forked``). Either way the child gets a
new session (so the whole group can be killed), a fresh working directory,
the environment of ``child_env``, the observation channel and an output
pipe, and confines itself and applies its own rlimits before any student
code runs. Nothing of this module runs in the probe.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from . import reaper

CHILD_ENV = {
    "MPLBACKEND": "Agg",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "PYTHONHASHSEED": "0",
    "PYTHONDONTWRITEBYTECODE": "1",
}


class Child:
    """A running probe: its pid and the read ends of its two pipes."""

    def __init__(self, pid: int, channel_fd: int, output_fd: int):
        self.pid = pid
        self.channel_fd = channel_fd
        self.output_fd = output_fd
        self.returncode: int | None = None

    def poll(self) -> int | None:
        """The exit code (negative: killed by that signal), or None if running."""
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self) -> int:
        """Reap the process and return its exit code."""
        if self.returncode is None:
            _, status = os.waitpid(self.pid, 0)
            self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def kill(self) -> None:
        """Kill the child's whole process group (it is a session leader)."""
        reaper.kill_group(self.pid)

    def close(self) -> None:
        for fd in (self.channel_fd, self.output_fd):
            try:
                os.close(fd)
            except OSError:
                pass


def child_env(workdir: Path) -> dict[str, str]:
    """The whole environment of a probe: nothing of the grader's leaks in."""
    return {"PATH": "/usr/bin:/bin", "HOME": str(workdir),
            "MPLCONFIGDIR": str(workdir / ".matplotlib"), **CHILD_ENV}


def spawn_interpreter(workdir: Path, request: dict) -> Child:
    """Start ``python -I -m autograder.probe`` on ``request``."""
    channel_r, channel_w = os.pipe()
    process = subprocess.Popen(
        [sys.executable, "-I", "-m", "autograder.probe", str(channel_w)],
        cwd=workdir, env=child_env(workdir), pass_fds=(channel_w,),
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    os.close(channel_w)
    try:
        process.stdin.write(json.dumps(request).encode())
        process.stdin.close()
    except OSError:
        pass  # it died at once; the collector reports it
    return _PopenChild(process, channel_r)


class _PopenChild(Child):
    """A Child started by subprocess, which also reaps it."""

    def __init__(self, process: subprocess.Popen, channel_fd: int):
        super().__init__(process.pid, channel_fd, process.stdout.fileno())
        self.process = process

    def poll(self) -> int | None:
        self.returncode = self.process.poll()
        return self.returncode

    def wait(self) -> int:
        self.returncode = self.process.wait()
        return self.returncode

    def close(self) -> None:
        os.close(self.channel_fd)
        self.process.stdout.close()


def spawn_fork(workdir: Path, request: dict) -> Child:
    """Fork this (warm, single-threaded) process into a probe for ``request``."""
    channel_r, channel_w = os.pipe()
    output_r, output_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child becomes the probe at once and never returns
        try:
            from autograder.probe.session import serve_forked

            serve_forked(workdir, request, channel_w, output_w, child_env(workdir))
        finally:
            os._exit(70)
    os.close(channel_w)
    os.close(output_w)
    return Child(pid, channel_r, output_r)
