"""Run one case of a request against the graded class; return observations.

Two kinds of case:

``call``
    Build the world and call one method on a list of argument tuples
    (``is_free``, ``distance`` or ``get_neighbors`` graded directly).
``solve``
    Build the world (optionally with the toy-world geometry of the lesson),
    run ``solve()`` under a Recorder and report what it returned, the path,
    the expansions and the labels.
"""

from __future__ import annotations

from . import compose, encode, geometry
from .record import (
    ExpansionLimit,
    Recorder,
    observed_get_neighbors,
    observed_is_free,
    snapshot,
)

ENCODERS = {"is_free": encode.truth, "distance": encode.number,
            "get_neighbors": encode.neighbor_states}


def run_case(case: dict, build_class, occupancy_class) -> dict:
    """Return the observations of ``case``.

    Parameters
    ----------
    case : dict
        The case as sent by the judge.
    build_class : callable
        ``build_class(overrides) -> type``: the graded AStar class.
    occupancy_class : type
        The kit's DetOccupancyGrid2D.
    """
    runner = {"call": _run_call, "solve": _run_solve}[case["kind"]]
    return runner(case, build_class, occupancy_class)


def _construct(cls, occupancy_class, world: dict):
    occupancy = occupancy_class(world["width"], world["height"],
                                [tuple(map(tuple, ob)) for ob in world["obstacles"]])
    compose.constructor_report.clear()
    return cls(tuple(world["lo"]), tuple(world["hi"]), tuple(world["start"]),
               tuple(world["goal"]), occupancy, world["resolution"])


def _with_constructor(observation: dict) -> dict:
    """The observation, with what the student's constructor did when it says anything."""
    if compose.constructor_report:
        observation["constructor"] = dict(compose.constructor_report)
    return observation


def _run_call(case, build_class, occupancy_class) -> dict:
    try:
        astar = _construct(build_class({}), occupancy_class, case["world"])
    except Exception as error:  # noqa: BLE001
        return {"constructor_raised": encode.exception(error)}
    method = getattr(astar, case["method"])
    encoder = ENCODERS[case["method"]]
    results = []
    for args in case["calls"]:
        try:
            value = method(*[tuple(a) for a in args])
            result = {"kind": _neighbors_kind(value)} if case["method"] == "get_neighbors" else {}
            result["value"] = encoder(value)
            results.append(result)
        except Exception as error:  # noqa: BLE001
            results.append({"raised": encode.exception(error)})
    return _with_constructor({"results": results})


def _neighbors_kind(value) -> str:
    """``list of tuple`` for any list of tuples (subclasses too), else what it is."""
    return "list of tuple" if encode.is_state_list(value) and value else encode.kind_of(value)


def _run_solve(case, build_class, occupancy_class) -> dict:
    recorder = Recorder(full=case.get("record") == "full", limit=case["max_expansions"])
    overrides = {}
    if case.get("geometry"):
        overrides = geometry.OVERRIDES[case["geometry"]](case["geometry_spec"])
    cls = build_class(overrides)
    cls.get_neighbors = observed_get_neighbors(cls.get_neighbors, recorder)
    cls.is_free = observed_is_free(cls.is_free, recorder)
    try:
        astar = _construct(cls, occupancy_class, case["world"])
    except Exception as error:  # noqa: BLE001
        return {"constructor_raised": encode.exception(error)}
    observation = {"raised": None}
    recorder.active = True
    try:
        result = astar.solve()
        observation["returned"] = encode.truth(result)
        observation["returned_type"] = type(result).__name__
    except ExpansionLimit as error:
        observation["raised"] = {"type": "ExpansionLimit", "message": str(error)}
    except Exception as error:  # noqa: BLE001
        observation["raised"] = encode.exception(error)
    recorder.active = False
    path = getattr(astar, "path", None)
    observation.update(
        path=None if path is None else encode.states(path),
        expansions=recorder.expansions,
        truncated=recorder.truncated,
        neighbors_returned=recorder.off_contract,
        is_free_calls=recorder.free_checks,
        final=snapshot(astar),
    )
    if recorder.full:
        observation["snapshots"] = recorder.snapshots
    return _with_constructor(observation)
