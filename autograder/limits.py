"""Resource limits and confinement switches of a probe process.

``Limits`` travels with every request (as plain data), so the budgets and the
hardening layers of a run are chosen by the judge, not by the process that
serves it. docs/security.md describes each layer and the test that covers it.

It is the one piece of configuration both sides of the trust boundary read:
the judge and the batch choose it, the sandbox (``autograder.sandbox``)
passes it on and enforces the wall-clock budgets, and the probe applies the
rest to itself (``autograder.probe.confinement``: the layers, the rlimits).
So it lives in neither package and holds only data, no system call: the
grader's side imports it without importing code that runs in the probe, and
the probe without importing the grader's.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

# The hardening layers, each switchable on its own (see Limits.layer).
LAYERS = ("audit_hook", "landlock", "drop_privileges", "private_network", "private_ipc",
          "seccomp", "reap_escapees")


@dataclass(frozen=True)
class Limits:
    """Budgets and confinement of one probe process.

    Attributes
    ----------
    load_seconds : float
        Wall-clock budget for starting up and importing the submission.
    case_seconds : float
        Default wall-clock budget of one case (a case may ask for its own).
    run_seconds : float
        Wall-clock budget of one request (all the runs of one group together).
    cpu_seconds : int
        RLIMIT_CPU of a process (a backstop below the wall clock).
    memory_bytes : int
        RLIMIT_AS of a process.
    file_bytes : int
        RLIMIT_FSIZE: the largest file the process may write.
    open_files : int
        RLIMIT_NOFILE.
    processes : int
        RLIMIT_NPROC. The kernel counts it per user and ignores it for root,
        so it bites only once the probe runs as an unprivileged user.
    output_bytes : int
        How much of stdout and stderr is kept (the rest is read and dropped).
    hardened : bool
        Master switch of the layers below; off, a run has only the process,
        working directory, rlimits, timeouts and output cap.
    audit_hook : bool
        Install the Python audit hook of ``autograder.probe.guard`` before
        the submission is imported.
    landlock : bool
        Confine file access (and TCP, and signals) with Linux Landlock, when
        the kernel has it.
    drop_privileges : bool
        When started as root, run the probe as ``sandbox_uid``.
    private_network : bool
        When started as root, run the probe in a new, empty network namespace.
    private_ipc : bool
        When started as root, run each probe in IPC and UTS namespaces of its
        own: System V segments, semaphores and message queues it makes die
        with it and it sees none of another run's.
    seccomp : bool
        Refuse the system calls the homework never needs (``probe/confinement/seccomp.py``).
    reap_escapees : bool
        After each run, kill every process the run left behind, including
        those that left the process group (the serving process is a child
        subreaper).
    sandbox_uid, sandbox_gid : int
        The unprivileged user and group (default: nobody, nogroup).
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
    hardened: bool = True
    audit_hook: bool = True
    landlock: bool = True
    drop_privileges: bool = True
    private_network: bool = True
    private_ipc: bool = True
    seccomp: bool = True
    reap_escapees: bool = True
    sandbox_uid: int = 65534
    sandbox_gid: int = 65534

    def layer(self, name: str) -> bool:
        """True if hardening layer ``name`` (one of LAYERS) is asked for."""
        if name not in LAYERS:
            raise ValueError(f"unknown hardening layer {name!r}")
        return self.hardened and getattr(self, name)


def only_layers(limits: Limits, *names: str) -> Limits:
    """A copy of ``limits`` with exactly the hardening layers ``names`` on."""
    for name in names:
        limits.layer(name)  # validates the name
    return replace(limits, hardened=True, **{n: n in names for n in LAYERS})


def limits_to_dict(limits: Limits) -> dict:
    """Limits as plain data, to travel inside a request."""
    return asdict(limits)
