"""Presets, method instances in sweeps, and the authors' measures (tau* at 1 %/5 %, free
space reachable from the start)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml
from skimage.segmentation import flood

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.core.episode import RUN_METADATA, make_config, reachable_cells
from scoutplan.errors import PlanningError
from scoutplan.runs.sweep import load_runs, run_sweep, validate_config
from scoutplan.scout.presets import PRESETS, layer_options, list_presets

TINY = "mars:2?size=64x48&resolution=2"


def _episode(res: sp.EpisodeResult) -> dict:
    d = res.to_dict()
    for k in ("wall_time_s", "timings", "config", "method", "method_plugin", *RUN_METADATA):
        d.pop(k)
    return d


# -- presets -----------------------------------------------------------------------------
def test_paper_preset_is_the_paper_planner():
    cfg = make_config(preset="paper")
    assert (cfg.tree.route, cfg.tree.reveal_penalty, cfg.gain.horizon) == ("tree", 0.0, math.inf)
    assert cfg.preset == "paper"
    # Everything the preset does not name stays at the defaults.
    default = make_config()
    assert cfg.motion == default.motion and cfg.camera == default.camera
    assert cfg.tree.extension_range == default.tree.extension_range


def test_default_preset_is_the_defaults():
    assert make_config(preset="default") == sp.ScoutConfig() == make_config()
    assert make_config().tree.route == "direct" and make_config().gain.horizon == 40.0


def test_explicit_options_override_a_preset():
    cfg = make_config(preset="paper", reveal_penalty=1.5, horizon=20.0)
    assert (cfg.tree.route, cfg.tree.reveal_penalty, cfg.gain.horizon) == ("tree", 1.5, 20.0)
    assert make_config(route="tree", preset="default").tree.route == "tree"  # order-free


def test_presets_set_the_same_keys():
    keys = {frozenset(v) for v in PRESETS.values()}
    assert len(keys) == 1


def test_layers_more_specific_wins():
    sweep = {"reveal_penalty": 0.5, "v_max": 8}
    out = layer_options([sweep, {"preset": "paper"}])
    # The method's preset replaces the sweep's reveal penalty; v_max is not a preset key.
    assert out["reveal_penalty"] == 0.0 and out["v_max"] == 8 and out["preset"] == "paper"
    out = layer_options([{"preset": "paper"}, {"preset": "default", "horizon": 10.0}])
    cfg = make_config(**out)
    assert (cfg.tree.route, cfg.tree.reveal_penalty, cfg.gain.horizon) == ("direct", 2.0, 10.0)
    cfg = make_config(**layer_options([{"preset": "paper"}, {"reveal_penalty": 3.0}]))
    assert (cfg.tree.route, cfg.tree.reveal_penalty) == ("tree", 3.0)


@pytest.mark.parametrize("options, fragment", [
    ({"preset": "papr"}, "unknown preset 'papr'; did you mean 'paper'? (choices: default, "
     "paper)"),
    ({"horizn": 3}, "unknown scout option 'horizn'; did you mean 'horizon'? (choices: "),
    ({"horizon": -1}, "horizon must be > 0"),
])
def test_bad_preset_or_option(options, fragment):
    with pytest.raises(PlanningError) as e:
        make_config(**options)
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)


def test_paper_preset_runs_eq7_on_the_tree_route():
    """preset=paper with path_aware is the same episode as the eq. 7 gain with the tree
    route and no reveal penalty, and differs from the defaults."""
    scene = sp.load_scene(TINY)
    paper = sp.scout(scene, "path_aware", seed=3, preset="paper")
    eq7 = sp.scout(scene, "path_aware_eq7", seed=3, route="tree", reveal_penalty=0.0)
    ours = sp.scout(scene, "path_aware", seed=3)
    assert _episode(paper) == _episode(eq7)
    assert _episode(paper) != _episode(ours)
    assert paper.config["preset"] == "paper" and ours.config["preset"] == "default"


@pytest.mark.parametrize("argv, fragment", [
    (["--scout-option", "preset=papr"], "unknown preset 'papr'"),
    (["--scout-option", "horizn=2"], "unknown scout option 'horizn'"),
])
def test_cli_bad_preset_exits_2_with_one_line(tmp_path, capsys, argv, fragment):
    out = tmp_path / "r.json"
    code = main(["run", "--scene", TINY, "--out", str(out), "-q", *argv])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and "choices: " in err
    assert err.count("\n") == 1 and not out.exists()


def test_cli_preset_and_inf(tmp_path):
    out = tmp_path / "r.json"
    assert main(["run", "--scene", TINY, "--out", str(out), "-q", "--no-arrays",
                 "--scout-option", "preset=paper", "--scout-option", "horizon=inf"]) == 0
    d = json.loads(out.read_text())
    assert d["config"]["preset"] == "paper" and d["config"]["tree"]["route"] == "tree"
    assert d["config"]["gain"]["horizon"] == "inf" and d["method_plugin"] == "path_aware"


def test_list_presets():
    assert list_presets() == ["default", "paper"]


# -- sweeps with method instances --------------------------------------------------------
BASE = {"scenes": [TINY], "followers": {"astar": {"plugin": "grid_astar"}}, "seeds": [0]}


@pytest.mark.parametrize("methods, fragment", [
    ({"pa": {"plugin": "path_aware", "preset": "papr"}},
     "methods.pa: unknown preset 'papr'; did you mean 'paper'? (choices: default, paper)"),
    ({"pa": {"plugin": "path_aware", "horizn": 3}},
     "methods.pa: unknown scout option 'horizn'; did you mean 'horizon'? (choices: "),
    ({"pa": {"plugin": "path_awre"}}, "methods.pa.plugin: unknown method 'path_awre'"),
    ({"pa_paper": {"preset": "paper"}}, "methods: unknown method 'pa_paper'"),
    ({"a__b": {"plugin": "path_aware"}}, "'a__b' is not a plain name"),
    ({"pa": [1]}, "methods.pa must be a mapping"),
])
def test_bad_method_instances(methods, fragment):
    with pytest.raises(ValueError) as e:
        validate_config({**BASE, "methods": methods}, check_scenes=False)
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_sweep_command_bad_method_option_exits_2(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({**BASE, "methods": {"pa": {"plugin": "path_aware",
                                                             "presett": "paper"}}}))
    code = main(["sweep", str(cfg), "--out", str(tmp_path / "out"), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and "'presett'" in err and "did you mean 'preset'" in err
    assert err.count("\n") == 1 and not (tmp_path / "out").exists()


def test_list_and_mapping_forms_agree():
    a = validate_config({**BASE, "methods": ["path_aware", "goal_aware"]}, check_scenes=False)
    b = validate_config({**BASE, "methods": {"path_aware": {}, "goal_aware": None}},
                        check_scenes=False)
    assert a.methods == b.methods == {"path_aware": {"plugin": "path_aware"},
                                      "goal_aware": {"plugin": "goal_aware"}}


def test_sweep_holds_both_presets(tmp_path):
    cfg = validate_config({
        **BASE, "seeds": [1],
        "methods": {"path_aware": {}, "pa_paper": {"plugin": "path_aware", "preset": "paper"},
                    "ga_paper": {"plugin": "goal_aware", "preset": "paper"}},
        "scout_options": {"reveal_penalty": 1.0}, "arrays": False})
    summary = run_sweep(cfg, tmp_path)
    assert summary.ok and summary.done == 3
    runs = {r["method"]: r for r in load_runs(tmp_path)}
    assert sorted(runs) == ["ga_paper", "pa_paper", "path_aware"]
    assert {k: r["method_plugin"] for k, r in runs.items()} == {
        "ga_paper": "goal_aware", "pa_paper": "path_aware", "path_aware": "path_aware"}
    assert (tmp_path / "runs" / "mars_2_size=64x48_resolution=2__pa_paper__astar__1.json"
            ).is_file()
    # The sweep's reveal penalty holds where no preset of the method replaces it.
    assert runs["path_aware"]["config"]["tree"]["reveal_penalty"] == 1.0
    assert runs["pa_paper"]["config"]["tree"]["reveal_penalty"] == 0.0
    assert runs["pa_paper"]["config"]["gain"]["horizon"] == "inf"
    # The same episode as a direct call with the same options.
    scene = sp.load_scene(TINY)
    direct = sp.scout(scene, "path_aware", seed=1, preset="paper").to_dict(arrays=False)
    assert runs["pa_paper"]["tau_term"] == direct["tau_term"]
    assert runs["pa_paper"]["history"] == json.loads(json.dumps(direct["history"]))
    # Changing an instance's options under the same id is refused.
    cfg2 = validate_config({**BASE, "seeds": [1], "scout_options": {"reveal_penalty": 1.0},
                            "arrays": False,
                            "methods": {"pa_paper": {"plugin": "path_aware"}}})
    with pytest.raises(ValueError, match="holds method 'pa_paper'"):
        run_sweep(cfg2, tmp_path)


# -- the authors' measures ---------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
def test_reachable_cells_is_a_flood_fill(seed):
    rng = np.random.default_rng(seed)
    trav = rng.random((40, 50)) > 0.45
    trav[3, 4] = True
    grid = sp.GridMap(np.ones((40, 50)), trav, resolution=0.5)
    got = reachable_cells(grid, grid.cell_center(3, 4))
    ref = flood(trav.astype(np.uint8), (3, 4), connectivity=1) & trav  # scikit-image
    assert np.array_equal(got, ref)


def test_closed_box_reachable_coverage_counts_the_inside():
    """In the closed box the free space reachable from the start is the box's inside:
    the reachable coverage is the explored part of it, taken from the flown frames."""
    from scoutplan.pictures.plotting import explored_mask

    scene = sp.load_scene("box:closed?size=128x96&resolution=2.5")
    res = sp.scout(scene, seed=0)
    assert res.status is sp.EpisodeStatus.INFEASIBLE
    reach = reachable_cells(scene.grid, scene.start)
    assert reach.sum() < 0.25 * scene.grid.traversable.sum()  # the inside only
    explored = explored_mask(res.to_dict(), scene.grid)
    assert res.reachable_coverage == pytest.approx((explored & reach).sum() / reach.sum())
    assert res.reachable_coverage > res.free_coverage


def test_tau_within_tolerance_matches_the_history():
    scene = sp.load_scene("mars:3?size=96x72&resolution=2&gradient=high")
    for seed in range(3):
        res = sp.scout(scene, seed=seed, preset="paper")
        for key, tol in (("tau_opt_1pct", 0.01), ("tau_opt_5pct", 0.05)):
            first = next(h["t"] for h in res.history
                         if h["ub"] is not None and h["ub"] <= res.optimal_cost * (1 + tol))
            assert getattr(res, key) == first


# -- a method's own scout defaults ------------------------------------------------------
def test_proof_aware_flies_its_own_defaults_below_the_callers_options():
    from scoutplan.scout.gains import method_scout_options

    assert method_scout_options("proof_aware", {}) == {"route": "band", "reveal_penalty": 8.0}
    assert method_scout_options("proof_aware", {"route": "direct", "v_max": 8}) == {
        "route": "direct", "reveal_penalty": 8.0, "v_max": 8}
    # Another preset is a whole planner: the method's defaults do not leak into it.
    assert method_scout_options("proof_aware", {"preset": "paper"}) == {"preset": "paper"}
    assert method_scout_options("path_aware", {"horizon": 20.0}) == {"horizon": 20.0}
    # The clairvoyant reference flies a greedy tour on legs (its own defaults).
    assert method_scout_options("oracle", {}) == {"route": "legs", "reveal_penalty": 8.0}
    with pytest.raises(sp.UnknownNameError, match="proof_awar"):
        method_scout_options("proof_awar", {})


def test_the_episode_records_the_route_it_flew():
    scene = sp.load_scene(TINY)
    own = sp.scout(scene, "proof_aware", seed=0).config["tree"]
    assert (own["route"], own["reveal_penalty"]) == ("band", 8.0)
    given = sp.scout(scene, "proof_aware", seed=0, route="direct").config["tree"]
    assert (given["route"], given["reveal_penalty"]) == ("direct", 8.0)
    paper = sp.scout(scene, "proof_aware", seed=0, preset="paper").config["tree"]
    assert (paper["route"], paper["reveal_penalty"]) == ("tree", 0.0)
    # A whole configuration is flown as given.
    cfg = sp.scout(scene, "proof_aware", seed=0, config=make_config()).config["tree"]
    assert (cfg["route"], cfg["reveal_penalty"]) == ("direct", 2.0)


def test_a_gain_without_a_band_flies_legs_on_the_band_route():
    scene = sp.load_scene(TINY)
    band = sp.scout(scene, "path_aware", seed=3, route="band")
    legs = sp.scout(scene, "path_aware", seed=3, route="legs")
    np.testing.assert_array_equal(band.scout_path, legs.scout_path)
    assert (band.tau_term, band.coverage) == (legs.tau_term, legs.coverage)
