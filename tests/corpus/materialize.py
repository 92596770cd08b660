"""Write the corpus variants out as submission folders.

    python -m corpus.materialize DEST [NAME ...]     (from tests/)

writes ``DEST/<name>/P1_astar.py`` for each variant (all by default).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from pathlib import Path

from .variants import REFERENCE, VARIANTS

FILES = Path(__file__).resolve().parent / "files"


def apply_patches(text: str, patches: Iterable[tuple[str, str]], name: str = "") -> str:
    """Applies exact (old, new) replacements in order; each old must occur once."""
    for old, new in patches:
        count = text.count(old)
        if count != 1:
            raise ValueError(f"variant {name!r}: patch text occurs {count} times, not once: "
                             f"{old[:70]!r}")
        text = text.replace(old, new)
    return text


def source_of(name: str) -> str:
    """The P1_astar.py text of variant ``name``."""
    variant = VARIANTS[name]
    base = FILES / variant.source if variant.source is not None else REFERENCE
    return apply_patches(base.read_text(), variant.patches, name)


def reference_namespace() -> dict:
    """The reference P1_astar.py run as a module (its ``import utils`` from solutions/)."""
    sys.path.insert(0, str(REFERENCE.parent))
    try:
        namespace = {"__name__": "reference"}
        exec(compile(REFERENCE.read_text(), str(REFERENCE), "exec"), namespace)
    finally:
        sys.path.remove(str(REFERENCE.parent))
    return namespace


def materialize(dest: Path, names: Iterable[str] | None = None) -> dict[str, Path]:
    """Writes ``<dest>/<name>/P1_astar.py`` per variant; returns name -> folder."""
    dest = Path(dest)
    folders = {}
    for name in VARIANTS if names is None else names:
        folder = dest / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "P1_astar.py").write_text(source_of(name))
        folders[name] = folder
    return folders


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    for name, folder in materialize(Path(argv[0]), argv[1:] or None).items():
        print(f"{name}\t{folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
