"""Late submissions: when a file was handed in, whether that was late, and by how much.

Two kinds of evidence exist:

- a **time** (nbgrader's ``timestamp.txt``, a Blackboard file name's
  ``attempt_<stamp>``), which is late when it is after the due date;
  how late is then known to the second;
- a **mark** in the file name (Canvas's ``_late_`` / ``_LATE_``): the LMS
  decided the file was late but says not by how much.

Times follow nbgrader's convention, so that the kit and nbgrader agree on
who is late: a time with a zone is converted to UTC, a time without one is
taken to be UTC already, and both are kept as naive datetimes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from datetime import datetime, timedelta, timezone


@dataclass(frozen=True)
class Lateness:
    """How late a submission was.

    Attributes
    ----------
    seconds : float or None
        How many seconds after the due date it was handed in; None when
        only a mark in the file name says it was late.
    evidence : str
        Where that comes from, in words for the instructor.
    """

    seconds: float | None
    evidence: str

    def describe(self) -> str:
        """How late, for a person: ``11.75 s``, ``2 h 5 min``, or ``late`` when unknown."""
        return "late" if self.seconds is None else duration(self.seconds)


def parse_time(text: str) -> datetime:
    """Return ``text`` as a naive UTC datetime, read the way nbgrader reads timestamps.

    Accepted: ISO 8601 with or without an offset (``2030-01-01T17:00:00-07:00``),
    and nbgrader's ``2030-01-01 17:00:00.5 UTC`` (a zone name or an offset as
    the third word). A time without a zone is taken as UTC.

    Raises
    ------
    ValueError
        If ``text`` is not a time.
    """
    import dateutil.parser
    import dateutil.tz

    words = text.split()
    zone = None
    try:
        if len(words) == 3 and words[2][:1].isalpha():  # nbgrader's "date time ZONE"
            zone = dateutil.tz.gettz(words[2])
            if zone is None:
                raise ValueError(f"unknown time zone {words[2]!r}")
            text = " ".join(words[:2])
        moment = dateutil.parser.parse(text)
    except (OverflowError, ValueError) as error:  # ParserError is a ValueError
        raise ValueError(f"not a time: {' '.join(words)!r} ({error})") from None
    if zone is not None:
        moment = moment.replace(tzinfo=zone)
    if moment.tzinfo is not None:
        moment = moment.astimezone(timezone.utc).replace(tzinfo=None)
    return moment


def show_time(moment: datetime) -> str:
    """A naive UTC datetime as the kit writes it: ``2030-01-01 17:00:11.75 UTC``."""
    text = moment.strftime("%Y-%m-%d %H:%M:%S")
    if moment.microsecond:
        text += f"{moment.microsecond / 1e6:.6f}".rstrip("0")[1:]
    return f"{text} UTC"


def seconds_late(submitted: datetime, due: datetime,
                 extension: timedelta | None = None) -> float:
    """Seconds between the due date (plus any extension) and ``submitted``; 0 when on time.

    The same rule as nbgrader's ``SubmittedAssignment.total_seconds_late``.
    """
    deadline = due + extension if extension is not None else due
    return max(0.0, (submitted - deadline).total_seconds())


def by_time(submitted: datetime | None, due: datetime | None,
            extension: timedelta | None = None, source: str = "") -> Lateness | None:
    """The lateness of a submission handed in at ``submitted``, or None if on time or unknown."""
    if submitted is None or due is None:
        return None
    seconds = seconds_late(submitted, due, extension)
    if seconds <= 0:
        return None
    deadline = show_time(due) + (f" + an extension of {duration(extension.total_seconds())}"
                                 if extension else "")
    where = f" ({source})" if source else ""
    return Lateness(seconds, f"handed in {show_time(submitted)}{where}, due {deadline}")


def judge(submission, due: datetime | None):
    """Return ``submission`` with its ``late`` set from its own evidence and ``due``.

    A time decides when there is both a time and a due date; otherwise an
    LMS mark in the file name does; otherwise the submission is not late.
    """
    late = by_time(submission.submitted_at, due, source=submission.time_source or "")
    if late is None and submission.late_mark and (submission.submitted_at is None
                                                  or due is None):
        late = Lateness(None, submission.late_mark)
    return replace(submission, late=late)


def as_record(late: Lateness | None) -> dict | None:
    """``late`` as plain data for ``grading.json`` (None when on time)."""
    if late is None:
        return None
    return {"seconds": None if late.seconds is None else round(late.seconds, 3),
            "evidence": late.evidence}


def from_record(data: dict | None) -> Lateness | None:
    """The inverse of :func:`as_record`."""
    if not data:
        return None
    return Lateness(data.get("seconds"), data.get("evidence", ""))


def duration(seconds: float) -> str:
    """A length of time in its two largest units: ``11.75 s``, ``3 min 5 s``, ``1 d 2 h``."""
    if seconds < 60:
        return f"{seconds:.2f}".rstrip("0").rstrip(".") + " s"
    whole = math.floor(seconds)
    units = [("d", 86400), ("h", 3600), ("min", 60), ("s", 1)]
    parts = []
    for name, size in units:
        count, whole = divmod(whole, size)
        if count or parts:
            parts.append((count, name))
    shown = [f"{count} {name}" for count, name in parts[:2] if count]
    return " ".join(shown)
