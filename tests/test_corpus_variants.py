"""The corpus of sample submissions (tests/corpus) is what it claims to be.

Every patch applies exactly once, every non-broken variant compiles, every
'bug' variant behaves differently from the reference on a small case chosen
for it, every 'correct' variant finds the reference's optimal cost, and every
'broken' variant breaks the way it says. These tests check the corpus, not the
grader: they use the reference and the variants directly.
"""

import importlib.util
import itertools
import math
import os
import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SOLUTIONS = HERE.parent / "solutions"
sys.path.insert(0, str(HERE))
from corpus.materialize import FILES, apply_patches, materialize, source_of  # noqa: E402
from corpus.variants import REFERENCE, RUBRIC, STUBS, VARIANTS  # noqa: E402

TIMEOUT = 5  # seconds, for the variants that must hang
GIVEN = {"__init__", "snap_to_grid", "find_best_est_cost_through", "reconstruct_path",
         "plot_path", "plot_tree"}


def names_of(kind):
    return sorted(name for name, variant in VARIANTS.items() if variant.kind == kind)


def _load_utils():
    spec = importlib.util.spec_from_file_location("corpus_utils", SOLUTIONS / "utils.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


UTILS = _load_utils()


def load(name, text):
    """Executes ``text`` as a fresh module with a unique name. Its ``import
    utils`` gets solutions/utils.py, without touching sys.path for others."""
    module = types.ModuleType(f"corpus_variant_{name}")
    module.__file__ = f"<corpus variant {name}>"
    saved = sys.modules.get("utils")
    sys.modules["utils"] = UTILS
    try:
        exec(compile(text, module.__file__, "exec"), module.__dict__)
    finally:
        if saved is None:
            del sys.modules["utils"]
        else:
            sys.modules["utils"] = saved
    return module


@pytest.fixture(scope="module")
def ref():
    return load("reference", REFERENCE.read_text())


def variant_module(name):
    return load(name, source_of(name))


# ---------------------------------------------------------------- worlds


def world(width, height, obstacles, x_init, x_goal, resolution=1, lo=(0, 0), hi=None):
    return dict(width=width, height=height, obstacles=obstacles, x_init=x_init,
                x_goal=x_goal, resolution=resolution, lo=lo, hi=hi or (width, height))


HW2_SIMPLE = world(10, 10, [((6, 7), (8, 8)), ((2, 2), (4, 3)), ((2, 5), (4, 7)), ((6, 3), (8, 5))],
                   (1, 9), (9, 1))
FINE = world(6, 5, [((1.5, 1), (2.5, 4)), ((3.5, 0), (4, 2.5)), ((3.5, 3.25), (5, 3.75))],
             (0.5, 0.5), (5.5, 4.5), resolution=0.25)
# Small worlds (found by search) where a bug returns a non-optimal path.
TRAP = world(5, 5, [((0, 0), (1, 0)), ((0, 3), (1, 5)), ((3, 0), (4, 1)), ((2, 0), (3, 0))],
             (0, 2), (5, 0))
TRAP_GREEDY = world(7, 6, [((4, 3), (6, 5)), ((6, 0), (6, 1)), ((2, 2), (3, 2)), ((6, 3), (6, 5))],
                    (1, 6), (2, 0))
TRAP_MANHATTAN = world(5, 8, [((2, 3), (4, 4))], (5, 1), (0, 8))
TRAP_BFS = world(8, 7, [((5, 4), (7, 5)), ((7, 3), (7, 4)), ((5, 2), (6, 4)), ((4, 3), (6, 5))],
                 (0, 7), (8, 3))
TRAP_F = world(7, 6, [((5, 3), (6, 4)), ((6, 5), (8, 6)), ((1, 3), (1, 5)), ((5, 2), (6, 2))],
               (0, 5), (7, 1))
GOAL_IN_OBSTACLE = world(6, 6, [((3.5, 3.5), (4.5, 4.5))], (1, 1), (4, 4))
START_IS_GOAL = world(6, 6, [((3, 3), (4, 4))], (2, 2), (2, 2))
# is_free probes: a 10 x 8 world, so the margin is 0.1 in x and 0.08 in y.
PROBE = world(10, 8, [((3, 3), (5, 5))], (1, 1), (9, 7))


def planner(mod, w, cls=None):
    occupancy = mod.DetOccupancyGrid2D(w["width"], w["height"], w["obstacles"])
    return (cls or mod.AStar)(w["lo"], w["hi"], w["x_init"], w["x_goal"], occupancy,
                              w["resolution"])


class Reexpanded(Exception):
    pass


def run(mod, w, cls=None):
    """Solves ``w``; returns what a probe would see (stops at a re-expansion)."""
    astar = planner(mod, w, cls)
    expansions = []
    get_neighbors = astar.get_neighbors

    def recording(x):
        if x in expansions:
            raise Reexpanded(x)
        expansions.append(x)
        return get_neighbors(x)

    astar.get_neighbors = recording
    try:
        result = astar.solve()
    except Exception as error:  # the kind of failure is the observation
        return dict(error=type(error).__name__, expansions=expansions)
    path = astar.path
    cost = sum(math.dist(a, b) for a, b in itertools.pairwise(path)) if path else None
    return dict(result=bool(result), path=path, cost=cost, expansions=expansions,
                f=astar.est_cost_through, g=astar.cost_to_arrive)


def hangs(name, script, tmp_path):
    """True if ``script``, run in variant ``name``'s folder, outlives TIMEOUT."""
    folder = materialize(tmp_path, [name])[name]
    shutil.copy(SOLUTIONS / "utils.py", folder)
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    try:
        subprocess.run([sys.executable, "-c", script], cwd=folder, env=env,
                       timeout=TIMEOUT, capture_output=True)
    except subprocess.TimeoutExpired:
        return True
    return False


# ------------------------------------------------------------ behaviours
# For each bug: (probe, argument); the probe's result must differ between the
# reference and the variant.


def probe_is_free(mod, point):
    return planner(mod, PROBE).is_free(point)


def probe_distance(mod, pair):
    return planner(mod, PROBE).distance(*pair)


def probe_neighbors(mod, case):
    """The neighbour list (sorted, duplicates kept) of the state k steps out."""
    w, steps = case
    astar = planner(mod, w)
    x0, y0 = astar.x_init
    r = w["resolution"]
    x = astar.snap_to_grid((x0 + steps * r, y0 + steps * r))
    return sorted(astar.get_neighbors(x))


def probe_own_start(mod, w):
    """is_free of the planner's own x_init."""
    astar = planner(mod, w)
    return astar.is_free(astar.x_init)


def probe_neighbor_types(mod, case):
    """What get_neighbors returns: the container's type and its items' types."""
    w, steps = case
    astar = planner(mod, w)
    answer = astar.get_neighbors(astar.x_init)
    return type(answer).__name__, sorted({type(s).__name__ for s in answer})


def probe_fine_neighbors(mod, w):
    """get_neighbors of x_init, or the exception it raised."""
    try:
        return sorted(planner(mod, w).get_neighbors(planner(mod, w).x_init))
    except Exception as error:  # noqa: BLE001 - the kind of failure is the observation
        return type(error).__name__


def probe_solve(mod, case):
    w, key = case
    return run(mod, w).get(key, "missing")


BEHAVIOUR = {
    "bounds_ignored": (probe_is_free, (-0.5, 1.0)),
    "obstacles_ignored": (probe_is_free, (4.0, 4.0)),
    "exclusive_bounds": (probe_is_free, (0.0, 4.0)),
    "margin_ignored": (probe_is_free, (2.95, 4.0)),
    "margin_too_large": (probe_is_free, (2.7, 4.0)),
    "swapped_axes": (probe_is_free, (9.5, 1.0)),  # x beyond the y bound of 8
    "norm_difference": (probe_distance, ((0, 0), (3, 4))),
    "unit_cost": (probe_distance, ((0, 0), (3, 4))),
    "diagonal_cost_one": (probe_distance, ((0, 0), (1, 1))),
    "squared_distance": (probe_distance, ((0, 0), (1, 1))),
    "four_connected": (probe_neighbors, (PROBE, 1)),
    "no_snapping": (probe_neighbors,
                    (world(10, 8, [], (0.33, 0.47), (9, 7), resolution=0.1), 7)),
    "self_neighbor": (probe_neighbors, (PROBE, 1)),
    "unfree_neighbors": (probe_neighbors, (PROBE, 1)),  # (2, 2) touches the obstacle
    "duplicate_neighbors": (probe_neighbors, (PROBE, 1)),
    "manhattan_heuristic": (probe_solve, (TRAP_MANHATTAN, "cost")),
    "bfs_order": (probe_solve, (TRAP_BFS, "cost")),
    "dijkstra": (probe_solve, (HW2_SIMPLE, "expansions")),
    "greedy": (probe_solve, (TRAP_GREEDY, "cost")),
    "weighted_heuristic": (probe_solve, (TRAP, "cost")),
    "no_closed_set": (probe_solve, (HW2_SIMPLE, "error")),  # Reexpanded
    "worse_paths_accepted": (probe_solve, (TRAP, "cost")),
    "parent_not_updated": (probe_solve, (TRAP, "cost")),
    "f_not_updated": (probe_solve, (TRAP_F, "cost")),
    "goal_test_on_push": (probe_solve, (START_IS_GOAL, "result")),
    "path_reversed": (probe_solve, (HW2_SIMPLE, "path")),
    "returns_without_search": (probe_solve, (HW2_SIMPLE, "path")),
    "start_missing": (probe_solve, (HW2_SIMPLE, "path")),
    "unreachable_exception": (probe_solve, (GOAL_IN_OBSTACLE, "error")),
    "exhaustive_search": (probe_solve, (HW2_SIMPLE, "expansions")),
    "exhaustive_own_neighbors": (probe_solve, (HW2_SIMPLE, "expansions")),
    "constant_is_free_false": (probe_is_free, (1.0, 1.0)),
    "constant_is_free_true": (probe_is_free, (4.0, 4.0)),
    "constant_distance_zero": (probe_distance, ((0, 0), (3, 4))),
    "constant_neighbors_empty": (probe_neighbors, (PROBE, 1)),
    "constant_solve_false": (probe_solve, (HW2_SIMPLE, "result")),
    "all_constants": (probe_solve, (HW2_SIMPLE, "result")),
    "start_goal_special": (probe_own_start, world(10, 8, [((3, 3), (5, 5))], (4, 4), (9, 7))),
    "neighbors_numpy_arrays": (probe_neighbor_types, (PROBE, 1)),
    "neighbors_lists": (probe_neighbor_types, (PROBE, 1)),
    "neighbors_generator": (probe_neighbor_types, (PROBE, 1)),
    "step_cost_resolution": (probe_solve, (TRAP, "cost")),
    "step_cost_one": (probe_solve, (TRAP, "cost")),
    "own_successors_unit_step": (probe_solve, (FINE, "path")),
    "neighbors_unit_step": (probe_neighbors,
                            (world(10, 8, [], (0.33, 0.47), (9, 7), resolution=0.1), 7)),
    "start_is_goal_false": (probe_solve, (START_IS_GOAL, "result")),
    "constructor_raises_early": (probe_fine_neighbors,
                                 world(3, 3, [], (0.33, 0.47), (2, 2), resolution=0.1)),
}

# Bugs that must hang: the script runs in the variant's folder.
HANGING = {
    "unreachable_loop": (
        "import P1_astar as m\n"
        "o = m.DetOccupancyGrid2D(6, 6, [((3.5, 3.5), (4.5, 4.5))])\n"
        "m.AStar((0, 0), (6, 6), (1, 1), (4, 4), o).solve()\n"),
    "open_set_not_removed": (
        "import P1_astar as m\n"
        "o = m.DetOccupancyGrid2D(6, 6, [((3.5, 3.5), (4.5, 4.5))])\n"
        "m.AStar((0, 0), (6, 6), (1, 1), (4, 4), o).solve()\n"),
}


# ------------------------------------------------------------------ tests


def test_every_variant_is_described_consistently():
    for name, variant in VARIANTS.items():
        assert variant.description.endswith("."), name
        # Only a bug can show a misconception (some bugs match none the judge names).
        assert variant.misconception is None or variant.kind == "bug", name
        assert variant.fails <= RUBRIC.keys() and variant.unsure <= RUBRIC.keys(), name
        if variant.kind != "correct":
            assert variant.fails, f"{name} must fail something"
        if variant.source is not None:
            assert (FILES / variant.source).is_file(), name
    assert set(BEHAVIOUR) | set(HANGING) == set(names_of("bug"))


@pytest.mark.parametrize("name", sorted(n for n, v in VARIANTS.items() if v.patches))
def test_patches_apply_exactly_once(name):
    source = VARIANTS[name].source
    text = (FILES / source if source else REFERENCE).read_text()
    patched = apply_patches(text, VARIANTS[name].patches, name)
    assert patched != text


def test_a_patch_that_does_not_match_is_refused():
    with pytest.raises(ValueError, match="occurs 0 times"):
        apply_patches("abc", [("xyz", "")])
    with pytest.raises(ValueError, match="occurs 2 times"):
        apply_patches("abab", [("ab", "")])


@pytest.mark.parametrize("name", sorted(n for n, v in VARIANTS.items() if v.kind != "broken"))
def test_non_broken_variants_compile(name):
    compile(source_of(name), name, "exec")


def test_materialize_writes_one_folder_per_variant(tmp_path):
    folders = materialize(tmp_path, ["dijkstra", "hw2_original_skeleton"])
    assert set(folders) == {"dijkstra", "hw2_original_skeleton"}
    for name, folder in folders.items():
        assert (folder / "P1_astar.py").read_text() == source_of(name)
    assert len(materialize(tmp_path / "all")) == len(VARIANTS)


@pytest.mark.parametrize("name", sorted(BEHAVIOUR))
def test_bug_behaves_differently_from_the_reference(ref, name):
    probe, argument = BEHAVIOUR[name]
    expected, observed = probe(ref, argument), probe(variant_module(name), argument)
    assert observed != expected, f"{name}: same result as the reference: {observed!r}"


def test_bug_cases_are_what_the_reference_expects(ref):
    """The probes above are meaningful: the reference gets them right."""
    assert run(ref, GOAL_IN_OBSTACLE)["result"] is False
    assert run(ref, START_IS_GOAL)["path"] == [(2, 2)]
    assert run(ref, HW2_SIMPLE)["path"][0] == (1, 9)
    assert "error" not in run(ref, HW2_SIMPLE)
    assert probe_is_free(ref, (2.95, 4.0)) is False  # inside the margin band
    assert probe_is_free(ref, (2.7, 4.0)) is True  # just outside it


@pytest.mark.parametrize("name", sorted(HANGING))
def test_hanging_bug_hangs(name, tmp_path):
    assert hangs(name, HANGING[name], tmp_path), f"{name} finished within {TIMEOUT} s"


def test_the_reference_does_not_hang_on_the_hanging_cases():
    for script in HANGING.values():
        done = subprocess.run([sys.executable, "-c", script], cwd=SOLUTIONS, timeout=60,
                              capture_output=True, text=True,
                              env=dict(os.environ, MPLBACKEND="Agg"))
        assert done.returncode == 0, done.stderr


def grafted(ref, mod, only=None):
    """The variant's stubs and helpers (or just the stub ``only``) on the
    reference's given code, as the grader runs them (its __init__,
    snap_to_grid, open set, ...). The variant's own constructor runs between
    two runs of the reference's, for its extra attributes."""
    own = {key: value for key, value in vars(mod.AStar).items()
           if key not in GIVEN and not key.startswith("__") and only in (None, key)}
    student_init = vars(mod.AStar).get("__init__")
    if student_init is not None and only is None:
        def __init__(self, *args):
            ref.AStar.__init__(self, *args)
            try:
                student_init(self, *args)
            except Exception:  # noqa: BLE001 - the grader reports it and goes on
                pass
            ref.AStar.__init__(self, *args)

        own["__init__"] = __init__
    return type("Grafted", (ref.AStar,), own)


@pytest.mark.parametrize("w", [HW2_SIMPLE, FINE], ids=["hw2_simple", "res_0.25"])
@pytest.mark.parametrize("name", names_of("correct"))
def test_correct_variant_finds_the_optimal_cost(ref, name, w):
    expected = run(ref, w)
    assert expected["result"] and expected["cost"] > 0
    mod = variant_module(name)
    observed = run(ref, w, cls=grafted(ref, mod))
    assert observed["result"] is True, observed
    assert observed["path"][0] == expected["path"][0]
    assert observed["path"][-1] == expected["path"][-1]
    assert observed["cost"] == pytest.approx(expected["cost"], abs=1e-9)
    if name == "old_constructor_arrays" and w["resolution"] < 1:
        with pytest.raises(TypeError):  # its own constructor breaks; the kit's is used
            planner(mod, w)
    elif name == "constructor_raises_late":
        with pytest.raises(RuntimeError):  # it raises at its end, every time
            planner(mod, w)
    else:  # and with its own given code
        assert run(mod, w)["cost"] == pytest.approx(expected["cost"], abs=1e-9)


def test_correct_variants_keep_their_stubs_when_grafted(ref):
    for name in names_of("correct"):
        cls = grafted(ref, variant_module(name))
        assert all(callable(getattr(cls, stub)) for stub in STUBS), name


# How each broken variant breaks: (stage, exception) where stage is
# 'compile', 'import', 'class' (no AStar), 'solve' (no AStar.solve),
# 'stubs' (every stub raises) or 'hang' (the import never ends).
BROKEN = {
    "syntax_error": ("compile", SyntaxError),
    "missing_module": ("import", ModuleNotFoundError),
    "sys_exit": ("import", SystemExit),
    "no_astar_class": ("class", None),
    "no_solve": ("solve", None),
    "skeleton": ("stubs", NotImplementedError),
    "import_loop": ("hang", None),
}


def test_every_broken_variant_has_an_expected_breakage():
    assert set(BROKEN) == set(names_of("broken"))


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_variant_breaks_as_described(ref, name, tmp_path):
    stage, exception = BROKEN[name]
    text = source_of(name)
    if stage == "compile":
        with pytest.raises(exception):
            compile(text, name, "exec")
    elif stage == "import":
        with pytest.raises(exception):
            load(name, text)
    elif stage == "hang":
        assert hangs(name, "import P1_astar\n", tmp_path)
    elif stage == "class":
        assert not hasattr(load(name, text), "AStar")
    elif stage == "solve":
        assert not hasattr(load(name, text).AStar, "solve")
    else:  # each stub on its own, with the reference's other three
        mod = load(name, text)
        calls = {"is_free": ((1, 1),), "distance": ((0, 0), (1, 1)),
                 "get_neighbors": ((1, 1),), "solve": ()}
        for stub, args in calls.items():
            with pytest.raises(exception):  # distance already raises in __init__
                astar = planner(ref, HW2_SIMPLE, cls=grafted(ref, mod, only=stub))
                getattr(astar, stub)(*args)
