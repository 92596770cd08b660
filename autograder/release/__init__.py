"""The student release, built from the instructor's master copy in ``solutions/``.

- ``markers``: finds the solution regions of ``P1_astar.py``, stubs them out
  and extracts reference methods (pure text, no I/O).
- ``build``: plans every output file of the release and writes or checks it.
- ``command``: the ``astar-kit release`` subcommand.
"""
