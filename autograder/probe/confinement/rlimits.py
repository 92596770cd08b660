"""The resource limits a probe sets on itself, once its privileges are dropped."""

from __future__ import annotations

import resource

from autograder.limits import Limits


def apply_limits(limits: Limits) -> None:
    """Set the rlimits of the calling process (the probe, before student code).

    Call it after dropping privileges: RLIMIT_NPROC counts the processes of
    the real user, and an unprivileged process can only lower its limits.
    """
    pairs = {
        resource.RLIMIT_CPU: limits.cpu_seconds,
        resource.RLIMIT_AS: limits.memory_bytes,
        resource.RLIMIT_FSIZE: limits.file_bytes,
        resource.RLIMIT_NOFILE: limits.open_files,
        resource.RLIMIT_NPROC: limits.processes,
        resource.RLIMIT_CORE: 0,
    }
    for which, value in pairs.items():
        resource.setrlimit(which, (value, value))
