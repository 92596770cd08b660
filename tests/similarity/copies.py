"""Ways a student disguises a copied file, as text transformations.

Each takes the text of a ``P1_astar.py`` and returns a copy that runs the
same: the similarity report must still pair it with its source. They read
the file with ``ast`` and rewrite it with ``tokenize``, so strings and
comments are never renamed by accident.
"""

from __future__ import annotations

import ast
import builtins
import io
import random
import tokenize
from pathlib import Path

HERE = Path(__file__).resolve().parent
INDEPENDENT = tuple(sorted(HERE.glob("independent_*.py")))
HAND_MADE_COPY = HERE / "copy_of_independent_heapq.py"

WORDS = ("alpha", "bravo", "delta", "echo", "kilo", "lima", "oscar", "tango", "zulu", "nova")


def skeleton_names() -> set[str]:
    """Identifiers of the released skeleton (a copier keeps the given API)."""
    from autograder.grade.similarity_report import skeleton_source

    tree = ast.parse(skeleton_source())
    names = {n.name for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    names |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    return names


def rename_variables(text: str, seed: int = 0) -> str:
    """Every variable and argument renamed, and the student's own helper methods too."""
    tree = ast.parse(text)
    keep = set(dir(builtins)) | {"self"} | _imported(tree)
    local = {n.arg for n in ast.walk(tree) if isinstance(n, ast.arg)}
    local |= {n.id for n in ast.walk(tree)
              if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    helpers = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    helpers -= skeleton_names()
    keep |= {a.arg for n in ast.walk(tree) if isinstance(n, ast.arguments)
             for a in [*n.args, *n.kwonlyargs][len(n.args) - len(n.defaults):]}
    draw = random.Random(seed)
    new = {name: f"{draw.choice(WORDS)}_{draw.choice(WORDS)}_{i}"
           for i, name in enumerate(sorted((local - keep) | helpers))}
    return _rewrite(text, lambda tok, after_dot: new.get(tok.string) if (
        not after_dot or tok.string in helpers) else None)


def recomment(text: str) -> str:
    """Every comment reworded, a comment and blank lines added before each method."""
    out = []
    for line in text.splitlines():
        stripped = line.lstrip()
        if stripped.startswith("def "):
            indent = line[:len(line) - len(stripped)]
            out += ["", f"{indent}# my own work, written late at night", ""]
        out.append(line)
    recommented = "\n".join(out) + "\n"
    tokens = list(tokenize.generate_tokens(io.StringIO(recommented).readline))
    return tokenize.untokenize(
        tok._replace(string="# reworded note") if tok.type == tokenize.COMMENT else tok
        for tok in tokens)


def reorder_methods(text: str, seed: int = 0) -> str:
    """The methods of class AStar in another order (the class's other lines stay)."""
    tree = ast.parse(text)
    astar = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "AStar")
    methods = [n for n in astar.body if isinstance(n, ast.FunctionDef)]
    lines = text.splitlines(keepends=True)
    blocks = ["".join(lines[_start(m) - 1:m.end_lineno]) for m in methods]
    order = list(range(len(blocks)))
    while order == sorted(order):
        random.Random(seed).shuffle(order)
        seed += 1
    first, last = _start(methods[0]) - 1, methods[-1].end_lineno
    body = "\n".join(blocks[i].rstrip("\n") + "\n" for i in order)
    return "".join(lines[:first]) + body + "".join(lines[last:])


def reformat(text: str) -> str:
    """The file as a formatter would print it: new layout, quoting and parentheses."""
    return ast.unparse(ast.parse(text)) + "\n"


def disguised(text: str, seed: int = 0) -> str:
    """All of the above at once."""
    return recomment(reorder_methods(rename_variables(reformat(text), seed), seed))


COPIES = {"renamed": rename_variables, "recommented": recomment,
          "reordered": reorder_methods, "reformatted": reformat, "all_at_once": disguised}


def _start(node: ast.FunctionDef) -> int:
    return min([node.lineno, *(d.lineno for d in node.decorator_list)])


def _imported(tree: ast.Module) -> set[str]:
    return {(a.asname or a.name).split(".")[0] for n in ast.walk(tree)
            if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}


def _rewrite(text: str, rename) -> str:
    """The text with NAME tokens replaced where ``rename(token, after_dot)`` says.

    A name followed by ``=`` inside brackets is a keyword argument's and stays.
    """
    tokens = [t for t in tokenize.generate_tokens(io.StringIO(text).readline)
              if t.type not in (tokenize.NL, tokenize.COMMENT, tokenize.INDENT,
                                tokenize.DEDENT)]
    edits: dict[int, list[tuple[int, int, str]]] = {}
    depth = 0
    for i, tok in enumerate(tokens):
        if tok.type == tokenize.OP and tok.string in "([{":
            depth += 1
        elif tok.type == tokenize.OP and tok.string in ")]}":
            depth -= 1
        if tok.type != tokenize.NAME:
            continue
        keyword = depth > 0 and i + 1 < len(tokens) and tokens[i + 1].string == "="
        replacement = None if keyword else rename(tok, i > 0 and tokens[i - 1].string == ".")
        if replacement:
            edits.setdefault(tok.start[0], []).append((tok.start[1], tok.end[1], replacement))
    lines = text.splitlines(keepends=True)
    for row, changes in edits.items():
        line = lines[row - 1]
        for start, end, new in sorted(changes, reverse=True):  # right to left: columns hold
            line = line[:start] + new + line[end:]
        lines[row - 1] = line
    return "".join(lines)
