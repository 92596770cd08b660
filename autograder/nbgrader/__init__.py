"""The homework as an nbgrader course (tested with nbgrader 0.9.6, pinned).

- :mod:`.course`: ``astar-kit nbgrader init`` writes the course config and
  ``source/<assignment>/`` from the student release;
- :mod:`.cells`, :mod:`.run_cell`, :mod:`.summary`: the autograded cells,
  what they run, and the one report format they print;
- :mod:`.preprocessors`: the feedback preprocessors that hide hidden tests;
- :mod:`.leaks`: ``verify-release``, the check of what nbgrader releases;
- :mod:`.gradebook`, :mod:`.autograde`: the kit's parallel grading written
  into nbgrader's gradebook;
- what the course config plugs into nbgrader: :mod:`.collector` (``zip_collect``
  reads LMS names with the kit's rule), :mod:`.late` (the late penalty),
  :mod:`.export` (``nbgrader export`` with lateness), :mod:`.drivers` (the
  released notebook for a submission without one).

docs/nbgrader.md is the instructor's guide. Nothing here imports nbgrader
at module level except what nbgrader itself loads (the preprocessors and
the plugins), so the CLI stays fast.
"""
