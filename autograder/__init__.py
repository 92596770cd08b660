"""astar-kit: the grading engine and tools of the A* motion-planning assignment.

Subpackages, one per job:

- ``probe``: runs inside the sandbox; loads a submission and reports observations.
- ``sandbox``: starts and confines the probe processes.
- ``judge``: trusted; turns observations into points and feedback. Never imports
  student code.
- ``release``, ``grade``, ``compare``, ``nbgrader``: the user-facing commands.
"""

__version__ = "0.1.0"
