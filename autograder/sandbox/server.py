"""The warm probe server: ``python -I -m autograder.sandbox.server``.

It imports numpy, matplotlib, the probe and the kit's given code (the
released skeleton's helpers, never a canonical stub) once, then serves
requests read as JSON lines on stdin, answering each with an outcome on
stdout (``RunOutcome.to_wire``). For each run it forks a child (see
``spawn.spawn_fork``), so isolation costs a fork, not an interpreter start.
The server itself never runs student code and holds nothing of the judge:
it never imports ``autograder.judge``, the oracle or the reference, so a
forked child inherits none of them.

It is a child subreaper (see ``reaper``): whatever a run leaves behind,
even in another session, is re-parented to it and killed after the run.
"""

from __future__ import annotations

import base64
import gc
import json
import os
import sys

# The pid of the process that started the server (set by ``pool``).
STARTER_ENV = "ASTAR_KIT_SERVER_STARTER"


def _preload() -> None:
    """Import what every probe needs, before the first fork."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import numpy  # noqa: F401

    from autograder.probe.confinement import confine, landlock

    preload_given()

    # Computed once here, inherited by every forked probe.
    confine.landlock_readable()
    landlock.abi_version()


def preload_given() -> None:
    """Import the kit's given code once, before any fork.

    Every probe forked from the server then starts with the given module
    and ``utils`` already compiled (the very files each working directory
    holds), under the names the probe looks for, instead of compiling them
    again per run.
    """
    from autograder.assignment import FILENAME, resource_path
    from autograder.probe.session import GIVEN_MODULE, load_module

    load_module("utils", str(resource_path("given", "utils.py")))
    load_module(GIVEN_MODULE, str(resource_path("given", FILENAME)))


def main() -> None:
    """Serve until stdin closes, or until the process that started it ends."""
    from autograder.probe.confinement.confine import die_with_parent

    die_with_parent()
    if str(os.getppid()) != os.environ.get(STARTER_ENV, str(os.getppid())):
        os._exit(0)  # it ended before the request to die with it was made
    _preload()
    from autograder.limits import Limits
    from autograder.probe.confinement.confine import prepare_namespaces

    from .reaper import become_subreaper
    from .runner import run_request
    from .spawn import spawn_fork
    from .workdir import sandbox_parent

    become_subreaper()
    try:
        prepare_namespaces(str(sandbox_parent()))
    except OSError:
        pass  # each probe then makes its own namespaces, or reports why it cannot
    control_in = os.fdopen(os.dup(0), "rb")
    control_out = os.fdopen(os.dup(1), "wb")
    # Children get their own stdin/stdout; keep the control pipes off 0 and 1.
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 0)
    os.dup2(devnull, 1)
    for line in control_in:
        message = json.loads(line)
        # Objects that survive are moved out of the collector's reach, so a
        # forked probe's collections do not touch (and copy) the server's pages;
        # the last request's garbage is collected first, so none is kept for good.
        gc.collect()
        gc.freeze()
        outcome = run_request(base64.b64decode(message["submission"]), message["request"],
                              Limits(**message["limits"]), spawner=spawn_fork)
        control_out.write(outcome.to_wire())
        control_out.flush()
    # Nothing is left to flush (the pool removes the working directories'
    # parent): skip the interpreter's teardown of numpy and matplotlib, which
    # a fresh server per request would pay every time.
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
