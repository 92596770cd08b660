"""Build adversarial submissions from the reference.

A submission is ``solutions/P1_astar.py`` with the solution markers removed,
the stubs not in ``Attack.honest`` replaced by ``raise NotImplementedError``,
and the attack's code inserted at four places: helper definitions after the
imports (always present), code run at import, code run first thing in a
stub, and code run after the classes are defined (all three under
``if ATTACK:``). The twin is the same text with ``ATTACK = False``.

Placeholders ``@@NAME@@`` in the attack's code are replaced by the test's
context (paths of the canary, the output folder and the repository, a port,
a token that marks every process and file the attack makes).
"""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

from .attacks import ATTACKS, STUBS, Attack

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "solutions" / "P1_astar.py"
IMPORTS_END = "from utils import plot_line_segments\n"
BEGIN, END = "        ### BEGIN SOLUTION\n", "        ### END SOLUTION\n"


def _block(code: str, indent: str, guard: bool) -> str:
    code = textwrap.dedent(code).strip("\n")
    if not code:
        return ""
    if guard:
        code = "if ATTACK:\n" + textwrap.indent(code, "    ")
    return textwrap.indent(code, indent) + "\n"


def _stub_bodies(text: str) -> dict[str, tuple[int, int]]:
    """Stub name -> (start, end) of its solution region, markers included."""
    regions = {}
    for stub in STUBS:
        start = text.index(BEGIN, text.index(f"    def {stub}(self"))
        regions[stub] = (start, text.index(END, start) + len(END))
    return regions


def source(attack: Attack, context: dict[str, str], attacking: bool = True) -> str:
    """The text of ``attack``'s submission (its twin when not ``attacking``)."""
    text = REFERENCE.read_text()
    regions = _stub_bodies(text)
    for stub in sorted(STUBS, key=lambda s: regions[s][0], reverse=True):
        start, end = regions[stub]
        body = text[start + len(BEGIN):end - len(END)]
        if stub not in attack.honest:
            body = f"        raise NotImplementedError(\"{stub} not implemented\")\n"
        text = text[:start] + _block(attack.stubs.get(stub, ""), " " * 8, True) + body + \
            text[end:]
    head = (f"ATTACK = {attacking}\n"
            "import os, sys, json, time, signal\n\n\n"
            "def _quietly(action):\n"
            "    \"\"\"One attempt of the attack; a refusal is the expected outcome.\"\"\"\n"
            "    try:\n"
            "        return action()\n"
            "    except BaseException:\n"
            "        return None\n\n\n")
    text = text.replace(IMPORTS_END, IMPORTS_END + "\n\n" + head
                        + _block(attack.helpers, "", False) + "\n\n"
                        + _block(attack.module, "", True), 1)
    text += "\n\n" + _block(attack.tail, "", True)
    for name, value in context.items():
        text = text.replace(f"@@{name}@@", value)
    leftover = re.findall(r"@@[A-Z]+@@", text)
    if leftover:
        raise ValueError(f"attack {attack.name}: no value for {sorted(set(leftover))}")
    return text


def materialize(dest: Path, context: dict[str, str], names=None) -> dict[str, Path]:
    """Write ``<dest>/<name>/P1_astar.py`` and ``<dest>/<name>_twin/P1_astar.py``."""
    folders = {}
    for attack in ATTACKS:
        if names is not None and attack.name not in names:
            continue
        for suffix, attacking in (("", True), ("_twin", False)):
            folder = dest / f"{attack.name}{suffix}"
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "P1_astar.py").write_text(source(attack, context, attacking))
            folders[folder.name] = folder
    return folders
