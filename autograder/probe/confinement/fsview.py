"""What of the file system a probe may see.

A probe needs to read the interpreter's standard library and site-packages
(numpy and matplotlib load modules lazily) and to read and write its own
working directory. Nothing else: in particular not the kit itself (the
judge, the oracle, the reference in ``solutions/``, the tests), which may
sit inside site-packages (a regular install) or anywhere else (a checkout
installed in editable mode). The audit hook and Landlock both enforce this
view; the privilege drop uses it to keep the library reachable.
"""

from __future__ import annotations

import os
import sys
import sysconfig
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import autograder


@dataclass(frozen=True)
class View:
    """Readable trees and hidden trees, as resolved absolute paths.

    Attributes
    ----------
    library : tuple of str
        Trees the interpreter reads from (standard library, site-packages).
    hidden : tuple of str
        Trees never readable, even where they lie inside ``library``.
    """

    library: tuple[str, ...]
    hidden: tuple[str, ...]


def _inside(path: str, root: str) -> bool:
    return path == root or path.startswith(root.rstrip("/") + "/")


@cache
def interpreter_view() -> View:
    """The view of the running interpreter (computed once per process).

    Where a library tree and a hidden tree nest, the deeper one decides: a
    virtual environment inside a hidden checkout stays readable, the kit's
    package inside site-packages stays hidden.
    """
    package = os.path.realpath(Path(autograder.__file__).parent)
    installed = [os.path.realpath(sysconfig.get_paths()[key]) for key in
                 ("stdlib", "platstdlib", "purelib", "platlib")]
    candidates = installed + [entry for entry in sys.path if entry and os.path.isabs(entry)]
    library = _outermost([os.path.realpath(p) for p in candidates if os.path.exists(p)])
    hidden = [package]
    # A source checkout installed in editable mode: hide the whole checkout
    # (solutions/, tests/) unless the kit sits in an installed tree
    # (site-packages). Being on sys.path does not count: a test run or a
    # PYTHONPATH puts the checkout there without making it a library.
    project = os.path.dirname(package)
    if not any(_inside(project, root) for root in installed):
        hidden.append(project)
    library = [p for p in library if p not in hidden]
    return View(tuple(library), tuple(sorted(set(hidden))))


def _outermost(paths: list[str]) -> list[str]:
    """Drop the paths that lie inside another path of the list."""
    kept: list[str] = []
    for path in sorted(set(paths), key=len):
        if not any(_inside(path, k) for k in kept):
            kept.append(path)
    return sorted(kept)


def carve(trees: tuple[str, ...], hidden: tuple[str, ...]) -> list[str]:
    """``trees`` with the ``hidden`` subtrees cut out, as a list of trees.

    Landlock can only grant access to whole trees, so a library tree that
    contains the kit (a regular install in site-packages) is replaced by its
    entries, recursively along the way to the hidden tree.
    """
    result: list[str] = []
    pending = list(trees)
    while pending:
        tree = pending.pop()
        if tree in hidden:
            continue
        if not any(_inside(h, tree) for h in hidden):
            result.append(tree)
            continue
        try:
            entries = sorted(os.scandir(tree), key=lambda e: e.name)
        except OSError:
            continue
        pending.extend(e.path for e in entries)
    return sorted(result)
