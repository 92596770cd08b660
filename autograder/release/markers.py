"""Solution markers: find the regions, stub them out, extract reference methods.

A solution region is a run of lines inside a method body, fenced by two
comment lines at the body's indentation::

        ### BEGIN SOLUTION
        return float(np.linalg.norm(...))
        ### END SOLUTION

This module is a pure text transform: every function takes the source text
and a file name (used only in error messages) and returns text or data. It
never reads or writes files.
"""

from __future__ import annotations

import ast
import builtins
import io
import re
import tokenize
from dataclasses import dataclass

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"

# Any comment that mentions a marker phrase but is not exactly a marker on a
# line of its own is a typo or a misplaced marker; accepting it silently could
# ship a solution, so it is an error.
_MARKER_WORDS = re.compile(r"(BEGIN|END)[\s_-]*SOLUTION", re.IGNORECASE)
_LINE = re.compile(r"[^\r\n]*(?:\r\n|\r|\n)|[^\r\n]+\Z")
_FUNCTIONS = (ast.FunctionDef, ast.AsyncFunctionDef)


class MarkerError(ValueError):
    """A malformed solution marker or region, located by file and line.

    Parameters
    ----------
    filename : str
        The file the source came from, as it should appear in the message.
    line : int
        The 1-based line the problem is on.
    message : str
        What is wrong, in words the instructor can act on.
    """

    def __init__(self, filename: str, line: int, message: str):
        super().__init__(f"{filename}:{line}: {message}")
        self.filename = filename
        self.line = line
        self.message = message


@dataclass(frozen=True)
class Region:
    """One solution region of a source file.

    Attributes
    ----------
    method : str
        Name of the method whose body holds the region.
    begin, end : int
        1-based lines of the BEGIN and END markers.
    indent : str
        The markers' leading whitespace (the method body's indentation).
    def_line : int
        1-based line of the method's ``def``.
    """

    method: str
    begin: int
    end: int
    indent: str
    def_line: int


def split_lines(text: str) -> list[str]:
    """Return the lines of ``text`` with their line endings kept.

    Unlike ``str.splitlines`` this splits only on ``\\n``, ``\\r\\n`` and
    ``\\r``, the line breaks Python's parser counts, so that list indices
    match the line numbers of ``ast`` and ``tokenize``.
    """
    return _LINE.findall(text)


def find_regions(source: str, filename: str) -> list[Region]:
    """Return the solution regions of ``source`` in file order.

    Raises
    ------
    MarkerError
        If the file does not parse, a marker is malformed or misplaced, a
        region is unterminated, nested or empty, a region is not at the top
        level of a method body, or a method holds two regions.
    """
    tree = _parse(source, filename)
    parents = _parent_map(tree)
    regions = [
        _locate(tree, parents, begin, end, source, filename)
        for begin, end in _marker_pairs(source, filename)
    ]
    _reject_second_region_per_method(regions, filename)
    return regions


def stub_source(source: str, filename: str) -> str:
    """Return ``source`` with each solution region replaced by a stub.

    Each region, markers included, becomes one line
    ``raise NotImplementedError("<method> not implemented")`` at the markers'
    indentation, ending like the BEGIN marker's line. Every other byte is kept.
    """
    lines = split_lines(source)
    for region in reversed(find_regions(source, filename)):
        newline = lines[region.begin - 1][len(lines[region.begin - 1].rstrip("\r\n")):]
        stub = f'{region.indent}raise NotImplementedError("{region.method} not implemented")'
        lines[region.begin - 1:region.end] = [stub + (newline or "\n")]
    stubbed = "".join(lines)
    # A defensive re-parse: the checks in find_regions should make this
    # impossible, but a release that does not import must never be written.
    _parse(stubbed, f"{filename} (stubbed)")
    return stubbed


def solution_lines(source: str, filename: str) -> dict[str, list[str]]:
    """Return the code lines inside each region, keyed by method name.

    Lines are stripped; blank lines are left out.
    """
    lines = split_lines(source)
    return {
        region.method: [
            text.strip() for text in lines[region.begin:region.end - 1] if text.strip()
        ]
        for region in find_regions(source, filename)
    }


def secret_lines(source: str, filename: str) -> set[str]:
    """Return the stripped solution lines that occur nowhere outside a region.

    These are the lines a release must never show. A line such as
    ``return True`` also occurs in the given code, so finding it elsewhere
    reveals nothing and it is left out.
    """
    lines = split_lines(source)
    regions = find_regions(source, filename)
    in_region = {number for r in regions for number in range(r.begin, r.end + 1)}
    outside = {text.strip() for number, text in enumerate(lines, 1) if number not in in_region}
    inside = {text for body in solution_lines(source, filename).values() for text in body}
    return inside - outside


def extract_function(source: str, filename: str, method: str) -> str:
    """Return a module defining the reference ``method`` as a plain function.

    The function keeps the method's signature (``self`` included), docstring
    and reference body, dedented to module level, with the markers dropped.
    The module imports only what the body needs, copied from the module-level
    imports of ``source``, so that it can be compiled on its own.

    Raises
    ------
    MarkerError
        If ``method`` holds no solution region, or its body uses a global name
        that is not a module-level import of ``source``.
    """
    regions = {region.method: region for region in find_regions(source, filename)}
    if method not in regions:
        raise MarkerError(filename, 1, f"no solution region in a method named {method!r}")
    tree = _parse(source, filename)
    node = _method_node(tree, regions[method])
    imports = _imports_needed(tree, node, filename)
    body = _dedented_function(source, node)
    header = (
        f'"""The kit\'s canonical ``{method}``, extracted from the reference solution.\n\n'
        'Generated by ``astar-kit release``; do not edit.\n"""\n'
    )
    return header + ("\n" + "\n".join(imports) + "\n" if imports else "") + "\n\n" + body


def _parse(source: str, filename: str) -> ast.Module:
    try:
        return ast.parse(source, filename=filename)
    except SyntaxError as error:
        raise MarkerError(filename, error.lineno or 1, f"not valid Python: {error.msg}") from None


def _parent_map(tree: ast.AST) -> dict[ast.AST, ast.AST]:
    return {child: parent for parent in ast.walk(tree) for child in ast.iter_child_nodes(parent)}


def _marker_pairs(source: str, filename: str) -> list[tuple[int, int]]:
    """Return (begin line, end line) of each region, checking the nesting."""
    pairs: list[tuple[int, int]] = []
    open_line = None
    for line, kind in _markers(source, filename):
        if kind == BEGIN and open_line is not None:
            raise MarkerError(filename, line, f"nested {BEGIN}: the region opened at line "
                              f"{open_line} has no {END} before it")
        if kind == END and open_line is None:
            raise MarkerError(filename, line, f"stray {END}: no {BEGIN} is open")
        if kind == BEGIN:
            open_line = line
        else:
            pairs.append((open_line, line))
            open_line = None
    if open_line is not None:
        raise MarkerError(filename, open_line, f"{BEGIN} without a matching {END}")
    return pairs


def _markers(source: str, filename: str) -> list[tuple[int, str]]:
    """Return (line, BEGIN or END) for each marker comment, rejecting near-misses.

    Tokenizing, rather than matching lines, ignores marker text inside
    strings (a docstring may mention the markers) and tells whether a comment
    sits inside brackets, where a marker would split an expression.
    """
    found = []
    depth = 0
    try:
        for token in tokenize.generate_tokens(io.StringIO(source).readline):
            if token.type == tokenize.OP and token.string in "([{":
                depth += 1
            elif token.type == tokenize.OP and token.string in ")]}":
                depth -= 1
            elif token.type == tokenize.COMMENT and _MARKER_WORDS.search(token.string):
                found.append(_checked_marker(token, depth, filename))
    except (tokenize.TokenError, SyntaxError) as error:
        raise MarkerError(filename, _error_line(error), f"cannot tokenize: {error}") from None
    return found


def _checked_marker(token: tokenize.TokenInfo, depth: int, filename: str) -> tuple[int, str]:
    line, column = token.start
    text = token.string.strip()
    if text not in (BEGIN, END):
        raise MarkerError(filename, line, f"malformed solution marker {text!r}: write exactly "
                          f"{BEGIN!r} or {END!r}")
    if token.line[:column].strip():
        raise MarkerError(filename, line, f"{text} must be alone on its line, not after code")
    if depth:
        raise MarkerError(filename, line, f"{text} is inside brackets: it would split a statement")
    return line, text


def _error_line(error: Exception) -> int:
    if isinstance(error, SyntaxError):
        return error.lineno or 1
    return error.args[1][0] if len(error.args) > 1 else 1


def _locate(tree, parents, begin: int, end: int, source: str, filename: str) -> Region:
    """Return the region between markers ``begin`` and ``end``, checking its place."""
    lines = split_lines(source)
    indent = _indent(lines[begin - 1])
    if _indent(lines[end - 1]) != indent:
        raise MarkerError(filename, end, f"{END} is not indented like the {BEGIN} at line {begin}")
    inside = [
        node for node in ast.walk(tree)
        if isinstance(node, ast.stmt) and begin < node.lineno < end
    ]
    top = [node for node in inside if parents[node] not in inside]
    if not top:
        raise MarkerError(filename, begin, "empty solution region: it holds no statement")
    owner = _enclosing_method(top[0], parents)
    if owner is None:
        raise MarkerError(filename, begin, "solution marker outside a method: a region must sit "
                          "at the top level of a method body")
    for node in top:
        if parents[node] is not owner or node not in owner.body:
            raise MarkerError(filename, node.lineno, "solution region is not at the top level of "
                              f"the body of {owner.name}()")
        if node.end_lineno >= end:
            raise MarkerError(filename, end, f"{END} splits the statement at line {node.lineno}")
        if _indent(lines[node.lineno - 1]) != indent:
            raise MarkerError(filename, begin, f"{BEGIN} is not indented like the body of "
                              f"{owner.name}()")
    return Region(method=owner.name, begin=begin, end=end, indent=indent, def_line=owner.lineno)


def _enclosing_method(node: ast.AST, parents: dict) -> ast.FunctionDef | None:
    """Return the innermost function around ``node`` if it is a method, else None."""
    owner = parents.get(node)
    while owner is not None and not isinstance(owner, _FUNCTIONS):
        owner = parents.get(owner)
    if owner is not None and isinstance(parents.get(owner), ast.ClassDef):
        return owner
    return None


def _indent(line: str) -> str:
    return line[:len(line) - len(line.lstrip(" \t"))]


def _reject_second_region_per_method(regions: list[Region], filename: str) -> None:
    first: dict[str, int] = {}
    for region in regions:
        if region.method in first:
            raise MarkerError(filename, region.begin, f"second solution region in "
                              f"{region.method}() (the first is at line {first[region.method]})")
        first[region.method] = region.begin


def _method_node(tree: ast.Module, region: Region) -> ast.FunctionDef:
    return next(
        node for node in ast.walk(tree)
        if isinstance(node, _FUNCTIONS) and node.lineno == region.def_line
    )


def _dedented_function(source: str, node: ast.FunctionDef) -> str:
    """Return the method's lines at module level, without marker lines."""
    first = node.decorator_list[0].lineno if node.decorator_list else node.lineno
    lines = split_lines(source)[first - 1:node.end_lineno]
    width = node.col_offset
    kept = [line for line in lines if line.strip() not in (BEGIN, END)]
    dedented = [line[min(width, len(_indent(line))):] for line in kept]
    text = "".join(dedented)
    return text if text.endswith("\n") else text + "\n"


def _imports_needed(tree: ast.Module, node: ast.FunctionDef, filename: str) -> list[str]:
    """Return the module-level import statements that bind the body's free names."""
    bound_by = _module_imports(tree)
    needed = []
    for name in sorted(_free_names(node)):
        if name not in bound_by:
            raise MarkerError(filename, node.lineno, f"{node.name}() uses the global {name!r}, "
                              "which is not a module-level import: a canonical function must be "
                              "self-contained")
        if bound_by[name] not in needed:
            needed.append(bound_by[name])
    order = list(dict.fromkeys(bound_by.values()))
    return sorted(needed, key=order.index)


def _module_imports(tree: ast.Module) -> dict[str, str]:
    """Map each name a top-level import binds to that import, on its own."""
    bound = {}
    for statement in tree.body:
        if isinstance(statement, (ast.Import, ast.ImportFrom)):
            for alias in statement.names:
                single = (
                    ast.Import(names=[alias]) if isinstance(statement, ast.Import)
                    else ast.ImportFrom(module=statement.module, names=[alias],
                                        level=statement.level)
                )
                name = alias.asname or alias.name.split(".")[0]
                bound[name] = ast.unparse(single)
    return bound


def _free_names(node: ast.FunctionDef) -> set[str]:
    """Return the global names the function reads (builtins excluded)."""
    arguments = node.args
    local = {
        arg.arg
        for arg in (*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs,
                    arguments.vararg, arguments.kwarg)
        if arg is not None
    }
    loaded = set()
    for child in ast.walk(node):
        if isinstance(child, ast.Name):
            (loaded if isinstance(child.ctx, ast.Load) else local).add(child.id)
        elif isinstance(child, ast.arg):
            local.add(child.arg)
    return loaded - local - set(dir(builtins))
