"""astar-kit: the grading engine and tools of the A* motion-planning assignment.

Subpackages, one per job:

- ``probe``: everything that runs inside the sandboxed probe process; it
  confines itself, loads a submission and reports observations.
- ``sandbox``: the grader's side: starts the probe processes, feeds them and
  reads what they report.
- ``judge``: trusted; turns observations into points and feedback. Never imports
  student code.
- ``release``, ``grade``, ``compare``, ``nbgrader``: the user-facing commands.
"""

__version__ = "0.1.0"
