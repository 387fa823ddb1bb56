#!/usr/bin/env python3
"""Execute a notebook from top to bottom and fail if any cell raises (CI runs
examples/quickstart.ipynb this way; README.md, "From Python").

Usage: scripts/run-notebook.py NOTEBOOK [--timeout SECONDS]

Needs nbclient, nbformat and ipykernel in the running Python, with uwllf installed. The
executed copy is not written back: the repository keeps the notebook without outputs.
"""
import argparse
import sys

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebook")
    parser.add_argument("--timeout", type=int, default=600, help="seconds a cell may take")
    args = parser.parse_args()
    notebook = nbformat.read(args.notebook, as_version=4)
    client = NotebookClient(notebook, timeout=args.timeout, kernel_name="python3")
    try:
        client.execute()
    except CellExecutionError as e:
        print(f"{args.notebook}: a cell failed:\n{e}", file=sys.stderr)
        return 1
    cells = sum(1 for c in notebook.cells if c.cell_type == "code")
    print(f"{args.notebook}: {cells} code cells ran without error")
    return 0


if __name__ == "__main__":
    sys.exit(main())
