"""``astar-kit rubric``: print docs/rubric.md, or write the rubric as a file to edit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--examples", type=Path, metavar="DIR",
                        help="an astar-kit grade output folder to take failure messages from")
    parser.add_argument("--init", type=Path, metavar="FILE",
                        help="write the kit's rubric as a TOML table to edit (points, hidden, "
                             "enabled), for astar-kit grade --rubric FILE")
    parser.add_argument("--rubric", type=Path, metavar="FILE",
                        help="print the page of an edited rubric instead of the kit's")


def run(args: argparse.Namespace) -> int:
    from autograder.judge.rubric import all_tests
    from autograder.judge.rubric_file import RubricError, table_text, use_rubric

    from .page import graded_records, render

    if args.init is not None:
        if args.init.exists():
            return _fail(f"{args.init} exists; remove it or choose another name")
        args.init.write_text(table_text(all_tests()))
        print(f"wrote {args.init}: edit it, then grade with --rubric {args.init}")
        return 0
    if args.rubric is not None:
        try:
            use_rubric(args.rubric)
        except RubricError as error:
            return _fail(str(error))
    if args.examples and not args.examples.is_dir():
        return _fail(f"{args.examples} is not a folder")
    sys.stdout.write(render(graded_records(args.examples) if args.examples else []))
    return 0


def _fail(message: str) -> int:
    print(f"astar-kit rubric: {message}", file=sys.stderr)
    return 2
