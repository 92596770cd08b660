"""Entry point of a probe process: ``python -I -m autograder.probe CHANNEL_FD``.

Reads one request (JSON) from stdin, writes events as JSON lines to the
observation channel: ``loaded`` or ``load_error``, then ``case_start`` and
``case_result`` per case (the observation follows on a line of its own),
then ``done``. stdout and stderr belong to the
student and are never read as results.
"""

from __future__ import annotations

import sys

from .session import main

if __name__ == "__main__":
    main(sys.argv[1:])
