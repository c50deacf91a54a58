"""docs/example.ipynb runs top to bottom, and its objects display themselves."""

from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent


def test_example_notebook_runs_and_displays():
    nb = nbformat.read(ROOT / "docs" / "example.ipynb", as_version=4)
    NotebookClient(
        nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(ROOT / "docs")}}
    ).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any("must" in h and "<table>" in h for h in html)  # the run's table
    assert any("every other merge is fine" in h for h in html)  # one cover
