"""What the homework is, written once: the file, the class, the stubs, the given parts.

Every part of the kit that needs the assignment's shape (the release
builder, the probe, the judge, discovery, the nbgrader course) reads it
here, so another year's file name or a renamed stub is one edit.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

FILENAME = "P1_astar.py"  # the file a student hands in
MODULE = FILENAME.removesuffix(".py")
CLASS = "AStar"
# The methods a student writes, in the handout's order.
STUBS = ("is_free", "distance", "get_neighbors", "solve")
# The stubs graded by calling them; the kit has a canonical version of each
# to stand in while another stub is graded (never of solve).
CALL_STUBS = ("is_free", "distance", "get_neighbors")
# The rubric's groups: one per stub, then all four together.
GROUPS = (*STUBS, "integration")
# The handout's given methods of the class: the grader runs the kit's copy of
# each, whatever year's skeleton the student started from.
GIVEN_METHODS = ("snap_to_grid", "find_best_est_cost_through", "reconstruct_path",
                 "plot_path", "plot_tree")
# The attributes the handout's constructor defines: the kit's values win.
GIVEN_ATTRIBUTES = (
    "statespace_lo", "statespace_hi", "occupancy", "resolution", "x_offset", "x_init",
    "x_goal", "closed_set", "open_set", "est_cost_through", "cost_to_arrive", "came_from",
    "path",
)


def resource_path(*parts: str) -> Path:
    """A file of the kit's own copy of the assignment, under ``autograder/resources``.

    ``given/`` holds the released skeleton and utils (the given code the
    probe runs), ``canonical/`` the reference call stubs (one file each);
    ``astar-kit release`` writes both.
    """
    return Path(str(resources.files("autograder").joinpath("resources", *parts)))
