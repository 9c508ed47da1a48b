"""The README's Python examples run as written (from the repository root)."""

from __future__ import annotations

import os
import re

import pytest
from conftest import REPO
from reference import grid_line_integral


def test_readme_python_blocks_run(shared_data, monkeypatch):
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 2
    monkeypatch.chdir(REPO)
    assert os.path.isdir("../shared/data")
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102
    assert namespace["res"].status.name == "OPTIMAL"
    assert namespace["res"].follower_cost == namespace["res"].optimal_cost
    # Against an independent NumPy line integral (tests/reference.py), not path_cost.
    r, m = namespace["r"], namespace["m"]
    assert r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)
