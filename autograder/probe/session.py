"""One probe session: load the submission once, run the cases in order."""

from __future__ import annotations

import importlib.util
import json
import os
import sys
import types
from pathlib import Path

from autograder.assignment import MODULE

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib  # noqa: E402 - the backend must be chosen first

matplotlib.use("Agg")

from autograder.limits import Limits  # noqa: E402

from . import encode, guard  # noqa: E402
from .cases import run_case  # noqa: E402
from .compose import (  # noqa: E402
    MissingPart,
    canonical_functions,
    graded_class,
    student_class,
)
from .confinement.confine import confine, die_with_parent, inherited_fds  # noqa: E402
from .confinement.fsview import interpreter_view  # noqa: E402
from .confinement.rlimits import apply_limits  # noqa: E402

# Bound before any student code runs, so that patching json or os later does
# not change how observations leave the process.
_dumps = json.dumps
_write = os.write


class Channel:
    """The observation channel: a pipe the parent reads, one JSON value a line."""

    def __init__(self, fd: int):
        self.fd = fd

    def send(self, event: dict, *more: dict) -> None:
        """Write ``event`` and then each of ``more``, a line each, in one go."""
        lines = [_dumps(value, separators=(",", ":"), allow_nan=False) for value in
                 (event, *more)]
        view = memoryview(("\n".join(lines) + "\n").encode())
        while view:
            written = _write(self.fd, view)
            view = view[written:]


def load_module(name: str, path: str) -> types.ModuleType:
    """Import the file at ``path`` as module ``name``."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


GIVEN_MODULE = "astar_kit_given"


def main(argv: list[str]) -> None:
    """Entry of a fresh interpreter: the request comes on stdin."""
    request = json.loads(sys.stdin.read())
    sys.stdin = open(os.devnull)
    serve(request, int(argv[0]))


def serve_forked(workdir: Path, request: dict, channel_fd: int, output_fd: int,
                 env: dict[str, str]) -> None:
    """Entry of a process forked from a warm server: become the probe, then serve.

    The fork holds the server's descriptors, directory and environment. It
    starts a session of its own (its whole group can then be killed), keeps
    only the channel, the output pipe (as stdout and stderr) and the
    namespaces the server prepared, moves to ``workdir`` and takes ``env`` as
    its whole environment: what ``spawn_interpreter`` asks of a fresh one.
    """
    os.setsid()
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.dup2(output_fd, 1)
    os.dup2(output_fd, 2)
    keep = sorted({channel_fd, *inherited_fds()})
    for low, high in zip([2, *keep], [*keep, 1 << 16], strict=True):
        os.closerange(low + 1, high)
    os.chdir(workdir)
    os.environ.clear()
    os.environ.update(env)
    sys.stdout = open(1, "w", buffering=1, closefd=False)
    sys.stderr = open(2, "w", buffering=1, closefd=False)
    sys.stdin = open(0, closefd=False)
    serve(request, channel_fd)


def serve(request: dict, channel_fd: int) -> None:
    """Serve one request in this process; always end it with os._exit."""
    limits = Limits(**request["limits"])
    channel = Channel(channel_fd)
    workdir = os.path.realpath(request["workdir"])
    layers = _harden(channel, limits, workdir, request.get("parent"))
    sys.path.insert(0, request["workdir"])
    given = sys.modules.get(GIVEN_MODULE) or load_module(GIVEN_MODULE, request["given"])
    canonical = canonical_functions(request["canonical"])
    if limits.layer("audit_hook"):
        view = interpreter_view()
        guard.install(guard.Policy(workdir, view.library, view.hidden, os.getpid()))
        layers.append("audit_hook")
    # The last word of the kit before student code: a later copy is forged.
    channel.send({"event": "sandbox", "layers": layers})
    cls = _load_submission(channel, request["submission"])
    channel.send({"event": "loaded"})
    stubs = tuple(request["student_stubs"])

    def build(overrides: dict) -> type:
        return graded_class(cls, given.AStar, stubs, canonical, overrides)

    for case in request["cases"]:
        channel.send({"event": "case_start", "id": case["id"]})
        _send_result(channel, case["id"], _observe(case, build, given.DetOccupancyGrid2D))
    channel.send({"event": "done"})
    os._exit(0)


def _harden(channel: Channel, limits: Limits, workdir: str, parent: int | None) -> list[str]:
    """Apply the kernel layers, then the rlimits; on failure report and exit.

    The rlimits come after the privilege drop: RLIMIT_NPROC counts the
    processes of the user the probe has become. The probe dies with the
    process serving it (``parent``), and exits now if that one is gone.
    """
    try:
        layers = confine(limits, workdir)
        die_with_parent()  # after the privilege drop, which would clear it
        if parent is not None and os.getppid() != parent:
            os._exit(0)  # the server ended before the request to die with it was made
        apply_limits(limits)
    except OSError as error:
        channel.send({"event": "load_error", "kind": "sandbox_error",
                      "error": {"type": "SandboxError", "message": str(error)[:200]}})
        os._exit(0)
    return layers


def _load_submission(channel: Channel, path: str) -> type:
    """Import the submission and return its AStar, or report and exit."""
    try:
        return student_class(load_module(MODULE, path))
    except SystemExit as error:
        kind, detail = "crashed", {"type": "SystemExit",
                                   "message": f"exit code {_exit_code(error)}"}
    except SyntaxError as error:
        kind, detail = "syntax_error", {"type": type(error).__name__,
                                        "message": f"line {error.lineno}: {error.msg}"}
    except MissingPart as error:
        kind, detail = "missing_class", {"type": "MissingPart", "message": str(error)}
    except BaseException as error:  # noqa: BLE001 - any failure at import is reported
        kind, detail = "import_error", encode.exception(error)
    channel.send({"event": "load_error", "kind": kind, "error": detail})
    os._exit(0)


def _observe(case: dict, build, occupancy_class) -> dict:
    try:
        return run_case(case, build, occupancy_class)
    except MissingPart as error:
        return {"missing": str(error)}
    except SystemExit as error:
        return {"exited": f"SystemExit({_exit_code(error)})"}
    except Exception as error:  # noqa: BLE001 - the kit's code failed, not the submission's
        return {"probe_error": encode.kit_exception(error)}


def _exit_code(error: SystemExit) -> str:
    """The exit code as the student may see it: a number, or only the code's type."""
    code = error.code
    return repr(code) if code is None or isinstance(code, int) else type(code).__name__


def _send_result(channel: Channel, case_id: str, observation: dict) -> None:
    """The ``case_result`` event, then the observation on a line of its own."""
    event = {"event": "case_result", "id": case_id}
    try:
        channel.send(event, observation)
    except (TypeError, ValueError, RecursionError) as error:
        channel.send(event, {"unencodable_observation": str(error)[:200]})
