"""experiments/paper_tables.py on hand-made run records: the statistics (plain and pooled
std), the per-scene tables and the held-out bars, checked against numbers worked out by
hand."""

from __future__ import annotations

import pytest
from experiment_scripts import load_script

pt = load_script("paper_tables")


def run(scene, method, seed, tau_opt, tau_term, coverage, preset="default"):
    return {"scene": scene, "method": method, "method_plugin": method, "seed": seed,
            "follower": "grid_astar", "config": {"preset": preset}, "tau_first": 10.0,
            "tau_opt": tau_opt, "tau_term": tau_term, "optimal_cost": 5.0,
            "coverage": coverage, "history": []}


def test_plain_and_pooled_std():
    # scene a: 10, 20 (mean 15); scene b: 40, 60 (mean 50). All four: mean 32.5,
    # plain std sqrt(((22.5)^2 + (12.5)^2 + (7.5)^2 + (27.5)^2) / 4) = 18.875...,
    # pooled: deviations from own scene mean -5, 5, -10, 10 -> rms sqrt(62.5) = 7.9057.
    rs = [run("a", "path_aware", 0, 10, 1, 0.5), run("a", "path_aware", 1, 20, 1, 0.5),
          run("b", "path_aware", 0, 40, 1, 0.5), run("b", "path_aware", 1, 60, 1, 0.5)]
    mean, plain, pooled, reached, n = pt.stats(rs, "tau_opt")
    assert (mean, reached, n) == (32.5, 4, 4)
    assert plain == pytest.approx((22.5**2 + 12.5**2 + 7.5**2 + 27.5**2) ** 0.5 / 2)
    assert pooled == pytest.approx(62.5**0.5)


def test_heldout_bars_compare_the_same_runs():
    rs = [run("s1", "path_aware", 0, 60, 100, 0.5), run("s1", "goal_aware", 0, 100, 200, 1.0),
          run("s2", "path_aware", 0, 90, 300, 0.7), run("s2", "goal_aware", 0, 100, 200, 1.0),
          run("s3", "path_aware", 0, 10, 10, 0.9)]  # no baseline run: left out of the bars
    text = pt.cmd_heldout(rs)
    row = next(line for line in text.splitlines() if line.startswith("| goal_aware"))
    # tau*: pa 75 vs ga 100 -> 25 % below; tau_inf: pa 200 vs ga 200 -> 0 %; s2 is later
    assert row == "| goal_aware | 2 | 75 / 100 | 25 % | 200 / 200 | 0 % | s2 |"
    assert "3 runs on 3 layouts, mean coverage at termination 0.700" in text


def test_scene_table_rows():
    rs = [run("a", "path_aware", 0, 10, 30, 0.5), run("a", "path_aware", 1, 20, 50, 0.7),
          run("a", "goal_aware", 0, 40, 60, 1.0)]
    text = pt.cmd_scenes(rs)
    assert "| a | 40 ± 10 | 60 ± 0 |" in text  # tau_inf: pa (30, 50), ga 60
    assert "| a | 60 ± 10 | 100 ± 0 |" in text  # coverage in %
