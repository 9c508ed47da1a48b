"""The README's Python examples run as written (from the repository root, with the data
cache filled by the real download code from a local server), and its sweep config is
valid."""

from __future__ import annotations

import gzip
import json
import os
import re

import pytest
import yaml
from conftest import REPO
from reference import grid_line_integral

from scoutplan.maps import data
from scoutplan.runs.sweep import validate_config


def test_readme_python_blocks_run(shared_data, served, monkeypatch, tmp_path):
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("SCOUTPLAN_DATA_URL", served + "good/")
    data.fetch_maps(["map_112"])  # what `scoutplan data fetch map_112` does
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 3
    assert not any("../shared" in b for b in blocks)  # users have no ../shared
    monkeypatch.chdir(REPO)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102
    assert namespace["res"].status.name == "OPTIMAL"
    assert namespace["res"].follower_cost == namespace["res"].optimal_cost
    # Against an independent NumPy line integral (tests/reference.py), not path_cost.
    r, m = namespace["r"], namespace["m"]
    assert r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)
    box = REPO / "results/sweeps/box"  # packed (scoutplan pack): one JSON record a line
    with gzip.open(box / "runs.jsonl.gz", "rt", encoding="utf-8") as f:
        n_packed = sum(json.loads(line)["status"] != "FAILED" for line in f)
    assert len(namespace["runs"]) == n_packed + len(list((box / "runs").glob("*.json")))
    assert os.path.isfile(tmp_path / "cache" / "scouting-ipp-maps" / "map_112.png")


def test_readme_sweep_config_is_valid():
    text = (REPO / "README.md").read_text()
    (block,) = [b for b in re.findall(r"```yaml\n(.*?)```", text, flags=re.S)
                if "followers:" in b and "scenes:" in b]
    cfg = validate_config(yaml.safe_load(block), check_scenes=False)
    assert cfg.arrays is False and "prm_2s" in cfg.followers
