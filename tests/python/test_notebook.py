"""examples/python_quickstart.ipynb runs headless (nbclient, the ipykernel "python3" kernel) and
produces its plots: the notebook cannot rot silently."""
import os

import nbformat
from nbclient import NotebookClient

from conftest import SOURCE


def test_quickstart_notebook_runs(tmp_path):
    nb = nbformat.read(SOURCE / "examples" / "python_quickstart.ipynb", as_version=4)
    os.environ.pop("MPLBACKEND", None)  # the kernel shows figures inline (PNG outputs)
    # the kernel starts in tmp_path: it finds granshear where this process found it
    import granshear
    pkg_parent = os.path.dirname(os.path.dirname(os.path.abspath(granshear.__file__)))
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [pkg_parent] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if "image/png" in o.get("data", {})]
    assert len(images) == 2
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
