"""Pieces shared by the checks: reading call results, naming states."""

from __future__ import annotations

from ..verdict import Verdict, failed

MAX_LISTED = 3


def fmt_state(x) -> str:
    """A state as the student would write it: ``(1, 2.5)``."""
    try:
        return "(" + ", ".join(f"{float(c):g}" for c in x) + ")"
    except (TypeError, ValueError):
        return repr(x)


def fmt_value(value) -> str:
    """An observed value, readable."""
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, float):
        return f"{value:.10g}"
    if isinstance(value, list):
        return "[" + ", ".join(fmt_value(v) if not _is_state(v) else fmt_state(v)
                               for v in value) + "]"
    if isinstance(value, dict) and "unencodable" in value:
        return f"an object that is not plain data ({value['unencodable']})"
    if isinstance(value, dict) and "nonfinite" in value:
        return value["nonfinite"]
    return repr(value)


def _is_state(v) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(isinstance(c, float) for c in v)


def raised_text(error: dict) -> str:
    """What the student is told of an exception: its type, and the line it came from.

    The probe sends no exception text (see ``probe/encode.exception``).
    """
    kind = str(error.get("type"))[:80]
    line = error.get("line")
    if not isinstance(line, int):
        return f"{kind} (not in a line of P1_astar.py: in code your stub called)"
    code = str(error.get("code") or "").replace("`", "'")[:160]
    function = str(error.get("function") or "")[:80]
    where = f", in `{function}`" if function.isidentifier() else ""
    return f"{kind} at line {line} of P1_astar.py{where}" + (f": `{code}`" if code else "")


def not_started(observation: dict, during: str, after_constructor: str = "") -> Verdict | None:
    """A verdict when the submission never got to the graded call, else None.

    ``during`` names what was running (for an exit); ``after_constructor``
    is appended to the message when the constructor raised.
    """
    if "missing" in observation:
        return failed(f"Not graded: {observation['missing']}.", missing=True)
    if "exited" in observation:
        return failed(f"The submission called exit ({observation['exited']}) during {during}.",
                      exited=True)
    if "constructor_raised" in observation:
        error = observation["constructor_raised"]
        return failed(f"Constructing AStar raised {raised_text(error)}{after_constructor}.",
                      raised=error.get("type"))
    return None


def not_run(observation: dict, method: str) -> Verdict | None:
    """A verdict for a case whose calls could not be made at all, else None."""
    blocked = not_started(observation, "the case", f" (the constructor calls `distance`; "
                                                   f"{method} could not be called)")
    if blocked:
        return blocked
    if "results" not in observation:
        return failed("The probe sent no usable observation for this case.")
    return None


def raised_message(method: str, args, error: dict) -> str:
    """``method(args) raised Type: message``, for the student."""
    call = f"{method}({', '.join(fmt_state(a) for a in args)})"
    if error.get("type") == "NotImplementedError":
        return f"`{call}` raised NotImplementedError: the stub is not implemented yet."
    return f"`{call}` raised {raised_text(error)}"


def listing(lines: list[str]) -> str:
    """The first few problems as a markdown list, with a count of the rest."""
    shown = [f"- {line}" for line in lines[:MAX_LISTED]]
    if len(lines) > MAX_LISTED:
        shown.append(f"- ... and {len(lines) - MAX_LISTED} more")
    return "\n".join(shown)


def returned_text(observation: dict) -> str:
    """What solve() returned, as the student would write it.

    The probe sends the truth value and the type name, so a bool is quoted
    as itself, None as ``None`` and anything else by its type.
    """
    kind, value = observation.get("returned_type"), observation.get("returned")
    if kind in (None, "bool"):
        return repr(value)
    if kind == "NoneType":
        return "None"
    return f"a {kind} (taken as {bool(value)})"
