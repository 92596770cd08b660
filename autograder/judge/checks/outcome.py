"""Reading a solve observation: did solve() run, and what did it return?"""

from __future__ import annotations

from ..misconceptions import name
from ..verdict import Verdict, failed
from .common import not_started, raised_text

NOTE_NOT_BOOL = ("Note: solve() returned a {kind}, not True/False as the docstring asks; "
                 "it was judged by its truth value.")


def solve_blocked(observation: dict) -> Verdict | None:
    """A verdict when solve() could not run or raised, else None."""
    blocked = not_started(observation, "solve()")
    if blocked:
        return blocked
    if "returned" not in observation and not observation.get("raised"):
        return failed("The probe sent no usable observation of solve().")
    error = observation.get("raised")
    if error:
        if error.get("type") == "ExpansionLimit":
            verdict = failed(f"solve() kept expanding states ({error.get('message')}) on a "
                             "world that has far fewer: are closed states skipped (Ch. 5)?",
                             raised="ExpansionLimit")
            return verdict.naming(name("no_closed_set", "solve() expanded more than three "
                                       "times as many states as the world holds, so states "
                                       "were expanded again and again."))
        if error.get("type") == "NotImplementedError":
            return failed("solve() raised NotImplementedError: the stub is not implemented "
                          "yet.", raised="NotImplementedError")
        return failed(f"solve() raised {raised_text(error)}.",
                      raised=error.get("type"))
    return None


def return_note(observation: dict) -> str:
    """A note when solve() returned something other than a bool."""
    kind = observation.get("returned_type")
    if kind and kind != "bool":
        return "\n\n" + NOTE_NOT_BOOL.format(kind=kind)
    return ""
