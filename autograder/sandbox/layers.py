"""Which sandbox layers a grading asked for and lacked, and why, in words.

The probes report the layers in force (``confine``); a layer asked for and
missing is no failure (the others still hold, see docs/security.md), but
the instructor must be told, once per batch and in every student's record.
"""

from __future__ import annotations

import os
from functools import cache

from autograder.limits import LAYERS, Limits


def missing_layers(limits: Limits, in_force: list[str] | None) -> list[str]:
    """The layers ``limits`` asks for that were not in force (none if nothing ran)."""
    if in_force is None:
        return []
    return [name for name in LAYERS if limits.layer(name) and name not in in_force]


def why_missing(name: str) -> str:
    """The likely reason a layer was not in force on this machine."""
    root = os.geteuid() == 0
    if name == "drop_privileges" and not root:
        return "grading as an ordinary user, who has no other user to switch to"
    if name in ("private_network", "private_ipc") and not root:
        return ("this kernel refuses unprivileged user namespaces" if not _userns()
                else "the namespace could not be made")
    if name == "landlock":
        return "this kernel has no Landlock (Linux 5.13 or later, enabled at boot)"
    if name == "seccomp":
        return "libseccomp was not found (Debian: apt-get install libseccomp2)"
    if name == "audit_hook":
        return "the probe could not install its audit hook"
    return "the kernel refused it"


@cache
def _userns() -> bool:
    from autograder.probe.confinement.confine import user_namespaces_allowed

    return user_namespaces_allowed()


def warning_line(missing: dict[str, int], graded: int) -> str | None:
    """One line naming the missing layers of a batch, with how many students lacked each."""
    if not missing:
        return None
    parts = [f"{name} ({why_missing(name)}"
             + (f"; {count} of {graded} students" if count != graded else "") + ")"
             for name, count in sorted(missing.items())]
    return "warning: sandbox layers not in force: " + "; ".join(parts)
