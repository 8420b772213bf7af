"""Shared by the pytest files of tests/python: where the build and its tools are, a small lattice.

Run by ctest (python_*) with PYTHONPATH=<build>/python and QRL_BINARY_DIR=<build>; by hand:
    PYTHONPATH=build/python QRL_BINARY_DIR=build /usr/bin/python3 -m pytest tests/python
"""
import json
import os
import subprocess

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY_DIR = os.environ.get("QRL_BINARY_DIR", os.path.join(REPO, "build"))


def tool_path(name):
    path = os.path.join(BINARY_DIR, name)
    if not os.access(path, os.X_OK):
        pytest.skip(f"{path} not built")
    return path


def run_json(tmp_path, tool, *args):
    """Runs a qrl tool with --json into tmp_path and returns the parsed JSON."""
    out = tmp_path / (tool + ".json")
    subprocess.run([tool_path(tool), *args, "--json", str(out), "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    return json.loads(out.read_text())


def relative_difference(a, b):
    """max|a - b| / max|b| over the finite entries of b (qrl::relative_difference)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    finite = np.isfinite(b)
    return np.max(np.abs(a[finite] - b[finite])) / np.max(np.abs(b[finite]))
