"""What the homework is, written once: the file, the class, the stubs.

Every part of the kit that needs the assignment's shape (the release
builder, the probe, the judge, discovery, the nbgrader course) reads it
here, so another year's file name or a renamed stub is one edit.
"""

from __future__ import annotations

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
