"""The kit's layout: which package may import which.

Every module of ``autograder/`` is read with ``ast`` (never imported), and
every import in it, at any depth (inside functions, ``try`` and ``if``
blocks too), relative ones resolved, becomes an edge between the kit's
packages: the subpackages (``autograder.probe``, ``autograder.sandbox``,
``autograder.judge``, ...) and each top-level module (``autograder.world``,
``autograder.limits``, ...) are one node each. The tests ask:

- no cycle between packages (each package can be read, tested and moved
  knowing only those below it);
- the probe, which runs student code, holds none of the grader's code;
- the sandbox, whose warm server is forked into every probe, reaches no
  judge, oracle or reference, not even through another package.

``autograder/resources/`` is left out: it holds the files copied into each
working directory (the given code, the canonical stubs), not modules of the
kit.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "autograder"
DATA = ("resources",)
# What the probe must never import: the grader's packages, the oracle and the
# kit's own planners (the answers), and the sandbox that starts it.
PROBE_MUST_NOT = ("autograder.judge", "autograder.grade", "autograder.feedback",
                  "autograder.nbgrader", "autograder.gradescope", "autograder.release",
                  "autograder.export", "autograder.sandbox", "autograder.oracle",
                  "autograder.planners")
# What a warm server (and so every forked probe) must never hold.
SERVER_MUST_NOT = ("autograder.judge", "autograder.oracle", "autograder.planners",
                   "autograder.grade", "autograder.feedback", "solutions")


def modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        if parts[1:2] and parts[1] in DATA:
            continue
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imported(name: str, path: Path, known: dict[str, Path]) -> list[str]:
    """The modules ``name`` imports anywhere in its file, relative ones resolved."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                module = ".".join([*base, *([node.module] if node.module else [])])
            else:
                module = node.module
            # ``from package import module`` imports the module; else the package.
            subs = [f"{module}.{alias.name}" for alias in node.names
                    if f"{module}.{alias.name}" in known]
            targets += subs or [module]
    return targets


def node_of(module: str) -> str:
    """The package a module belongs to: ``autograder.x`` for ``autograder.x.y.z``."""
    return ".".join(module.split(".")[:2])


@cache
def import_graph() -> tuple[dict[str, set[str]], dict[tuple[str, str], list[str]]]:
    """Node -> the nodes it imports, and for each edge the imports that make it."""
    known = modules()
    graph: dict[str, set[str]] = {}
    why: dict[tuple[str, str], list[str]] = defaultdict(list)
    for name, path in known.items():
        source = node_of(name)
        graph.setdefault(source, set())
        for target in imported(name, path, known):
            top = target.split(".")[0]
            if top not in ("autograder", "solutions"):
                continue
            dest = node_of(target) if top == "autograder" else top
            if dest != source:
                graph[source].add(dest)
                why[source, dest].append(f"{name} imports {target}")
    return dict(graph), dict(why)


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as its nodes, the first repeated at the end; None if none."""
    state: dict[str, str] = {}  # node -> "open" while on the path, "done" once cleared
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = "open"
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                return [*path[path.index(nxt):], nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = "done"
        return None

    for start in sorted(graph):
        if start not in state and (cycle := visit(start)):
            return cycle
    return None


def reachable(graph: dict[str, set[str]], start: str) -> dict[str, list[str]]:
    """Every node ``start`` reaches, with a path to it."""
    paths, frontier = {start: [start]}, [start]
    while frontier:
        node = frontier.pop(0)
        for nxt in sorted(graph.get(node, ())):
            if nxt not in paths:
                paths[nxt] = [*paths[node], nxt]
                frontier.append(nxt)
    return paths


def explain(path: list[str]) -> str:
    """A path of nodes, with the first import that makes each of its edges."""
    _, why = import_graph()
    return "\n".join(f"  {a} -> {b}  ({why[a, b][0]})"
                     for a, b in zip(path, path[1:], strict=False))


def test_the_cycle_finder_finds_a_cycle_and_only_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"x": {"y"}, "y": {"z", "w"}, "w": {"y"}}) == ["w", "y", "w"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set(), "d": {"a"}}) is None
    assert find_cycle({}) is None


def test_imports_are_found_at_any_depth_and_relative_ones_resolved(tmp_path):
    package = tmp_path / "pkg" / "a"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("from . import e\n")
    (package / "b.py").write_text(
        "import os\n"
        "try:\n    from ..c import d\nexcept ImportError:\n    pass\n"
        "def f():\n    from . import e\n    if True:\n        import pkg.g.h\n"
        "    from .e import thing\n")
    known = {"pkg.a": package / "__init__.py", "pkg.a.b": package / "b.py",
             "pkg.a.e": package / "e.py", "pkg.c": tmp_path / "pkg" / "c.py"}
    assert imported("pkg.a", package / "__init__.py", known) == ["pkg.a.e"]
    assert sorted(imported("pkg.a.b", package / "b.py", known)) == [
        "os", "pkg.a.e", "pkg.a.e", "pkg.c", "pkg.g.h"]
    assert node_of("autograder.probe.confinement.confine") == "autograder.probe"
    assert node_of("autograder.world") == "autograder.world"


def test_the_kits_graph_has_its_packages_and_their_lazy_imports():
    graph, why = import_graph()
    assert {"autograder.probe", "autograder.sandbox", "autograder.judge", "autograder.grade",
            "autograder.world", "autograder.limits"} <= set(graph)
    # sandbox/server.py imports the probe only inside its functions.
    assert "autograder.sandbox.server imports autograder.probe.session" in why[
        "autograder.sandbox", "autograder.probe"]


def test_no_import_cycle_between_packages():
    graph, _ = import_graph()
    cycle = find_cycle(graph)
    if cycle:
        print("import cycle:", " -> ".join(cycle))
        print(explain(cycle))
    assert cycle is None, "import cycle between packages:\n" + explain(cycle)


def test_the_probe_imports_nothing_of_the_grader():
    graph, _ = import_graph()
    bad = {node: path for node, path in reachable(graph, "autograder.probe").items()
           if node in PROBE_MUST_NOT}
    assert not bad, "the probe reaches the grader's code:\n" + "\n".join(
        explain(path) for path in bad.values())


def test_the_sandbox_reaches_no_judge_oracle_or_reference():
    graph, _ = import_graph()
    bad = {node: path for node, path in reachable(graph, "autograder.sandbox").items()
           if node in SERVER_MUST_NOT}
    assert not bad, "the sandbox reaches what a probe must not hold:\n" + "\n".join(
        explain(path) for path in bad.values())


def test_a_warm_server_holds_no_judge_oracle_or_reference():
    """What the server has imported when it forks its first probe (run for real)."""
    script = ("import sys\n"
              "from autograder.sandbox import pool, reaper, runner, server, spawn, workdir\n"
              "from autograder.probe.confinement import confine\n"
              "server._preload()\n"
              "print('\\n'.join(sorted(sys.modules)))\n")
    done = subprocess.run([sys.executable, "-I", "-c", script], capture_output=True,
                          text=True, timeout=120, check=True)
    loaded = done.stdout.split()
    assert "autograder.probe.session" in loaded  # the preload did run
    assert not [m for m in loaded if m.startswith(SERVER_MUST_NOT)], loaded
