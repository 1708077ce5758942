"""The notebook tour (examples/notebooks/tour.ipynb) runs from top to bottom in a fresh
kernel, and shows what it says: its figures, its sweep table and the viewer."""

import pathlib

import nbformat
import pytest
from nbclient import NotebookClient

TOUR = pathlib.Path(__file__).resolve().parents[2] / "examples" / "notebooks" / "tour.ipynb"


def test_the_tour_runs_and_shows_its_figures_and_the_viewer(tmp_path):
    nb = nbformat.read(TOUR, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    errors = [o for o in outputs if o.output_type == "error"]
    assert not errors, errors
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3, f"{len(images)} figures"
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any("<table" in h for h in html), "the sweep's table"
    # The viewer: its page inline, in an iframe of its own (scripts escaped in srcdoc).
    assert any(h.startswith("<iframe srcdoc=") and "&lt;script" in h for h in html), "the viewer"
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "EI = 2.37e+03: largest ripple" in text and "contact" in text, text
