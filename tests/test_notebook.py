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
    assert "No path found" not in printed
    assert printed.count("states expanded") == 2
    assert "length 13.6569" in printed, "the simple environment's optimum is 8 + 4*sqrt(2)"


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
