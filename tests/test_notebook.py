"""The driver notebook: committed clean, and runs top to bottom with the reference."""

from __future__ import annotations

import base64
import io
import shutil
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from PIL import Image

REPO = Path(__file__).resolve().parents[1]
ASSIGNMENT = REPO / "assignment"
NOTEBOOK = "sim_astar.ipynb"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def code_cells(notebook) -> list:
    return [cell for cell in notebook.cells if cell.cell_type == "code"]


def test_the_committed_notebook_has_no_outputs():
    notebook = nbformat.read(REPO / "solutions" / NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    for cell in code_cells(notebook):
        assert cell.outputs == [] and cell.execution_count is None, cell.source[:60]


def test_the_notebook_drives_the_students_module():
    source = "\n".join(cell.source for cell in code_cells(
        nbformat.read(ASSIGNMENT / NOTEBOOK, as_version=4)))
    for needed in ("%matplotlib inline", "from P1_astar import", "from utils import",
                   "resolution=0.1", "seed=", "plot_path(", "plot_tree("):
        assert needed in source, f"the notebook should contain {needed!r}"


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The release notebook, run top to bottom with the reference P1_astar.py in place."""
    folder = tmp_path_factory.mktemp("notebook") / "assignment"
    shutil.copytree(ASSIGNMENT, folder, ignore=shutil.ignore_patterns("__pycache__", ".*"))
    shutil.copy(REPO / "solutions" / "P1_astar.py", folder / "P1_astar.py")
    notebook = nbformat.read(folder / NOTEBOOK, as_version=4)
    # The timeout only stops a hung kernel; nothing here asserts on time.
    client = NotebookClient(notebook, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(folder)}})
    client.execute()
    return notebook


def test_every_cell_runs_without_an_error(executed):
    for cell in code_cells(executed):
        assert cell.execution_count is not None
        errors = [output for output in cell.outputs if output.output_type == "error"]
        assert not errors, f"{cell.source[:60]!r} raised {errors[0].ename}: {errors[0].evalue}"


def test_both_environments_are_solved(executed):
    printed = "".join(output.get("text", "") for cell in code_cells(executed)
                      for output in cell.outputs)
    assert "No path found" not in printed and "LONGER" not in printed
    assert printed.count("your search closed") == 2
    assert "length 13.6569; the shortest path has length 13.6569" in printed
    assert "length 13.8083; the shortest path has length 13.8083" in printed


def test_a_longer_path_is_called_longer(tmp_path):
    # Greedy best-first takes a detour in the cluttered world: the notebook says so.
    import sys

    sys.path.insert(0, str(REPO / "tests"))
    from corpus.materialize import source_of

    folder = tmp_path / "assignment"
    shutil.copytree(ASSIGNMENT, folder, ignore=shutil.ignore_patterns("__pycache__", ".*"))
    (folder / "P1_astar.py").write_text(source_of("greedy"))
    notebook = nbformat.read(folder / NOTEBOOK, as_version=4)
    NotebookClient(notebook, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(folder)}}).execute()
    printed = "".join(output.get("text", "") for cell in code_cells(notebook)
                      for output in cell.outputs)
    assert "YOUR PATH IS LONGER THAN THE SHORTEST ONE" in printed


def test_the_targets_the_notebook_prints_are_the_kits():
    # The shortest lengths and Dijkstra's counts written into the notebook are
    # what the kit's own oracle and planner give on those very worlds.
    import re
    import sys

    from autograder.oracle import oracle_for
    from autograder.planners import search
    from autograder.world import RectWorld

    sys.path.insert(0, str(REPO / "solutions"))  # utils makes its world with P1_astar's grid
    try:
        from utils import generate_planning_problem

        occupancy, x_init, x_goal = generate_planning_problem(
            width=10, height=10, num_obs=25, min_size=0.5, max_size=3.0, seed=5)
    finally:
        sys.path.remove(str(REPO / "solutions"))
    source = "\n".join(cell.source for cell in code_cells(
        nbformat.read(ASSIGNMENT / NOTEBOOK, as_version=4)))
    written = [(float(length), int(closed)) for length, closed in re.findall(
        r"report\(astar, optimal_length=([\d.]+), dijkstra_closed=(\d+)\)", source)]
    worlds = [RectWorld("simple", 10, 10, (((6, 7), (8, 8)), ((2, 2), (4, 3)), ((2, 5), (4, 7)),
                                           ((6, 3), (8, 5))), (1, 9), (9, 1), 1.0),
              RectWorld("cluttered", 10, 10, tuple(tuple(map(tuple, o))
                                                   for o in occupancy.obstacles),
                        tuple(x_init), tuple(x_goal), 0.1)]
    kit = []
    for world in worlds:
        oracle = oracle_for(world)
        dijkstra = search(oracle, "dijkstra")
        kit.append((round(oracle.optimal_cost(), 4), len(dijkstra.expanded) - 1))
    assert written == kit


def test_the_plots_are_png_figures(executed):
    images = [base64.b64decode(output.data["image/png"])
              for cell in code_cells(executed) for output in cell.outputs
              if "image/png" in output.get("data", {})]
    assert len(images) >= 2, "expected a figure for each environment"
    for data in images:
        assert data.startswith(PNG_SIGNATURE)
        with Image.open(io.BytesIO(data)) as image:
            image.verify()
            assert image.format == "PNG" and min(image.size) > 100
