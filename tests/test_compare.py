"""``astar-kit compare``: the table's rows carry the planners' numbers."""

from __future__ import annotations

import argparse

import pytest

from autograder.compare import command
from autograder.maps import load_named
from autograder.oracle import oracle_for
from autograder.planners import search


def compare(argv: list[str]) -> int:
    """Run the subcommand as the CLI would, on its own parser."""
    parser = argparse.ArgumentParser(prog="astar-kit compare")
    command.add_arguments(parser)
    return command.run(parser.parse_args(argv))


def table_rows(out: str) -> dict[str, list[str]]:
    """Table lines by method name -> their columns after the method and priority."""
    rows = {}
    for line in out.splitlines():
        for method in ("Dijkstra", "A*", "weighted A* (1.5)", "weighted A* (3)",
                       "greedy best-first"):
            if line.startswith(method + "  "):
                rows[method] = line[len(method):].split()
    return rows


def test_open_one_obstacle_prints_every_row_with_its_numbers(capsys):
    assert compare(["open_one_obstacle"]) == 0
    out = capsys.readouterr().out
    oracle = oracle_for(load_named("open_one_obstacle"))
    c_star = oracle.optimal_cost()
    assert f"optimal cost C* (oracle): {c_star:.3f}" in out
    assert "heuristic: euclidean" in out
    rows = table_rows(out)
    runs = {
        "Dijkstra": search(oracle, "dijkstra"),
        "A*": search(oracle, "astar"),
        "weighted A* (1.5)": search(oracle, "weighted", 1.5),
        "weighted A* (3)": search(oracle, "weighted", 3.0),
        "greedy best-first": search(oracle, "greedy"),
    }
    assert set(rows) == set(runs)
    for method, result in runs.items():
        columns = rows[method]
        assert str(len(result.expanded)) in columns, method
        assert f"{result.cost:.3f}" in columns, method
        assert f"{result.cost / c_star:.3f}" in columns, method
    assert rows["weighted A* (1.5)"][-1] == "yes" and rows["weighted A* (3)"][-1] == "yes"
    # The spectrum of Chapter 7: fewer expansions, never a cheaper path.
    expanded = [len(runs[m].expanded) for m in ("Dijkstra", "A*", "weighted A* (1.5)")]
    assert expanded == sorted(expanded, reverse=True)


def test_eps_values_choose_the_weighted_rows(capsys):
    assert compare(["u_wall", "--eps", "1.2", "5"]) == 0
    out = capsys.readouterr().out
    assert "weighted A* (1.2)" in out and "weighted A* (5)" in out
    assert "weighted A* (1.5)" not in out


def test_unreachable_goal_says_no_path_on_every_row(capsys):
    assert compare(["walled_off_goal"]) == 0
    out = capsys.readouterr().out
    assert "optimal cost C* (oracle): no path" in out
    rows = table_rows(out)
    assert len(rows) == 5
    for columns in rows.values():
        assert "no path" in " ".join(columns)


def test_graph_map_uses_the_zero_heuristic(capsys):
    assert compare(["dijkstra_5node"]) == 0
    out = capsys.readouterr().out
    assert "heuristic: zero" in out and "h = 0" in out
    assert table_rows(out)["Dijkstra"][1:3] == ["5", "8.000"]


def test_a_map_file_path_works(tmp_path, capsys):
    path = tmp_path / "corridor.map"
    path.write_text("kind: grid\nconnectivity: 4\nrows:\nS..G\n")
    assert compare([str(path)]) == 0
    assert "3.000" in capsys.readouterr().out


def test_bad_map_exits_2_with_one_line_reason(tmp_path, capsys):
    path = tmp_path / "bad.map"
    path.write_text("kind: rectangles\nsize: 10 10\nstart: 1 x\ngoal: 2 2\n")
    assert compare([str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and f"{path}:3:" in lines[0] and "bad number" in lines[0]


def test_unknown_map_name_exits_2_listing_names(capsys):
    assert compare(["no_such_map"]) == 2
    err = capsys.readouterr().err
    assert "no_such_map" in err and "open_one_obstacle" in err


def test_geometric_heuristic_on_a_graph_exits_2(capsys):
    assert compare(["dijkstra_5node", "--heuristic", "euclidean"]) == 2
    assert "needs coordinates" in capsys.readouterr().err


def test_eps_below_one_is_an_argument_error(capsys):
    with pytest.raises(SystemExit) as caught:
        compare(["u_wall", "--eps", "0.5"])
    assert caught.value.code == 2
    assert "eps must be >= 1" in capsys.readouterr().err


def test_start_and_goal_overrides(capsys):
    assert compare(["hw2_simple", "--start", "0", "0", "--goal", "1", "0"]) == 0
    assert "optimal cost C* (oracle): 1.000" in capsys.readouterr().out


def test_the_cli_dispatches_compare(capsys):
    from autograder import cli

    cli.build_parser()  # every command's arguments load
    assert cli.main(["compare", "trace_4x4"]) == 0
    assert "heuristic: manhattan" in capsys.readouterr().out


def test_the_cli_loads_only_the_command_it_runs():
    import subprocess
    import sys

    code = ("import sys; from autograder import cli; cli.main(['rubric', '--help'])")
    done = subprocess.run([sys.executable, "-c", code + "\n"], capture_output=True, text=True)
    listed = subprocess.run(
        [sys.executable, "-c", "import sys\nfrom autograder import cli\ntry:\n"
         "    cli.main(['--help'])\nexcept SystemExit:\n    pass\n"
         "print(sorted(m for m in sys.modules if m.startswith('autograder.')))"],
        capture_output=True, text=True)
    assert done.returncode == 0 and "usage: astar-kit rubric" in done.stdout
    assert "autograder.grade.command" not in listed.stdout
    assert "autograder.nbgrader.command" not in listed.stdout
