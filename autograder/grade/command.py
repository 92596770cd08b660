"""``astar-kit grade SUBMISSION... --out DIR [--jobs N] [--force]``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("submissions", nargs="+", metavar="SUBMISSION",
                        help="a P1_astar.py, a student folder, or a folder of student folders")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR",
                        help="where grades.csv and the per-student results go")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, metavar="N",
                        help="submissions graded at once (default: all cores)")
    parser.add_argument("--force", action="store_true",
                        help="regrade students whose results are already in DIR")


def run(args: argparse.Namespace) -> int:
    from .batch import run_batch
    from .discover import InputError, discover
    from .progress import reporter

    if args.jobs < 1:
        print("astar-kit grade: --jobs must be at least 1", file=sys.stderr)
        return 2
    try:
        submissions = discover(args.submissions)
    except InputError as error:
        print(f"astar-kit grade: {error}", file=sys.stderr)
        return 2
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f"astar-kit grade: cannot create {args.out}: {error.strerror}", file=sys.stderr)
        return 2
    with reporter(len(submissions)) as progress:
        records = run_batch(submissions, args.out, args.jobs, args.force, progress=progress)
    graded = sum(1 for r in records if r["status"] != "no_submission")
    print(f"graded {graded} of {len(records)} submissions; grades in {args.out / 'grades.csv'}")
    return 0
