"""Execute a notebook headless (nbclient) and fail on the first cell that raises: how CI
runs examples/python/quickstart.ipynb.

    python examples/python/run_notebook.py examples/python/quickstart.ipynb
"""

import sys
import time

import nbformat
from nbclient import NotebookClient

for path in sys.argv[1:]:
    nb = nbformat.read(path, as_version=4)
    t = time.perf_counter()
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": "."}}).execute()
    html = sum("text/html" in o.get("data", {}) for c in nb.cells for o in c.get("outputs", []))
    print(f"{path}: {len(nb.cells)} cells ran in {time.perf_counter() - t:.1f} s ({html} HTML outputs)")
