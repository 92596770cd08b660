"""Progress of a batch: a bar on a terminal, one plain line per student otherwise."""

from __future__ import annotations

import sys
from contextlib import contextmanager


@contextmanager
def reporter(total: int):
    """Yield ``progress(submission, record_or_None)``; None means skipped (done before)."""
    if sys.stderr.isatty():
        from tqdm import tqdm

        with tqdm(total=total, unit="student", file=sys.stderr) as bar:
            def tick(submission, record):
                bar.set_postfix_str(submission.student)
                bar.update(1)

            yield tick
        return

    done = 0

    def line(submission, record):
        nonlocal done
        done += 1
        what = ("already graded, skipped" if record is None else
                f"{record['total']:g}/{record['max']:g} {record['status']}")
        print(f"[{done}/{total}] {submission.student}: {what}", file=sys.stderr, flush=True)

    yield line
