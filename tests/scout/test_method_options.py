"""A built-in method's own options (anytime's routes, proof_aware's band...) reach its
gain from Python, the command line and sweeps; bad ones are one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.runs.sweep import load_runs, run_sweep, validate_config
from scoutplan.scout.anytime import Anytime
from scoutplan.scout.policy import GainPolicy, split_options

SCENE = "mars:3?size=200x150&placement=random"


def _same_episode(a: sp.EpisodeResult, b: sp.EpisodeResult) -> bool:
    return ((a.status, a.tau_first, a.tau_opt, a.tau_term) == (b.status, b.tau_first,
                                                              b.tau_opt, b.tau_term)
            and np.array_equal(a.scout_path, b.scout_path))


def test_anytime_options_by_name_fly_the_gain_built_with_them():
    scene = sp.load_scene(SCENE)
    opts = {"first_route": "corridor", "then_route": "band", "then_penalty": 4.0}
    by_name = sp.scout(scene, "anytime", seed=0, **opts)
    by_instance = sp.scout(scene, GainPolicy(Anytime(**opts), "anytime"), seed=0)
    default = sp.scout(scene, "anytime", seed=0)
    assert _same_episode(by_name, by_instance)
    assert not _same_episode(by_name, default)  # the options did something
    assert by_name.scout_options == opts  # the record names them


def test_split_options():
    assert split_options("anytime", {"then_route": "band", "v_max": 5}) == (
        {"then_route": "band"}, {"v_max": 5})
    # horizon and far_weight are scout options: they stay scout options.
    assert split_options("anytime", {"horizon": 80.0}) == ({}, {"horizon": 80.0})
    assert split_options("path_aware", {"horizon": 3.0}) == ({}, {"horizon": 3.0})
    assert split_options("proof_aware", {"band": 1.2}) == ({"band": 1.2}, {})


@pytest.mark.parametrize("method, options, fragment", [
    ("anytime", {"then_route": "bogus"}, "then_route must be one of direct, tree"),
    ("anytime", {"then_rout": "band"}, "unknown option 'then_rout' for method 'anytime'; "
                                       "did you mean 'then_route'?"),
    ("proof_aware", {"bnd": 1.1}, "did you mean 'band'?"),
    ("anytime", {"v_mx": 3}, "unknown scout option 'v_mx'; did you mean 'v_max'?"),
    ("path_aware", {"then_route": "band"}, "unknown scout option 'then_route'"),
])
def test_bad_method_options(method, options, fragment):
    with pytest.raises(sp.ScoutplanError) as e:
        sp.scout(sp.load_scene(SCENE), method, **options)
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_cli_takes_method_options_as_scout_options(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["run", "--scene", SCENE, "--out", str(out), "-q", "--no-arrays",
                 "--scout-option", "then_route=band"]) == 0
    d = json.loads(out.read_text())
    assert d["method"] == "anytime" and d["scout_options"] == {"then_route": "band"}
    code = main(["run", "--scene", SCENE, "--out", str(tmp_path / "s.json"), "-q",
                 "--scout-option", "then_rout=band"])
    err = capsys.readouterr().err
    assert code == 2 and "did you mean 'then_route'" in err and err.count("\n") == 1


def test_sweep_method_instances_with_own_options(tmp_path):
    base = {"scenes": [SCENE], "followers": {"astar": {"plugin": "grid_astar"}},
            "seeds": [0]}
    with pytest.raises(ValueError, match="methods.axis: then_route must be one of"):
        validate_config({**base, "methods": {"axis": {"plugin": "anytime",
                                                      "then_route": "bogus"}}},
                        check_scenes=False)
    with pytest.raises(ValueError, match="methods.axis: unknown option 'then_rout' for "
                                         "method 'anytime'; did you mean 'then_route'"):
        validate_config({**base, "methods": {"axis": {"plugin": "anytime",
                                                      "then_rout": "band"}}},
                        check_scenes=False)
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({**base, "methods": {
        "axis": {"plugin": "anytime", "then_route": "band"}}}))
    run_sweep(cfg, tmp_path / "out")
    (run,) = load_runs(tmp_path / "out")
    alone = sp.scout(sp.load_scene(SCENE), "anytime", seed=0, then_route="band")
    assert (run["tau_first"], run["tau_opt"], run["tau_term"]) == (
        alone.tau_first, alone.tau_opt, alone.tau_term)
