"""``astar-kit gradescope-bundle --out autograder.zip [--wheelhouse DIR]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("autograder.zip"), metavar="ZIP",
                        help="the zip to write (default: autograder.zip)")
    parser.add_argument("--wheelhouse", type=Path, metavar="DIR",
                        help="ship the dependency wheels in DIR too, so that setup.sh "
                             "installs without PyPI (make it with: pip download numpy "
                             "matplotlib networkx jinja2 tqdm -d DIR --only-binary=:all: "
                             "--python-version 3.10 --platform manylinux2014_x86_64)")
    parser.add_argument("--secret", type=Path, metavar="FILE",
                        help="the course secret to ship, so that each submission gets hidden "
                             "worlds of its own (default: the one astar-kit grade uses)")
    parser.add_argument("--fixed-worlds", action="store_true",
                        help="ship no secret: grade every submission on the rubric's worlds")
    parser.add_argument("--rubric", type=Path, metavar="FILE",
                        help="ship an edited rubric (astar-kit rubric --init FILE writes one)")


def run(args: argparse.Namespace) -> int:
    from autograder.judge.placement import course_secret

    from .bundle import build_bundle

    if args.wheelhouse is not None and not args.wheelhouse.is_dir():
        print(f"astar-kit gradescope-bundle: {args.wheelhouse}: no such folder",
              file=sys.stderr)
        return 2
    rubric = None
    if args.rubric is not None:
        from autograder.judge.rubric_file import RubricError, use_rubric

        try:
            use_rubric(args.rubric)  # checked here, not first on Gradescope
        except RubricError as error:
            print(f"astar-kit gradescope-bundle: {error}", file=sys.stderr)
            return 2
        rubric = args.rubric.read_bytes()
    secret = None if args.fixed_worlds else course_secret(args.secret)
    names = build_bundle(args.out, args.wheelhouse, secret, rubric)
    print(f"wrote {args.out}: {', '.join(n for n in names if not n.startswith('wheels/'))}"
          + (" (keep it private: it holds the course secret)" if secret else "")
          + (f" and {sum(n.startswith('wheels/') for n in names)} dependency wheels"
             if args.wheelhouse else ""))
    print("upload it as the autograder of a Gradescope programming assignment "
          "(base image: Ubuntu 22.04 or later)")
    return 0
