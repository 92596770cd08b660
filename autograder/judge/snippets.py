"""A few lines of Python that rebuild a failed case with the student's own file.

Feedback that says "on a cluttered world" leaves the student guessing; a
snippet they can paste beside their ``P1_astar.py`` runs the very case the
grader ran (the world as placed for this submission, the same calls). The
lesson's toy worlds are rebuilt through the release's ``lesson.py``, which
gives them the geometry the grader gives them. The snippet holds only what
the probe was sent: no expected answer beyond what the test states.
"""

from __future__ import annotations

from autograder.assignment import CLASS, FILENAME, MODULE

from .rubric import Case

# How the release's lesson.py builds each of the lesson's worlds.
LESSON_PLANNERS = {"graph": f"lesson.dijkstra_planner({CLASS})",
                   "grid4": f"lesson.astar_planner({CLASS})"}
MAX_CALLS = 8


def rerun_snippet(case: Case) -> str:
    """Markdown: a code block that reruns ``case`` with the student's file ('' if none)."""
    payload = case.payload
    if payload.get("geometry") in LESSON_PLANNERS:
        lines = [f"from {MODULE} import {CLASS}", "import lesson",
                 f"run = lesson.trace({LESSON_PLANNERS[payload['geometry']]})",
                 "lesson.print_trace(run)  # your run beside the lesson's table"]
    elif "world" in payload and not payload.get("geometry"):
        lines = [*_world_lines(payload["world"]), *_call_lines(payload)]
    else:
        return ""
    code = "\n".join(lines)
    return f"To rerun this case, next to your `{FILENAME}`:\n\n```python\n{code}\n```"


def _world_lines(world: dict) -> list[str]:
    obstacles = ", ".join(f"({_point(lo)}, {_point(hi)})" for lo, hi in world["obstacles"])
    return [
        f"from {MODULE} import {CLASS}, DetOccupancyGrid2D",
        f"occupancy = DetOccupancyGrid2D({_num(world['width'])}, {_num(world['height'])}, "
        f"[{obstacles}])",
        f"astar = {CLASS}({_point(world['lo'])}, {_point(world['hi'])}, "
        f"{_point(world['start'])}, {_point(world['goal'])}, occupancy, "
        f"resolution={_num(world['resolution'])})",
    ]


def _call_lines(payload: dict) -> list[str]:
    if payload.get("kind") == "solve":
        return ["print(astar.solve(), astar.path)"]
    method, calls = payload["method"], payload["calls"][:MAX_CALLS]
    listed = ", ".join("(" + ", ".join(_point(a) for a in args) + ",)" for args in calls)
    return [f"for args in [{listed}]:", f"    print(args, astar.{method}(*args))"]


def _point(xy) -> str:
    return "(" + ", ".join(_num(c) for c in xy) + ")"


def _num(value) -> str:
    """A coordinate as Python source that evaluates to the same float."""
    return repr(int(value)) if float(value).is_integer() else repr(float(value))
