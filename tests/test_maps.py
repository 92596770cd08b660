"""The map reader: every shipped map loads, and every bad file says where it is bad."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from autograder.maps import (
    MAPS_DIR,
    MapError,
    available_maps,
    load_map,
    load_named,
    resolve_map,
)
from autograder.oracle import oracle_for
from autograder.world import GraphWorld, GridWorld, RectWorld

LESSON_MAPS = {
    "hw2_simple", "trace_4x4", "dijkstra_5node", "maze_straight_line", "u_wall",
    "walled_off_goal", "radius_gap", "open_one_obstacle",
}


def write(tmp_path: Path, text: str, name: str = "bad.map") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# -- the shipped maps -------------------------------------------------------


def test_every_lesson_map_is_shipped():
    assert LESSON_MAPS <= set(available_maps())


@pytest.mark.parametrize("name", available_maps())
def test_each_map_loads_and_names_itself(name):
    world = load_named(name)
    assert world.name == name
    assert isinstance(world, RectWorld | GridWorld | GraphWorld)
    oracle = oracle_for(world)
    assert oracle.is_free(oracle.start)


def test_hw2_simple_is_the_handout_world():
    world = load_named("hw2_simple")
    assert world == RectWorld(
        "hw2_simple", 10, 10,
        (((6, 7), (8, 8)), ((2, 2), (4, 3)), ((2, 5), (4, 7)), ((6, 3), (8, 5))),
        (1, 9), (9, 1), resolution=1.0,
    )
    assert world.lo == (0.0, 0.0) and world.hi == (10.0, 10.0)


def test_trace_4x4_is_the_chapter_5_grid():
    world = load_named("trace_4x4")
    assert isinstance(world, GridWorld)
    assert (world.width, world.height, world.connectivity) == (4, 4, 4)
    assert world.blocked == {(1, 1), (2, 1)}
    assert (world.start, world.goal) == ((0, 0), (3, 3))


def test_dijkstra_5node_is_the_chapter_3_graph():
    world = load_named("dijkstra_5node")
    assert isinstance(world, GraphWorld)
    assert set(world.edges) == {
        ("S", "A", 2), ("S", "B", 5), ("A", "B", 1), ("A", "C", 7),
        ("B", "C", 3), ("C", "G", 2), ("B", "G", 6),
    }
    assert (world.start, world.goal) == ("S", "G")


def test_straight_line_stalls_in_the_maze_but_a_plan_exists():
    world = load_named("maze_straight_line")
    (sx, sy), (gx, gy) = world.start, world.goal
    segment = [(sx + t / 200 * (gx - sx), sy + t / 200 * (gy - sy)) for t in range(201)]
    assert not all(world.is_free(p) for p in segment), "the straight line should hit a wall"
    assert oracle_for(world).optimal_cost() is not None


def test_walled_off_goal_is_free_but_unreachable():
    oracle = oracle_for(load_named("walled_off_goal"))
    assert oracle.is_free(oracle.goal)
    assert oracle.optimal_cost() is None
    assert oracle.optimal_path() is None


def _radius_gap_with(tmp_path: Path, radius: float) -> RectWorld:
    text = (MAPS_DIR / "radius_gap.map").read_text()
    text, count = re.subn(r"(?m)^inflate: *[0-9.]+", f"inflate: {radius}", text)
    assert count == 1
    return load_map(write(tmp_path, text, "radius_gap.map"))


@pytest.mark.parametrize("radius, passable", [(0, True), (0.2, True), (0.7, False), (1.0, False)])
def test_radius_gap_closes_when_the_robot_is_large(tmp_path, radius, passable):
    world = _radius_gap_with(tmp_path, radius)
    assert (oracle_for(world).optimal_cost() is not None) is passable


def test_inflated_grows_every_obstacle_on_each_side():
    world = RectWorld("w", 10, 10, (((2, 2), (4, 3)),), (0, 0), (9, 9))
    assert world.inflated(0.5).obstacles == (((1.5, 1.5), (4.5, 3.5)),)
    assert load_named("radius_gap") == _shifted_radius_gap()


def _shifted_radius_gap() -> RectWorld:
    base = RectWorld("radius_gap", 10, 10, (((0, 4), (4.25, 6)), ((5.75, 4), (10, 6))),
                     (2, 1), (8, 9), resolution=0.5)
    return base.inflated(0.2)


# -- names and paths ---------------------------------------------------------


def test_load_named_accepts_the_extension():
    assert load_named("trace_4x4.map") == load_named("trace_4x4")


def test_unknown_name_lists_the_available_maps():
    with pytest.raises(MapError) as caught:
        load_named("no_such_world")
    message = str(caught.value)
    assert "no_such_world" in message
    for name in LESSON_MAPS:
        assert name in message


def test_resolve_map_takes_paths_and_names(tmp_path):
    path = write(tmp_path, "kind: graph\nstart: a\ngoal: b\nedge: a b 1\n", "g.map")
    assert resolve_map(path) == path
    assert resolve_map("u_wall") == MAPS_DIR / "u_wall.map"
    with pytest.raises(MapError, match="open_one_obstacle"):
        resolve_map(tmp_path / "missing.map")


def test_unreadable_file_is_a_map_error(tmp_path):
    with pytest.raises(MapError, match="cannot read"):
        load_map(tmp_path / "absent.map")


# -- malformed kit maps --------------------------------------------------------

RECT_HEAD = "kind: rectangles\nsize: 10 10\n"

MALFORMED = [
    # (text, line, fragment of the reason)
    ("", 1, "no 'kind:' line"),
    ("# only a comment\nsize: 3 3\n", 2, "no 'kind:' line"),
    ("kind: hexagons\n", 1, "unknown kind 'hexagons'"),
    (RECT_HEAD + "start: 1 1\ngoal: 2 2\nobstcle: 1 1 2 2\n", 5, "unknown key 'obstcle'"),
    (RECT_HEAD + "start: 1 1\ngoal 2 2\n", 4, "expected 'key: value'"),
    (RECT_HEAD + "start: 1 x\ngoal: 2 2\n", 3, "bad number 'x' in 'start'"),
    (RECT_HEAD + "start: 1 1 1\ngoal: 2 2\n", 3, "'start' expects 2 numbers"),
    (RECT_HEAD + "start: 1 nan\ngoal: 2 2\n", 3, "must be finite"),
    (RECT_HEAD + "goal: 2 2\n", 1, "needs a 'start:' line"),
    ("kind: rectangles\nstart: 1 1\ngoal: 2 2\n", 1, "needs a 'size:' line"),
    (RECT_HEAD + "start: 1 1\nstart: 2 2\ngoal: 3 3\n", 4, "'start' given twice (first on line 3)"),
    (RECT_HEAD + "start: 3 3\ngoal: 9 9\nobstacle: 2 2 4 4\n", 3, "'start' (3, 3) is inside an"),
    (RECT_HEAD + "start: 1 1\ngoal: 11 1\n", 4, "outside the bounds"),
    (RECT_HEAD + "start: 1 1\ngoal: 5.3 5.4\nobstacle: 4.9 4.9 5.1 5.1\n", 4, "snaps to (5, 5)"),
    (RECT_HEAD + "start: 1 1\ngoal: 2 2\nobstacle: 4 4 3 5\n", 5, "lower corner exceeds"),
    (RECT_HEAD + "start: 1 1\ngoal: 2 2\nresolution: 0\n", 5, "'resolution' must be positive"),
    (RECT_HEAD + "start: 1 1\ngoal: 2 2\ninflate: -1\n", 5, "'inflate' must be >= 0"),
    ("kind: rectangles\nsize: 0 4\nstart: 0 0\ngoal: 0 0\n", 2, "'size' must be positive"),
    ("kind: grid\nrows:\n....\n...\n", 4, "ragged rows"),
    ("kind: grid\nrows:\nS..\n\n..G\n", 4, "blank line inside the rows block"),
    ("kind: grid\nrows:\nS.x\n..G\n", 3, "bad cell 'x' in column 3"),
    ("kind: grid\nrows:\nS.S\n..G\n", 3, "more than one S"),
    ("kind: grid\nrows:\n...\n..G\n", 1, "needs a 'start:' line or an S"),
    ("kind: grid\nstart: 0 0\nrows:\nS..\n..G\n", 2, "'start' given twice"),
    ("kind: grid\nstart: 1 1\nrows:\n.#.\n.#G\n", 2, "'start' (1, 1) is a blocked cell"),
    ("kind: grid\nstart: 0 5\nrows:\n...\n..G\n", 2, "outside the 3 x 2 grid"),
    ("kind: grid\nconnectivity: 6\nrows:\nS.G\n", 2, "must be 4 or 8"),
    ("kind: grid\nrows: ...\n", 2, "'rows:' takes no value"),
    ("kind: grid\nrows:\n", 2, "followed by no rows"),
    ("kind: grid\nstart: 0 0\n", 1, "needs a 'rows:' line"),
    ("kind: graph\nstart: S\ngoal: G\nedge: S G\n", 4, "'edge' expects 'NODE NODE WEIGHT'"),
    ("kind: graph\nstart: S\ngoal: G\nedge: S G two\n", 4, "bad number 'two'"),
    ("kind: graph\nstart: S\ngoal: G\nedge: S G -1\n", 4, "weight must be >= 0"),
    ("kind: graph\nstart: S\ngoal: G\nedge: S S 1\n", 4, "joins a node to itself"),
    ("kind: graph\nstart: S\ngoal: G\nedge: S G 1\nedge: G S 2\n", 5,
     "edge G-S given twice (first on line 4)"),
    ("kind: graph\nstart: X\ngoal: G\nedge: S G 1\n", 2, "'start' 'X' is not a node"),
    ("kind: graph\nstart: S\ngoal: G\n", 1, "needs at least one 'edge:' line"),
    ("kind: graph\nstart: S\ngoal: G\nedge: S G 1\nobstacle: 1 1 2 2\n", 5, "unknown key"),
]


@pytest.mark.parametrize("text, line, fragment", MALFORMED)
def test_malformed_map_names_file_and_line(tmp_path, text, line, fragment):
    path = write(tmp_path, text)
    with pytest.raises(MapError) as caught:
        load_map(path)
    error = caught.value
    assert error.line == line
    assert str(error).startswith(f"{path}:{line}: ")
    assert fragment in error.reason


def test_comments_and_commas_are_allowed(tmp_path):
    path = write(tmp_path, "# a world\nkind: rectangles  # HW2\nsize: 4, 4\nstart: 1,1\n"
                           "goal: 3 3   # top right\nname: tiny\n")
    world = load_map(path)
    assert (world.name, world.start, world.goal) == ("tiny", (1.0, 1.0), (3.0, 3.0))


def test_bounds_and_resolution_are_read(tmp_path):
    path = write(tmp_path, RECT_HEAD + "bounds: -1 -2 11 12\nresolution: 0.25\n"
                                       "start: 0.3 0.7\ngoal: 5 5\n")
    world = load_map(path)
    assert (world.lo, world.hi, world.resolution) == ((-1, -2), (11, 12), 0.25)


def test_grid_start_and_goal_keys_replace_the_marks(tmp_path):
    world = load_map(write(tmp_path, "kind: grid\nstart: 0 0\ngoal: 2 0\nrows:\n..#\n...\n"))
    assert (world.start, world.goal, world.blocked) == ((0, 0), (2, 0), {(2, 1)})
    assert (world.width, world.height, world.connectivity) == (3, 2, 8)


def test_caller_overrides_start_and_goal(tmp_path):
    world = load_named("hw2_simple", start=(0, 0), goal=(10, 10))
    assert (world.start, world.goal) == ((0.0, 0.0), (10.0, 10.0))
    assert load_named("dijkstra_5node", start="B").start == "B"
    with pytest.raises(MapError) as caught:
        load_named("hw2_simple", start=(3, 2.5))
    assert caught.value.line is None
    assert "given by the caller" in str(caught.value)


# -- MovingAI ------------------------------------------------------------------

MOVINGAI = """type octile
height 3
width 4
map
.@..
.T.G
S..W
"""


def test_movingai_map_reads_as_an_8_connected_grid(tmp_path):
    world = load_map(write(tmp_path, MOVINGAI, "arena.map"))
    assert isinstance(world, GridWorld)
    assert (world.name, world.width, world.height, world.connectivity) == ("arena", 4, 3, 8)
    # The first map row is the top (y = 2): '@' at column 1, 'T' at (1, 1), 'W' at (3, 0).
    assert world.blocked == {(1, 2), (1, 1), (3, 0)}
    # Defaults: the first and the last free cell in file order.
    assert world.start == (0, 2) and world.goal == (2, 0)
    cost = oracle_for(world).optimal_cost()
    assert cost == pytest.approx(2 + math.sqrt(2))


def test_movingai_start_and_goal_from_the_caller(tmp_path):
    path = write(tmp_path, MOVINGAI, "arena.map")
    world = load_map(path, start=("0", "0"), goal="3,1")
    assert (world.start, world.goal) == ((0, 0), (3, 1))
    with pytest.raises(MapError, match=r"goal \(3, 0\) \(given by the caller\) is not a free"):
        load_map(path, goal=(3, 0))


@pytest.mark.parametrize("text, line, fragment", [
    (MOVINGAI.replace("height 3", "height three"), 2, "'height' must be a positive whole number"),
    (MOVINGAI.replace("width 4\n", ""), 3, "no 'width' line"),
    (MOVINGAI.replace("map\n", ""), 4, "bad MovingAI header line"),
    (MOVINGAI.replace(".T.G", ".T."), 6, "row has 3 cells, the header's width is 4"),
    (MOVINGAI.replace("S..W\n", ""), 6, "expected 3 map rows"),
    (MOVINGAI.replace(".T.G", ".T.?"), 6, "bad terrain '?' in column 4"),
    ("type octile\nheight 1\nwidth 2\nmap\n@@\n", 5, "no free cell"),
])
def test_malformed_movingai_names_file_and_line(tmp_path, text, line, fragment):
    path = write(tmp_path, text, "arena.map")
    with pytest.raises(MapError) as caught:
        load_map(path)
    assert caught.value.line == line
    assert str(caught.value).startswith(f"{path}:{line}: ")
    assert fragment in caught.value.reason


def test_readme_documents_every_lesson_map():
    readme = (MAPS_DIR / "README.md").read_text()
    for name in LESSON_MAPS:
        assert f"`{name}`" in readme
