"""Where each submission's hidden worlds lie: a seeded shift per world.

A lookup table of one submission's cases (their inputs are in its feedback)
must be worth nothing on the next, so the hidden worlds of each submission
are moved by a shift drawn from a seed: the course secret, the student id
and the file's hash. The same file regrades the same; a resubmission, or
another student, gets other worlds. The lesson's two traces are public and
stay where they are.

A shift is the same whole number of units on both axes, between 1 and
MAX_SHIFT: it moves bounds, obstacles, start and goal together, so every
answer is the same up to the shift (freeness, lengths, neighbours, costs);
on the worlds whose coordinates are multiples of a quarter the arithmetic of
a search is exact, so its ties break the same; and a stub that swaps x and
y meets the same states as in the unshifted world. Never 0, so a stub that
assumes the state space starts at the origin fails under every seed alike.
"""

from __future__ import annotations

import hashlib
import os
import random
import secrets
from dataclasses import replace
from pathlib import Path

from autograder.world import RectWorld

MAX_SHIFT = 1000
SECRET_ENV = "ASTAR_KIT_SECRET"


def secret_path() -> Path:
    """Where the course secret lives: $ASTAR_KIT_SECRET, or the user's config folder."""
    if os.environ.get(SECRET_ENV):
        return Path(os.environ[SECRET_ENV])
    config = Path(os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config")
    return config / "astar-kit" / "course-secret"


def course_secret(path: Path | None = None) -> bytes:
    """The course secret, made (32 random bytes, readable by its owner only) if missing."""
    path = path or secret_path()
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as out:
            out.write(secrets.token_hex(32) + "\n")
    return path.read_bytes().strip()


def seed_for(secret: bytes, student: str, source: bytes) -> int:
    """The seed of one submission's worlds."""
    digest = hashlib.sha256(secret + b"\0" + student.encode() + b"\0"
                            + hashlib.sha256(source).digest()).digest()
    return int.from_bytes(digest[:8], "big")


def shifts(seed: int, names) -> dict[str, tuple[int, int]]:
    """A shift per world name, drawn from ``seed`` in the order of ``names``."""
    draw = random.Random(seed)
    return {name: (d, d) for name in names for d in (draw.randint(1, MAX_SHIFT),)}


def shifted(world: RectWorld, shift: tuple[float, float]) -> RectWorld:
    """``world`` moved by ``shift``: bounds, obstacles, start and goal together."""
    dx, dy = shift

    def move(point):
        return (point[0] + dx, point[1] + dy)

    return replace(world, lo=move(world.lo), hi=move(world.hi), start=move(world.start),
                   goal=move(world.goal),
                   obstacles=tuple((move(lo), move(hi)) for lo, hi in world.obstacles))
