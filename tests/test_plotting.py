"""Figures from saved results: layout on fake runs, and an end-to-end episode picture."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from scoutplan.core.episode import scout
from scoutplan.maps.grid import GridMap
from scoutplan.pictures.plotting import explored_mask, plot_episode, plot_results, summary_table
from scoutplan.scenes import Scene, load_scene

TINY = "mars:2?size=64x48&resolution=2"


def fake_scene() -> Scene:
    cost = np.full((20, 40), 30.0)
    cost[:, 20:] = 120.0
    trav = np.ones((20, 40), dtype=bool)
    trav[5:15, 18:22] = False
    return Scene("fake", GridMap(cost, trav, resolution=1.0), (0.5, 0.5), (39.5, 19.5))


def fake_run(method: str, seed: int, *, tau1: float | None, tau_opt: float | None,
             tau_end: float | None, cov: float, scene: str = "fake") -> dict:
    """A run record shaped like EpisodeResult.to_dict()."""
    t_end = tau_end if tau_end is not None else 100.0
    ts = np.linspace(0.0, t_end, 11)
    hist = []
    for t in ts:
        ub = None if tau1 is None or t < tau1 else (1.0 if tau_opt is not None and t >= tau_opt
                                                    else 1.5)
        hist.append({"t": float(t), "coverage": cov * t / t_end,
                     "ub": None if ub is None else 100.0 * ub, "lb": 90.0, "mode": "c_max"})
    return {
        "scene": scene, "method": method, "follower": "grid_astar", "follower_id": "astar",
        "seed": seed, "status": "OPTIMAL" if tau_end is not None else "BUDGET_EXHAUSTED",
        "tau_first": tau1, "tau_opt": tau_opt, "tau_term": tau_end, "coverage": cov,
        "follower_cost": 100.0 if tau1 is not None else "inf", "optimal_cost": 100.0,
        "sim_time_s": t_end, "wall_time_s": 0.1, "history": hist,
        "config": {"footprint_m": 10.0},
        "frames": [[0.0, 5.0, 5.0], [1.0, 15.0, 5.0]],
        "scout_path": [[0.0, 0.5, 0.5], [1.0, 15.0, 5.0]],
        "optimistic_path": [[0.5, 0.5], [20.0, 19.5], [39.5, 19.5]],
        "follower_path": [[0.5, 0.5], [39.5, 19.5]],
    }


def test_explored_mask_follows_the_footprint():
    scene = fake_scene()
    mask = explored_mask(fake_run("path_aware", 0, tau1=1, tau_opt=2, tau_end=3, cov=0.5),
                         scene.grid)
    # Frames at (5, 5) and (15, 5) with a 10 m square: cell centres in x in [0, 20],
    # y in [0, 10] -> columns 0..19, rows 0..9.
    expected = np.zeros((20, 40), dtype=bool)
    expected[0:10, 0:20] = True
    np.testing.assert_array_equal(mask, expected)
    assert not explored_mask({"frames": []}, scene.grid).any()


def test_plot_episode_from_a_fake_result(tmp_path):
    out = plot_episode(fake_run("path_aware", 0, tau1=10, tau_opt=20, tau_end=30, cov=0.4),
                       fake_scene(), tmp_path / "sub" / "ep.png")
    assert out == tmp_path / "sub" / "ep.png"
    with Image.open(out) as im:
        assert im.size[0] > 300 and im.size[1] > 150
    assert [p.name for p in out.parent.iterdir()] == ["ep.png"]  # no temp file left


def test_summary_table_is_mean_std_with_reached_counts():
    runs = [fake_run("path_aware", 0, tau1=10, tau_opt=20, tau_end=30, cov=0.5),
            fake_run("path_aware", 1, tau1=30, tau_opt=40, tau_end=50, cov=0.7),
            fake_run("exploration", 0, tau1=50, tau_opt=None, tau_end=None, cov=1.0),
            fake_run("exploration", 1, tau1=None, tau_opt=None, tau_end=None, cov=0.9)]
    md = summary_table(runs, "fake")
    lines = md.strip().splitlines()
    assert lines[0] == "### fake"
    assert lines[2] == "| metric | path_aware | exploration |"
    assert "| τ1 [s] | 20 ± 10 | 50 ± 0 (1/2) |" in lines
    assert "| τ* [s] | 30 ± 10 | N/A |" in lines
    assert "| τ∞ [s] | 40 ± 10 | N/A |" in lines
    assert "| coverage [%] | 60 ± 10 | 95 ± 5 |" in lines


def test_plot_results_writes_the_figures(tmp_path):
    runs = [fake_run(m, s, tau1=10 + s, tau_opt=20 + s, tau_end=30 + s, cov=0.5, scene=sc)
            for m in ("path_aware", "goal_aware") for s in range(3) for sc in ("a", "b")]
    written = plot_results(runs, tmp_path / "figs")
    assert {p.name for p in written} == {"cost_ratio.png", "coverage.png", "taus.png",
                                         "summary.md"}
    md = (tmp_path / "figs" / "summary.md").read_text()
    assert "### All scenes" in md and "### a" in md and "### b" in md
    for p in written:
        assert p.stat().st_size > 0
    with pytest.raises(ValueError, match="no runs"):
        plot_results([], tmp_path / "x")
    with pytest.raises(ValueError, match="no run results"):
        plot_results(tmp_path / "figs")


def test_episode_picture_from_a_real_saved_run(tmp_path):
    scene = load_scene(TINY)
    res = scout(scene, method="path_aware", follower="grid_astar", seed=0)
    path = tmp_path / "run.json"
    path.write_text(json.dumps(res.to_dict()))
    record = json.loads(path.read_text())
    mask = explored_mask(record, scene.grid)
    assert math.isclose(mask.mean(), record["coverage"], rel_tol=1e-12)  # the sensor rule
    png = plot_episode(record, load_scene(record["scene"]), tmp_path / "run.png")
    with Image.open(png) as im:
        assert im.format == "PNG"


@pytest.mark.parametrize("n_methods", [2, 5])  # 2: results/sweeps/box's taus.png
def test_the_tau_panels_labels_do_not_run_into_each_other(tmp_path, monkeypatch, n_methods):
    """Issue 31: taus.png's y labels and rotated tick labels ran into the next panel.
    Every text of a panel (title, y label, tick labels) must stay clear of every other
    panel's axes and texts, measured on the drawn figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from scoutplan.pictures import plotting

    methods = ["cost_aware_paper", "exploration_paper", "frontier_cost_paper",
               "goal_aware_paper", "path_aware_paper"][-n_methods:]
    scenes = ["mars:1?gradient=medium&obstacles=0.23", "mars:2?gradient=medium&obstacles=0.23",
              "paper:map_102", "paper:map_112", "paper:map_122"]
    rng = np.random.default_rng(0)
    runs = [{"scene": sc, "method": m, "follower": "grid_astar", "seed": s, "status": "OPTIMAL",
             "tau_first": float(rng.uniform(50, 900)), "tau_opt": 950.0, "tau_term": 1000.0,
             "optimal_cost": 1.0, "follower_cost": 1.0}
            for sc in scenes for m in methods for s in range(3)]
    drawn = []
    monkeypatch.setattr(plotting, "_save", lambda fig, path, dpi=120: drawn.append(fig))
    plotting._plot_taus(runs, tmp_path)
    fig = drawn[0]
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert len(panels) == 6  # five scenes and "all scenes"

    # What a panel draws (title, y label, the tick labels shown) against the frame of
    # every other panel and against what that panel draws.
    for a in panels:
        drawn_a = a.get_tightbbox(r)
        for b in panels:
            if a is not b:
                assert not drawn_a.overlaps(b.get_window_extent(r)), (a.get_title(),
                                                                      b.get_title())
                assert not drawn_a.overlaps(b.get_tightbbox(r)), (a.get_title(),
                                                                  b.get_title())
