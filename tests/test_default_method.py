"""The method a run flies when it names none: DEFAULT_METHOD, or the paper's path_aware
under preset=paper (issue 29: the default may change, the paper stays the paper)."""

from __future__ import annotations

import json
import subprocess
import sys

import scoutplan as sp
from scoutplan.scout.policy import DEFAULT_METHOD, PAPER_METHOD, default_method

SMALL = "mars:1?size=64x48&resolution=2"


def test_default_method_rule():
    assert default_method() == DEFAULT_METHOD
    assert default_method({"v_max": 3}) == DEFAULT_METHOD
    assert default_method({"preset": "paper"}) == PAPER_METHOD == "path_aware"
    assert default_method({"preset": " Paper "}) == "path_aware"
    assert default_method({"preset": "default"}) == DEFAULT_METHOD


def test_scout_without_a_method_flies_the_default():
    scene = sp.load_scene(SMALL)
    res = sp.scout(scene, seed=1)
    named = sp.scout(scene, method=DEFAULT_METHOD, seed=1)
    assert res.method == DEFAULT_METHOD
    assert (res.tau_term, res.coverage) == (named.tau_term, named.coverage)
    paper = sp.scout(scene, seed=1, preset="paper")
    assert paper.method == "path_aware"
    assert paper.tau_term == sp.scout(scene, method="path_aware", seed=1, preset="paper").tau_term


def test_run_without_a_method_records_the_default(tmp_path):
    for extra, want in (([], DEFAULT_METHOD), (["--scout-option", "preset=paper"], "path_aware")):
        out = tmp_path / "r.json"
        subprocess.run([sys.executable, "-m", "scoutplan.cli", "run", "--scene", SMALL, "-q",
                        "--no-arrays", "--out", str(out), *extra], check=True)
        assert json.loads(out.read_text())["method"] == want
