"""Resource limits applied to a probe process before it starts."""

from __future__ import annotations

import resource
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Limits:
    """Budgets of one probe process.

    Attributes
    ----------
    load_seconds : float
        Wall-clock budget for starting up and importing the submission.
    case_seconds : float
        Default wall-clock budget of one case (a case may ask for its own).
    run_seconds : float
        Wall-clock budget of one submission, all runs together.
    cpu_seconds : int
        RLIMIT_CPU of a process (a backstop below the wall clock).
    memory_bytes : int
        RLIMIT_AS of a process.
    file_bytes : int
        RLIMIT_FSIZE: the largest file the process may write.
    open_files : int
        RLIMIT_NOFILE.
    processes : int
        RLIMIT_NPROC (per user; effective only for an unprivileged user).
    output_bytes : int
        How much of stdout and stderr is kept (the rest is read and dropped).
    """

    load_seconds: float = 20.0
    case_seconds: float = 10.0
    run_seconds: float = 120.0
    cpu_seconds: int = 60
    memory_bytes: int = 2 * 1024**3
    file_bytes: int = 16 * 1024**2
    open_files: int = 64
    processes: int = 64
    output_bytes: int = 64 * 1024


def apply_limits(limits: Limits) -> None:
    """Set the rlimits of the calling process (the probe, before student code)."""
    pairs = {
        resource.RLIMIT_CPU: limits.cpu_seconds,
        resource.RLIMIT_AS: limits.memory_bytes,
        resource.RLIMIT_FSIZE: limits.file_bytes,
        resource.RLIMIT_NOFILE: limits.open_files,
        resource.RLIMIT_CORE: 0,
    }
    for which, value in pairs.items():
        resource.setrlimit(which, (value, value))


def limits_to_dict(limits: Limits) -> dict:
    """Limits as plain data, to travel inside a request."""
    return asdict(limits)
