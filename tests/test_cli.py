"""The ``scoutplan`` command: the contract's exit codes, one-line errors, atomic output."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.scout.policy import DEFAULT_METHOD

TINY = "mars:2?size=64x48&resolution=2"
RUN_FIELDS = ("scene", "method", "follower", "seed", "status", "tau_first", "tau_opt",
              "tau_term", "coverage", "follower_cost", "optimal_cost", "sim_time_s",
              "wall_time_s")


def run_cli(capsys, *argv: str) -> tuple[int, str, list[str]]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, [line for line in err.splitlines() if line.strip()]


def test_list_followers(capsys):
    code, out, err = run_cli(capsys, "list", "followers")
    assert code == 0 and not err
    assert {"grid_astar", "ompl_rrtstar", "ompl_prmstar"} <= set(out.split())


def test_list_methods(capsys):
    code, out, _ = run_cli(capsys, "list", "methods")
    assert code == 0
    assert set(out.split()) >= {"path_aware", "exploration", "goal_aware", "cost_aware",
                                "frontier_cost", "proof_aware", "oracle"}
    oracle = [line for line in out.splitlines() if line.startswith("oracle")]
    assert oracle and "clairvoyant reference" in oracle[0]


def test_list_scenes(capsys, maps_dir: Path):
    code, out, _ = run_cli(capsys, "list", "scenes", "--maps-dir", str(maps_dir))
    assert code == 0
    for kind in ("paper:NAME", "mars:SEED", "box:open|closed", "file:PATH", "ros:PATH",
                 "dem:PATH", "default", "paper:map_112"):
        assert kind in out


@pytest.mark.parametrize("argv, fragment", [
    (["--method", "pth_aware"], "did you mean 'path_aware'"),
    (["--follower", "grid_astr"], "unknown follower 'grid_astr'; did you mean 'grid_astar'"),
    (["--seed", "one"], "seed must be an integer"),
    (["--seed", "-3"], "seed must be an integer"),
    (["--scene", "mars:1?gradiant=high"], "did you mean 'gradient'"),
    (["--scene", "paper:map_112", "--maps-dir", "/no/such/maps"], "/no/such/maps"),
    (["--follower-option", "no_such_option=1"], "no_such_option"),
    (["--scout-option", "v_mx=3"], "did you mean 'v_max'"),
    (["--budget", "0"], "budget"),
])
def test_bad_input_exits_2_with_one_line_and_no_file(capsys, tmp_path, monkeypatch, argv,
                                                      fragment):
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    out = tmp_path / "res" / "run.json"
    code, _, err = run_cli(capsys, "run", "--scene", TINY, *argv, "--out", str(out))
    assert code == 2
    assert len(err) == 1, err
    assert fragment in err[0]
    assert "Traceback" not in err[0]
    assert not out.exists()
    assert not out.parent.exists() or not any(out.parent.iterdir())


def test_missing_maps_dir_names_the_remedy(capsys, tmp_path, monkeypatch):
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    out = tmp_path / "run.json"
    code, _, err = run_cli(capsys, "run", "--scene", "paper:map_112", "--out", str(out))
    assert code == 2 and len(err) == 1
    assert "--maps-dir" in err[0] and "SCOUTPLAN_MAPS" in err[0]
    assert not out.exists()


def test_run_writes_the_contract_json_and_a_plot(capsys, tmp_path):
    out, png = tmp_path / "a" / "run.json", tmp_path / "a" / "run.png"
    code, stdout, err = run_cli(capsys, "run", "--scene", TINY, "--seed", "1", "--out",
                                str(out), "--plot", str(png))
    assert code == 0, err
    d = json.loads(out.read_text())
    for key in RUN_FIELDS:
        assert key in d
    assert (d["scene"], d["method"], d["follower"], d["seed"]) == (TINY, DEFAULT_METHOD,
                                                                   "grid_astar", 1)
    assert d["status"] == "OPTIMAL"
    assert 0 <= d["tau_first"] <= d["tau_opt"] <= d["tau_term"] == d["sim_time_s"]
    assert d["follower_cost"] == pytest.approx(d["optimal_cost"])
    assert 0 < d["coverage"] <= 1
    assert "OPTIMAL" in stdout
    assert png.stat().st_size > 1000
    assert sorted(p.name for p in out.parent.iterdir()) == ["run.json", "run.png"]


def test_run_infeasible_gives_nulls(capsys, tmp_path):
    out = tmp_path / "box.json"
    code, _, err = run_cli(capsys, "run", "--scene", "box:closed?size=64x48&resolution=5",
                           "--out", str(out), "--quiet", "--no-arrays")
    assert code == 0, err
    assert not err  # --quiet
    d = json.loads(out.read_text())
    assert d["status"] == "INFEASIBLE"
    assert d["tau_first"] is None
    assert d["follower_cost"] == "inf" and d["optimal_cost"] == "inf"
    assert "frames" not in d


def test_run_with_budget_and_follower_option(capsys, tmp_path):
    out = tmp_path / "b.json"
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--budget", "10", "--out",
                           str(out), "--follower-option", "corner_cutting=true", "-q")
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["status"] == "BUDGET_EXHAUSTED"
    assert d["tau_term"] is None and d["sim_time_s"] == pytest.approx(10.0)


def test_plot_a_run_json(capsys, tmp_path):
    out = tmp_path / "r.json"
    assert main(["run", "--scene", TINY, "--out", str(out), "-q"]) == 0
    capsys.readouterr()
    code, stdout, err = run_cli(capsys, "plot", str(out), "--out", str(tmp_path / "figs"))
    assert code == 0, err
    png = tmp_path / "figs" / "r.png"
    assert png.is_file() and str(png) in stdout


def test_plot_missing_source(capsys, tmp_path):
    code, _, err = run_cli(capsys, "plot", str(tmp_path / "nothing"))
    assert code == 2 and len(err) == 1 and "nothing" in err[0]


def test_installed_command_exits_2_without_traceback(tmp_path):
    # Through a real process, as a user runs it.
    out = tmp_path / "x.json"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    p = subprocess.run([sys.executable, "-m", "scoutplan.cli", "run", "--follower",
                        "grid_astr", "--out", str(out)], capture_output=True, text=True,
                       env=env, timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip().count("\n") == 0 and "did you mean 'grid_astar'" in p.stderr
    assert not out.exists()
    p = subprocess.run([sys.executable, "-m", "scoutplan.cli"], capture_output=True,
                       text=True, env=env, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0


def test_paper_closed_box_run_and_replot(capsys, tmp_path, maps_dir: Path, monkeypatch):
    # The authors' closed box: infeasibility is proven after exploring a small part.
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    out = tmp_path / "116.json"
    code, _, err = run_cli(capsys, "run", "--scene", "paper:map_116", "--maps-dir",
                           str(maps_dir), "--out", str(out), "-q")
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["status"] == "INFEASIBLE" and d["tau_first"] is None
    assert d["coverage"] < 0.5
    # The run remembers its maps folder, so it can be redrawn without --maps-dir.
    code, _, err = run_cli(capsys, "plot", str(out))
    assert code == 0, err
    assert out.with_suffix(".png").is_file()


@pytest.mark.parametrize("exc", [ValueError("boom: a numpy-style failure"),
                                 RuntimeError("boom"), ZeroDivisionError("boom")])
def test_an_internal_error_exits_1_says_it_is_a_bug_and_leaves_no_file(
        capsys, tmp_path, monkeypatch, exc):
    # Only our typed input errors are bad input: a plain ValueError from deep inside
    # (an OMPL worker error, a numpy error) is a bug and must not pose as exit 2.
    import scoutplan.core.episode

    def broken(*_a, **_k):
        raise exc

    monkeypatch.setattr(scoutplan.core.episode, "scout", broken)
    monkeypatch.delenv("SCOUTPLAN_DEBUG", raising=False)
    out = tmp_path / "run.json"
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", str(out), "-q")
    assert code == 1
    assert len(err) == 1, err
    assert err[0].startswith("internal error") and "bug" in err[0]
    assert type(exc).__name__ in err[0] and "boom" in err[0]
    assert "SCOUTPLAN_DEBUG=1" in err[0]
    assert not out.exists() and not list(tmp_path.iterdir())
    # With the debug variable the traceback comes first, the one-line report last.
    monkeypatch.setenv("SCOUTPLAN_DEBUG", "1")
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", str(out), "-q")
    assert code == 1 and "Traceback" in "\n".join(err) and err[-1].startswith("internal")
    assert not out.exists()


def test_an_ompl_worker_error_is_internal_not_bad_input():
    from scoutplan.planners.ompl_guard import OMPLWorkerError

    assert not issubclass(OMPLWorkerError, sp.ScoutplanError)


def test_an_unwritable_out_is_bad_input(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    out = blocker / "run.json"  # a file stands where the folder should be
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", str(out), "-q")
    assert code == 2 and len(err) == 1 and "cannot write" in err[0]
    assert blocker.read_text() == "x"


def test_run_records_what_ran(capsys, tmp_path):
    """Issue 30: `run` kept no follower options, so two different runs looked alike."""
    out = tmp_path / "o.json"
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", str(out),
                           "--follower-option", "corner_cutting=true",
                           "--scout-option", "v_max=3", "-q")
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["follower_options"] == {"corner_cutting": True}
    assert d["follower_settings"] == {"corner_cutting": True, "incremental": False,
                                      "resume": True, "background": True}
    assert d["scout_options"] == {"v_max": 3}
    assert d["non_default_options"] == {"follower": {"corner_cutting": True},
                                        "scout": {"v_max": 3}}
    assert d["config"]["motion"]["v_max"] == 3
    assert d["reproducible"] is True and not any("not reproducible" in x for x in err)
    plain = tmp_path / "p.json"
    assert main(["run", "--scene", TINY, "--out", str(plain), "-q"]) == 0
    p = json.loads(plain.read_text())
    assert p["follower_options"] == {} and p["non_default_options"] == {
        "follower": {}, "scout": {}}


def test_the_plot_title_names_the_options_that_differ():
    from scoutplan.pictures.plotting import _non_defaults

    assert _non_defaults({"non_default_options": {"follower": {"corner_cutting": True},
                                                  "scout": {"v_max": 3, "a_max": 1}}}) == (
        "follower corner_cutting=True · scout a_max=1, v_max=3")
    assert _non_defaults({"non_default_options": {"follower": {}, "scout": {}}}) == ""
    assert _non_defaults({}) == ""  # records written before issue 30


def test_run_warns_in_one_line_when_not_reproducible(capsys, tmp_path):
    out = tmp_path / "w.json"
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--follower", "rrtstar",
                           "--follower-option", "time_limit=0.02", "--budget", "5",
                           "--out", str(out))
    assert code == 0, err
    warning = [line for line in err if "not reproducible" in line]
    assert len(warning) == 1 and "rrtstar" in warning[0]
    assert json.loads(out.read_text())["reproducible"] is False
