"""Reading a solve observation: did solve() run, and what did it return?"""

from __future__ import annotations

from ..verdict import Verdict, failed
from .common import not_started, raised_text
from .diagnose_solve import expanded_states, from_no_expansions, from_reexpansion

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
            return _ran_away(observation, error)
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


def _ran_away(observation: dict, error: dict) -> Verdict:
    """The verdict of a solve() stopped for expanding far more than its world holds."""
    expanded = expanded_states(observation)
    repeated = len(expanded) - len(set(expanded))
    seen = (f" {repeated} of its {len(expanded)} expansions were of states already expanded."
            if repeated else f" No state was expanded twice in its {len(expanded)} expansions.")
    verdict = failed(f"solve() kept going ({error.get('message')}) on a world that has far "
                     f"fewer states.{seen}", raised="ExpansionLimit")
    return verdict.naming(from_reexpansion(observation) or from_no_expansions(observation))
