"""``astar-kit rubric [--examples DIR]``: print docs/rubric.md."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--examples", type=Path, metavar="DIR",
                        help="an astar-kit grade output folder to take failure messages from")


def run(args: argparse.Namespace) -> int:
    from .rubric_doc import graded_records, render

    if args.examples and not args.examples.is_dir():
        print(f"astar-kit rubric: {args.examples} is not a folder", file=sys.stderr)
        return 2
    sys.stdout.write(render(graded_records(args.examples) if args.examples else []))
    return 0
