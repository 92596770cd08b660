"""Per-student feedback: pictures of runs, feedback.md and feedback.html."""

# Defined here, not in report.py, so that a caller that only names a
# visibility (the nbgrader course config, loaded by every nbgrader command)
# does not import matplotlib.
VISIBILITIES = ("visible", "after_published")
