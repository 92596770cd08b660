"""Gates: what a stub must show before any of its tests can earn a point.

A test names a behaviour, and some behaviours are had for free by a stub
that does nothing: an ``is_free`` that always says False "rejects every
state outside the bounds", a ``distance`` that always says 0 "is
symmetric". A call stub whose every answer over the rubric's calls is the
same value is constant, whatever the value and its type, and earns none of
its stub's points. (``solve``'s failure cases have a gate of their own, in
``checks/solve.py``: returning False counts only beside a found path.)
"""

from __future__ import annotations

import json

from autograder.assignment import CALL_STUBS

from .checks.common import fmt_value
from .verdict import Verdict, failed

CALL_GROUPS = CALL_STUBS


def constant_answer(group: str, observations) -> Verdict | None:
    """A failed verdict when every call of ``group`` that returned got one value.

    Parameters
    ----------
    group : str
        The stub, one of CALL_GROUPS.
    observations : iterable of dict
        The observations of every case the stub was run on.
    """
    answers: dict[str, object] = {}
    calls = 0
    for observation in observations:
        results = observation.get("results") if isinstance(observation, dict) else None
        for result in results if isinstance(results, list) else ():
            if isinstance(result, dict) and "value" in result:
                calls += 1
                answers.setdefault(json.dumps(result["value"], sort_keys=True),
                                   result["value"])
                if len(answers) > 1:
                    return None
    if len(answers) != 1 or calls < 2:
        return None
    (value,) = answers.values()
    return failed(f"`{group}` returned {fmt_value(value)} for every one of the {calls} calls "
                  "the rubric made, though the right answers differ between them: a stub "
                  "that returns a constant earns none of its tests.", constant=True)
