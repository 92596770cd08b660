"""One probe session: load the submission once, run the cases in order."""

from __future__ import annotations

import importlib.util
import json
import os
import sys
import types

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib  # noqa: E402 - the backend must be chosen first

matplotlib.use("Agg")

from . import encode  # noqa: E402
from .cases import run_case  # noqa: E402
from .compose import (  # noqa: E402
    MissingPart,
    canonical_functions,
    graded_class,
    student_class,
)

# Bound before any student code runs, so that patching json or os later does
# not change how observations leave the process.
_dumps = json.dumps
_write = os.write


class Channel:
    """The observation channel: a pipe the parent reads, one JSON object a line."""

    def __init__(self, fd: int):
        self.fd = fd

    def send(self, event: dict) -> None:
        data = (_dumps(event, separators=(",", ":"), allow_nan=False) + "\n").encode()
        view = memoryview(data)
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


def main(argv: list[str]) -> None:
    """Serve one request; always end the process with os._exit."""
    channel = Channel(int(argv[0]))
    request = json.loads(sys.stdin.read())
    sys.stdin = open(os.devnull)
    sys.path.insert(0, request["workdir"])
    given = load_module("astar_kit_given", request["given"])
    canonical = canonical_functions(request["canonical"])
    try:
        module = load_module("P1_astar", request["submission"])
        cls = student_class(module)
    except SystemExit as error:
        channel.send({"event": "load_error", "kind": "crashed",
                      "error": {"type": "SystemExit", "message": f"exit code {error.code!r}"}})
        os._exit(0)
    except SyntaxError as error:
        channel.send({"event": "load_error", "kind": "syntax_error",
                      "error": {"type": type(error).__name__,
                                "message": f"line {error.lineno}: {error.msg}"}})
        os._exit(0)
    except MissingPart as error:
        channel.send({"event": "load_error", "kind": "missing_class",
                      "error": {"type": "MissingPart", "message": str(error)}})
        os._exit(0)
    except BaseException as error:  # noqa: BLE001 - any failure at import is reported
        channel.send({"event": "load_error", "kind": "import_error",
                      "error": encode.exception(error)})
        os._exit(0)
    channel.send({"event": "loaded"})
    stubs = tuple(request["student_stubs"])

    def build(overrides: dict) -> type:
        return graded_class(cls, given.AStar, stubs, canonical, overrides)

    for case in request["cases"]:
        channel.send({"event": "case_start", "id": case["id"]})
        try:
            observation = run_case(case, build, given.DetOccupancyGrid2D)
        except MissingPart as error:
            observation = {"missing": str(error)}
        except SystemExit as error:
            observation = {"exited": f"SystemExit({error.code!r})"}
        try:
            channel.send({"event": "case_result", "id": case["id"], "obs": observation})
        except (TypeError, ValueError) as error:
            channel.send({"event": "case_result", "id": case["id"],
                          "obs": {"unencodable_observation": str(error)[:200]}})
    channel.send({"event": "done"})
    os._exit(0)
