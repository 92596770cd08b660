"""How the similarity report scales: a class of 500, the index against all pairs.

    .venv/bin/python benchmarks/similarity.py [--students N] [--copies C] [--seed S]
                                              [--no-baseline] [--rates]

Builds a synthetic class of N students (default 500). Each student's file is
the released skeleton with each of the four stubs taken from one of five
base solutions (the reference and the four independent ones of
tests/similarity), drawn at random, then mutated as students differ: a
statement of their own here and there, operands swapped, ``x += y`` written
out, methods reordered (renaming would change nothing the report sees). C of them (default 10) are
instead disguised copies of another student (tests/similarity/copies.py:
renamed, reordered, recommented, reformatted).

It then runs the similarity step with its inverted index on N/4, N/2 and
N of the students (half from each end of the class, so each part holds
planted copies; its cost should grow about linearly), and once with every
pair compared in full (the baseline: N(N-1)/2 comparisons) at N,
and prints the CPU seconds and the full comparisons of each, the ratio, whether
both found the same pairs and how many planted copies were found. With
``--rates`` it also prints the false-flag and detection rates of
tests/similarity/measure.py. Speed is never asserted in the unit tests.
"""

from __future__ import annotations

import argparse
import ast
import copy
import random
import sys
import time
from pathlib import Path

# In place of this script's folder: there, ``similarity`` would be this very file.
sys.path[0] = str(Path(__file__).resolve().parents[1] / "tests")

from corpus.variants import REFERENCE  # noqa: E402
from similarity.copies import INDEPENDENT, disguised, reorder_methods  # noqa: E402

from autograder.grade import similarity as S  # noqa: E402
from autograder.grade.similarity_report import skeleton_source  # noqa: E402

STUBS = ("is_free", "distance", "get_neighbors", "solve")
P_OWN_STATEMENT = 0.3  # after each statement, one of the student's own
P_SWAP = 0.3           # per commutative operation or comparison, operands swapped
P_SHUFFLE = 0.3        # the methods of AStar in another order


def base_methods() -> list[dict[str, ast.FunctionDef]]:
    """Each base solution's methods that the skeleton does not give (stubs, helpers)."""
    given = {n.name for n in _astar(ast.parse(skeleton_source())).body
             if isinstance(n, ast.FunctionDef) and n.name not in STUBS}
    bases = []
    for path in (REFERENCE, *INDEPENDENT):
        astar = _astar(ast.parse(path.read_text()))
        bases.append({n.name: n for n in astar.body
                      if isinstance(n, ast.FunctionDef) and n.name not in given})
    return bases


class Mutate(ast.NodeTransformer):
    """A student's own way of writing a base function."""

    def __init__(self, draw: random.Random):
        self.draw, self.made = draw, 0

    def body(self, statements: list[ast.stmt]) -> list[ast.stmt]:
        out = []
        for statement in statements:
            out.append(self.visit(statement))
            if self.draw.random() < P_OWN_STATEMENT:
                out.append(self.own_statement())
        return out

    def own_statement(self) -> ast.stmt:
        self.made += 1
        number = ast.Constant(self.draw.randrange(10 ** 6))
        if self.draw.random() < 0.5:
            return ast.Assign([ast.Name(f"note_{self.made}", ast.Store())], number)
        return ast.Expr(ast.Call(ast.Name("print", ast.Load()),
                                 [ast.Constant("debug"), number], []))

    def generic_visit(self, node):
        for field in ("body", "orelse", "finalbody"):
            if isinstance(getattr(node, field, None), list) and isinstance(node, ast.stmt):
                setattr(node, field, self.body(getattr(node, field)))
        return super().generic_visit(node)

    def visit_BinOp(self, node: ast.BinOp):
        self.generic_visit(node)
        if isinstance(node.op, (ast.Add, ast.Mult)) and self.draw.random() < P_SWAP:
            node.left, node.right = node.right, node.left
        return node

    def visit_Compare(self, node: ast.Compare):
        self.generic_visit(node)
        flipped = {ast.Lt: ast.Gt, ast.Gt: ast.Lt, ast.LtE: ast.GtE, ast.GtE: ast.LtE}
        if (len(node.ops) == 1 and type(node.ops[0]) in flipped
                and self.draw.random() < P_SWAP):
            return ast.Compare(node.comparators[0], [flipped[type(node.ops[0])]()], [node.left])
        return node

    def visit_AugAssign(self, node: ast.AugAssign):
        self.generic_visit(node)
        if isinstance(node.target, ast.Name) and self.draw.random() < 0.5:
            load = ast.Name(node.target.id, ast.Load())
            return ast.Assign([node.target], ast.BinOp(load, node.op, node.value))
        return node


def student_file(draw: random.Random, bases: list[dict[str, ast.FunctionDef]]) -> str:
    """One synthetic student's P1_astar.py: the skeleton's text with their methods in it.

    The given code stays as released, as in a real hand-in; only the methods
    the student writes are printed from their mutated syntax trees.
    """
    chosen = [draw.choice(bases) for _ in STUBS]
    mutate = Mutate(draw)
    mine = {stub: _printed(mutate.visit(copy.deepcopy(base[stub])))
            for stub, base in zip(STUBS, chosen, strict=True)}
    helpers = "".join(_printed(mutate.visit(copy.deepcopy(node)))
                      for base in chosen for name, node in base.items() if name not in STUBS)
    text = skeleton_source().decode()
    tree = ast.parse(text)
    lines = text.splitlines(keepends=True)
    for node in sorted((n for n in _astar(tree).body if isinstance(n, ast.FunctionDef)
                        and n.name in STUBS), key=lambda n: -n.lineno):  # bottom up: lines hold
        extra = helpers if node.name == "solve" else ""
        lines[node.lineno - 1:node.end_lineno] = [extra + mine[node.name]]
    text = "".join(lines)
    return reorder_methods(text, draw.randrange(10 ** 6)) if draw.random() < P_SHUFFLE else text


def _printed(function: ast.FunctionDef) -> str:
    """A method's source, indented for the class body, with a blank line after it."""
    source = ast.unparse(ast.fix_missing_locations(function))
    return "".join(f"    {line}\n" if line else "\n" for line in source.splitlines()) + "\n"


def synthetic_class(students: int, copies: int, seed: int) -> tuple[dict[str, bytes], set]:
    """N files by student id, and the planted (copy, source) pairs."""
    draw, bases = random.Random(seed), base_methods()
    files = {f"s{i:04d}": student_file(draw, bases) for i in range(students)}
    names = sorted(files)
    planted = set()
    for k, (copy_name, source_name) in enumerate(zip(names[-copies:], names[:copies],
                                                     strict=True)):
        files[copy_name] = disguised(files[source_name], seed + k)
        planted.add(frozenset((copy_name, source_name)))
    return {n: t.encode() for n, t in files.items()}, planted


def timed(sources: dict[str, bytes], all_pairs: bool = False) -> dict:
    """``find_similar``'s steps, each timed in CPU seconds (the machine is shared)."""
    clock = time.process_time
    started = clock()
    vocabulary, given = S.given_code(skeleton_source())
    files = [S.reduce(s, sources[s], vocabulary) for s in sorted(sources)]
    S.mark_own(files, given)
    read = clock()
    candidates = S.every_pair(files) if all_pairs else S.candidate_pairs(files)
    pairs = [p for p in (S.judge_pair(a, b, {}) for a, b in candidates) if p is not None]
    done = clock()
    return {"students": len(files), "read": read - started, "pairing": done - read,
            "compared": len(candidates), "all_pairs": len(files) * (len(files) - 1) // 2,
            "pairs": {frozenset((p.a, p.b)) for p in pairs}}


def measure(students: int, copies: int, seed: int, baseline: bool) -> None:
    sources, planted = synthetic_class(students, copies, seed)
    names = sorted(sources)
    print(f"{students} synthetic students, {copies} planted copies, seed {seed}; "
          "CPU seconds\n")
    print("| pairs found by | students | reading the files | finding the pairs |"
          " full comparisons | of n(n-1)/2 | pairs flagged | planted copies found |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    runs = {}
    for size in sorted({max(2, students // 4), max(2, students // 2), students}):
        part = {n: sources[n] for n in names[:size // 2] + names[-(size - size // 2):]}
        runs[size] = timed(part)
        _row("the index", runs[size], planted, set(part))
    if baseline:
        every = timed(sources, all_pairs=True)
        _row("all pairs (baseline)", every, planted, set(sources))
        index = runs[students]
        print(f"\nAt {students} students the index makes {index['compared']} full "
              f"comparisons, {index['compared'] / every['compared']:.3%} of the baseline's "
              f"{every['compared']}; finding the pairs takes "
              f"{every['pairing'] / max(index['pairing'], 1e-9):.0f}x less CPU "
              f"({index['pairing']:.2f} s against {every['pairing']:.2f} s), the whole step "
              f"{(every['read'] + every['pairing']) / (index['read'] + index['pairing']):.1f}x"
              f" less; the same pairs found: {index['pairs'] == every['pairs']}")


def _row(name: str, run: dict, planted: set, members: set[str]) -> None:
    inside = {p for p in planted if p <= members}
    print(f"| {name} | {run['students']} | {run['read']:.2f} | {run['pairing']:.2f} | "
          f"{run['compared']} | {run['compared'] / max(1, run['all_pairs']):.2%} | "
          f"{len(run['pairs'])} | {len(run['pairs'] & inside)} of {len(inside)} |")


def rates() -> None:
    from similarity.measure import detections, false_flags, margins

    false, independent = false_flags()
    found, wanted = detections()
    highest, lowest = margins()
    print(f"\nfalse flags among independent correct files: {len(false)} of "
          f"{len(independent)} pairs (highest score {highest:.2f}); copies detected: "
          f"{len(found)} of {len(wanted)} (lowest score {lowest:.2f}); flagged from "
          f"{S.FLAG_SCORE:.2f}, weak from {S.WEAK_SCORE:.2f}")


def _astar(tree: ast.Module) -> ast.ClassDef:
    return next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "AStar")


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=500)
    parser.add_argument("--copies", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--no-baseline", action="store_true")
    parser.add_argument("--rates", action="store_true")
    args = parser.parse_args(argv)
    measure(args.students, args.copies, args.seed, not args.no_baseline)
    if args.rates:
        rates()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
