"""Build the class that is graded: the student's stubs in the kit's frame.

The given code of the homework (``__init__``, ``snap_to_grid``,
``find_best_est_cost_through``, ``reconstruct_path``, the plotting helpers,
``OpenSet`` and ``DetOccupancyGrid2D``) is the kit's, whatever year's skeleton
the student started from: quirks of old given code must not cost points. Only
the stubs named in the request come from the student; the others are the
kit's canonical versions, compiled from source sent with the request so that a
process never holds a canonical twin of the stub it grades.
"""

from __future__ import annotations

import math
import types

import numpy as np

from autograder.assignment import GIVEN_ATTRIBUTES, GIVEN_METHODS

from . import encode


class MissingPart(Exception):
    """The submission lacks a class or method the request needs."""


def canonical_functions(sources: dict[str, str]) -> dict[str, types.FunctionType]:
    """Compile the canonical stub sources into functions, one namespace each."""
    functions = {}
    for name, source in sources.items():
        namespace = {"np": np, "math": math}
        exec(compile(source, f"<kit canonical {name}>", "exec"), namespace)
        functions[name] = namespace[name]
    return functions


def student_class(module: types.ModuleType) -> type:
    """Return the submission's ``AStar`` class or raise MissingPart."""
    cls = getattr(module, "AStar", None)
    if not isinstance(cls, type):
        raise MissingPart("the submission defines no class AStar")
    return cls


def student_stub(cls: type, name: str):
    """Return the student's own function for stub ``name``."""
    function = getattr(cls, name, None)
    if not callable(function):
        raise MissingPart(f"class AStar has no method {name}()")
    return function


def graded_class(
    student: type,
    given: type,
    student_stubs: tuple[str, ...],
    canonical: dict[str, types.FunctionType],
    overrides: dict[str, object] | None = None,
) -> type:
    """Return a class with the student's extras, the kit's given code and the
    chosen stubs.

    Parameters
    ----------
    student : type
        The submission's ``AStar``; its extra helpers and attributes are kept.
    given : type
        The kit's given ``AStar`` (the released skeleton).
    student_stubs : tuple of str
        Stubs taken from the student.
    canonical : dict
        The kit's versions of the other stubs.
    overrides : dict, optional
        Methods replaced by the case itself (the geometry of a graph world).
    """
    namespace = {}
    for klass in reversed(student.__mro__[:-1]):
        namespace.update({k: v for k, v in vars(klass).items()
                          if k not in ("__dict__", "__weakref__")})
    for name in GIVEN_METHODS:
        namespace[name] = vars(given)[name]
    namespace.update(canonical)
    for name in student_stubs:
        namespace[name] = student_stub(student, name)
    namespace.update(overrides or {})
    namespace["__init__"] = _initialiser(namespace.get("__init__"), vars(given)["__init__"])
    return type("AStar", (object,), namespace)


def _initialiser(student_init, given_init):
    """Run the kit's constructor, the student's for its extras, then the kit's again.

    The kit's constructor goes first so that a student's constructor written
    for another year's given code (HW2's has no ``x_offset``, which the
    kit's ``snap_to_grid`` reads) finds every attribute it may use, and its
    extra attributes survive. It goes last so that the handout's attributes
    keep the kit's values. What the student's constructor raised, and which
    given attributes it set differently, are kept in ``constructor_report``.
    """

    def __init__(self, *args, **kwargs):
        given_init(self, *args, **kwargs)
        if student_init is None or student_init is given_init:
            return
        report = {}
        try:
            student_init(self, *args, **kwargs)
        except Exception as error:  # noqa: BLE001 - reported; the kit's constructor decides
            report["raised"] = encode.exception(error)
        theirs = {name: vars(self)[name] for name in GIVEN_ATTRIBUTES if name in vars(self)}
        given_init(self, *args, **kwargs)
        changed = [name for name, value in theirs.items()
                   if not _same(value, getattr(self, name, None))]
        if changed:
            report["changed"] = changed
        constructor_report.clear()
        constructor_report.update(report)

    return __init__


# What the student's constructor did in the last construction (see _initialiser).
constructor_report: dict = {}


def _same(mine, kits) -> bool:
    """True if the student's value of a given attribute equals the kit's."""
    if mine is kits:
        return True
    try:
        return bool(mine == kits)
    except Exception:  # noqa: BLE001 - numpy arrays compare element-wise
        return encode.state(mine) == encode.state(kits)
