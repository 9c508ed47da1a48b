"""The README's Python example runs as written (built-in scenes: nothing to download), its
links lead to files, and the sweep configs of the docs are valid."""

from __future__ import annotations

import json
import re

import pytest
import yaml
from conftest import REPO
from reference import grid_line_integral

from scoutplan.runs.sweep import validate_config
from tests.test_episode import reference_optimum


def test_readme_python_blocks_run(monkeypatch, tmp_path):
    """The README's taste of the API runs as written, on built-in scenes (no download),
    writing into a fresh working folder; its figures against independent references."""
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 1
    assert not any("../shared" in b or "paper:" in b for b in blocks)  # nothing to fetch
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102
    res, scene, r = namespace["res"], namespace["scene"], namespace["r"]
    assert res.status.name == "OPTIMAL" and res.follower_cost == res.optimal_cost
    assert res.follower_cost == pytest.approx(reference_optimum(scene.grid, scene.start,
                                                                scene.goal), rel=1e-9)
    # Against an independent NumPy line integral (tests/reference.py), not path_cost.
    assert r.cost == pytest.approx(grid_line_integral(scene.grid, r.path), rel=1e-12)
    assert json.loads((tmp_path / "out" / "mars3.json").read_text())["seed"] == 0
    assert (tmp_path / "out" / "mars3.png").is_file()
    assert len(namespace["runs"]) == 4  # 2 methods x 2 seeds, one follower
    assert {x["status"] for x in namespace["runs"]} <= {"OPTIMAL", "INFEASIBLE"}


def test_the_sweep_configs_of_the_docs_are_valid():
    text = (REPO / "docs" / "howto" / "sweep.md").read_text()
    blocks = [b for b in re.findall(r"```yaml\n(.*?)```", text, flags=re.S)
              if "followers:" in b and "scenes:" in b]
    assert blocks
    for block in blocks:
        cfg = validate_config(yaml.safe_load(block), check_scenes=False)
        assert cfg.arrays is False and cfg.followers


def test_the_readme_is_short_and_links_into_the_docs():
    """Issue 31: at most about 150 lines (200 at the outside), and every link into the
    repository leads to a file that exists."""
    text = (REPO / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    links = re.findall(r"\]\(((?:docs|results|examples)/[^)#]*)", text)
    assert len(links) >= 8
    for link in links:
        assert (REPO / link).exists(), link
