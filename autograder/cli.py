"""The ``astar-kit`` command: one subcommand per user-facing job.

Each subcommand lives in its own module that exposes ``add_arguments(parser)``
and ``run(args) -> int``; this module only wires them together, importing a
command's module when that command is used, so that ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# name -> (module, one-line help)
COMMANDS = {
    "release": ("autograder.release.command", "build the student release from solutions/"),
    "compare": ("autograder.compare.command",
                "compare Dijkstra, A*, weighted A* and greedy on a map"),
    "grade": ("autograder.grade.command",
              "grade a class (folders, nbgrader, LMS zip) into grades, results and a summary"),
    "export": ("autograder.export.command",
               "write grades.csv into a Canvas or Moodle gradebook file for import"),
    "gradescope-bundle": ("autograder.gradescope.command",
                          "build the autograder zip for Gradescope"),
    "rubric": ("autograder.rubric.command", "print the grading rubric (docs/rubric.md)"),
    "nbgrader": ("autograder.nbgrader.command",
                 "run the homework as an nbgrader course: init, verify-release, autograde"),
}


def build_parser(loaded: str | None = None) -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand registered.

    ``loaded`` names the one command whose module gives its arguments (the
    others are listed by name and help only); None loads them all.
    """
    parser = argparse.ArgumentParser(
        prog="astar-kit",
        description="The A* assignment kit: release, grade and compare.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module_name, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        command.set_defaults(_module=module_name)
        if loaded is None or loaded == name:
            _load(module_name).add_arguments(command)
    return parser


def _command_in(argv: list[str]) -> str:
    """The subcommand ``argv`` asks for ('' when it names none, as ``--help`` does)."""
    return next((arg for arg in argv if not arg.startswith("-")), "")


def _load(module_name: str):
    return importlib.import_module(module_name)


def main(argv: list[str] | None = None) -> int:
    """Run ``astar-kit`` with ``argv``; return the process exit code."""
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(_command_in(argv))
    args = parser.parse_args(argv)
    try:
        return _load(args._module).run(args)
    except KeyboardInterrupt:
        print("astar-kit: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
