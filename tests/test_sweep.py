"""Sweeps: config validation, one file per finished run, resume, crash safety."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from scoutplan.cli import main
from scoutplan.errors import SceneError
from scoutplan.runs.sweep import (
    _Lock,
    load_config,
    load_runs,
    run_key,
    run_sweep,
    validate_config,
    write_json_atomic,
)

TINY = "mars:2?size=64x48&resolution=2"
CONFIG = {
    "scenes": [TINY, "box:open?size=64x48&resolution=5"],
    "methods": ["path_aware", "goal_aware"],
    "followers": {"astar": {"plugin": "grid_astar"},
                  "astar_cc": {"plugin": "grid_astar", "corner_cutting": True}},
    "seeds": [0, 1],
}


def write_config(path: Path, cfg: dict) -> Path:
    path.write_text(yaml.safe_dump(cfg))
    return path


def run_files(out: Path) -> dict[str, int]:
    """Run file names -> modification time (ns)."""
    return {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}


# -- validation ---------------------------------------------------------------------------
@pytest.mark.parametrize("change, fragment", [
    ({"seed": [0]}, "unknown key 'seed'; did you mean 'seeds'?"),
    ({"methods": ["path_awre"]}, "did you mean 'path_aware'"),
    ({"methods": []}, "'methods' must be a non-empty list"),
    ({"followers": {"a": {"plugin": "grid_astr"}}}, "followers.a.plugin.*did you mean"),
    ({"followers": {"a": {"plugn": "grid_astar"}}}, "followers.a must be a mapping with"),
    ({"followers": {"a": {"plugin": "grid_astar", "bogus": 1}}}, "followers.a: .*bogus"),
    ({"followers": {"a__b": {"plugin": "grid_astar"}}}, "instance id 'a__b'"),
    ({"seeds": [0, "1"]}, r"seeds\[1\] must be an integer"),
    ({"seeds": [0, 0]}, "twice"),
    ({"budget": -5}, "'budget' must be"),
    ({"scout_options": {"v_mx": 3}}, "scout_options: .*did you mean 'v_max'"),
    ({"maps_dir": "/no/such/folder"}, "maps_dir '/no/such/folder' is not a folder"),
    ({"scenes": ["mars:1", "mars_1"]}, "same file name"),
])
def test_bad_configs_name_the_key(change, fragment):
    with pytest.raises(ValueError, match=fragment) as e:
        validate_config({**CONFIG, **change}, where="cfg.yaml")
    assert str(e.value).startswith("cfg.yaml: ")
    assert "\n" not in str(e.value)


def test_missing_key_and_bad_scene():
    cfg = dict(CONFIG)
    del cfg["seeds"]
    with pytest.raises(ValueError, match="missing key 'seeds'"):
        validate_config(cfg)
    with pytest.raises(SceneError, match=r"scenes\[1\]: mars:1\?gradiant"):
        validate_config({**CONFIG, "scenes": [TINY, "mars:1?gradiant=high"]})


def test_load_config_resolves_maps_dir_beside_the_config(tmp_path, maps_dir, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "configs").mkdir()
    rel = os.path.relpath(maps_dir, tmp_path / "configs")
    p = write_config(tmp_path / "configs" / "c.yaml",
                     {**CONFIG, "scenes": ["paper:map_112"], "maps_dir": rel})
    cfg = load_config(p)
    assert Path(cfg.maps_dir) == maps_dir.resolve()


def test_load_config_errors(tmp_path):
    with pytest.raises(ValueError, match="no such config file"):
        load_config(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenes: [unclosed\n")
    with pytest.raises(ValueError, match="not a readable YAML"):
        load_config(bad)
    bad.write_text("- just\n- a list\n")
    with pytest.raises(ValueError, match="must be a YAML mapping"):
        load_config(bad)


def test_run_key_sanitises():
    assert run_key("paper:map_112", "path_aware", "rrt_5s", 3) == \
        "paper_map_112__path_aware__rrt_5s__3"
    long = run_key("file:/" + "x" * 200 + ".npz", "m", "f", 0)
    assert len(long) < 120 and long == run_key("file:/" + "x" * 200 + ".npz", "m", "f", 0)


def test_write_json_atomic(tmp_path):
    p = write_json_atomic(tmp_path / "d" / "x.json", {"a": float("inf"), "b": [1.5, None]})
    assert json.loads(p.read_text()) == {"a": "inf", "b": [1.5, None]}
    assert [q.name for q in p.parent.iterdir()] == ["x.json"]
    with pytest.raises(TypeError):
        write_json_atomic(p, {"a": object()})
    assert json.loads(p.read_text())["a"] == "inf"  # the old file is untouched
    assert [q.name for q in p.parent.iterdir()] == ["x.json"]  # and no temp file is left


def test_a_half_written_result_never_matches_runs_glob(tmp_path):
    """A writer killed before the rename leaves a temporary file: it must not look like a
    finished run (``runs/*.json``)."""
    from scoutplan.runs.results_io import atomic_output

    with atomic_output(tmp_path / "r.json") as tmp:
        assert not Path(tmp).match("*.json")
    assert [q.name for q in tmp_path.iterdir()] == ["r.json"]


def test_written_files_get_the_mode_open_would_give(tmp_path):
    """mkstemp's temporary file is private (0600); the result must not be."""
    old = os.umask(0o022)
    try:
        p = write_json_atomic(tmp_path / "r.json", {"a": 1})
    finally:
        os.umask(old)
    assert p.stat().st_mode & 0o777 == 0o644


# -- running and resuming -----------------------------------------------------------------
def test_sweep_runs_every_combination_and_resumes(tmp_path):
    cfg = validate_config(CONFIG)
    out = tmp_path / "out"
    lines: list[str] = []
    s = run_sweep(cfg, out, jobs=1, progress=lines.append)
    assert (s.total, s.skipped, s.done, s.failed) == (16, 0, 16, [])
    files = run_files(out)
    assert len(files) == 16
    assert any("[16/16]" in line and "ETA" in line for line in lines)
    rec = json.loads((out / "runs" / f"{run_key(TINY, 'goal_aware', 'astar_cc', 1)}.json")
                     .read_text())
    assert (rec["scene"], rec["method"], rec["follower"], rec["follower_id"], rec["seed"]) \
        == (TINY, "goal_aware", "grid_astar", "astar_cc", 1)
    assert rec["follower_options"] == {"corner_cutting": True}
    assert json.loads((out / "config.json").read_text())["followers"]["astar_cc"] == \
        {"plugin": "grid_astar", "corner_cutting": True}

    # Nothing to do the second time.
    again = run_sweep(cfg, out, jobs=1)
    assert (again.skipped, again.done) == (16, 0)
    assert run_files(out) == files

    # Delete one run: only that one is recomputed.
    victim = sorted(files)[5]
    (out / "runs" / victim).unlink()
    third = run_sweep(cfg, out, jobs=1)
    assert (third.skipped, third.done) == (15, 1)
    now = run_files(out)
    assert set(now) == set(files)
    changed = {k for k in files if now[k] != files[k]}
    assert changed == {victim}


def test_sweep_recovers_from_a_crash_left_behind(tmp_path):
    cfg = validate_config({**CONFIG, "scenes": [TINY], "followers": {"astar": "grid_astar"}})
    out = tmp_path / "out"
    run_sweep(cfg, out, jobs=1)
    files = sorted(run_files(out))
    assert len(files) == 4
    # What a crash could leave: a temp file of a run in flight. A torn run file cannot
    # come from the sweep itself (atomic rename), but must not count as finished either.
    (out / "runs" / files[0]).unlink()
    (out / "runs" / f".{files[0]}.abc123.tmp").write_text('{"scene": "mars')
    (out / "runs" / files[1]).write_text('{"scene": "mars')
    s = run_sweep(cfg, out, jobs=1)
    assert (s.skipped, s.done) == (2, 2)
    assert sorted(p.name for p in (out / "runs").iterdir()) == files
    assert len(load_runs(out)) == 4


def test_killed_sweep_loses_no_finished_run(tmp_path):
    # Slow-ish runs (exploration covers the whole scene) so the kill lands mid-sweep.
    cfg = {**CONFIG, "scenes": ["box:open?size=64x48&resolution=5"], "methods": ["exploration"],
           "followers": {"astar": {"plugin": "grid_astar"}}, "seeds": [0, 1, 2, 3]}
    path = write_config(tmp_path / "c.yaml", cfg)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "scoutplan.cli", "sweep", str(path), "--out", str(out),
           "--jobs", "1", "-q"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not run_files(out) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
    before = run_files(out)
    assert before  # at least one run finished before the kill
    for name in before:  # every file present is complete
        assert json.loads((out / "runs" / name).read_text())["status"]
    s = run_sweep(load_config(path), out, jobs=1)
    assert s.skipped == len(before) and s.skipped + s.done == 4
    after = run_files(out)
    assert len(after) == 4
    assert all(after[k] == before[k] for k in before)  # finished runs were not redone
    assert not [p for p in (out / "runs").iterdir() if p.suffix != ".json"]


def test_sweep_with_worker_processes(tmp_path):
    cfg = validate_config({**CONFIG, "scenes": [TINY], "methods": ["path_aware"],
                           "followers": {"astar": "grid_astar"}, "seeds": [0, 1, 2]})
    s = run_sweep(cfg, tmp_path / "out", jobs=2)
    assert (s.done, s.failed) == (3, [])
    # Same seeds, same results, whichever process ran them.
    serial = run_sweep(cfg, tmp_path / "serial", jobs=1)
    assert serial.done == 3
    for name in run_files(tmp_path / "out"):
        a = json.loads((tmp_path / "out" / "runs" / name).read_text())
        b = json.loads((tmp_path / "serial" / "runs" / name).read_text())
        for k in ("status", "tau_first", "tau_opt", "tau_term", "coverage", "follower_cost"):
            assert a[k] == b[k]


def test_sweep_refuses_a_folder_of_another_config(tmp_path):
    out = tmp_path / "out"
    small = {**CONFIG, "scenes": [TINY], "methods": ["path_aware"], "seeds": [0],
             "followers": {"astar": "grid_astar"}}
    run_sweep(validate_config(small), out, jobs=1)
    changed = {**small, "followers": {"astar": {"plugin": "grid_astar",
                                                "corner_cutting": True}}}
    with pytest.raises(ValueError, match="holds follower 'astar'"):
        run_sweep(validate_config(changed), out, jobs=1)
    with pytest.raises(ValueError, match="budget"):
        run_sweep(validate_config({**small, "budget": 5}), out, jobs=1)
    # More seeds for the same settings is fine: only the new ones run.
    more = run_sweep(validate_config({**small, "seeds": [0, 1]}), out, jobs=1)
    assert (more.skipped, more.done) == (1, 1)


def test_two_sweeps_cannot_share_a_folder(tmp_path):
    pytest.importorskip("fcntl")
    out = tmp_path / "out"
    out.mkdir()
    cfg = validate_config({**CONFIG, "scenes": [TINY], "seeds": [0]})
    with _Lock(out), pytest.raises(ValueError, match="another sweep is running"):
        run_sweep(cfg, out, jobs=1)


def test_scheduler_without_dask(tmp_path, monkeypatch):
    # Dask is a test dependency: hide it to see what a user without it is told.
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import -> ImportError
    cfg = validate_config({**CONFIG, "scenes": [TINY], "seeds": [0]})
    with pytest.raises(ValueError, match="dask.distributed"):
        run_sweep(cfg, tmp_path / "out", scheduler="tcp://127.0.0.1:8786")


def test_sweep_command(tmp_path, capsys):
    path = write_config(tmp_path / "c.yaml", {**CONFIG, "scenes": [TINY], "seeds": [0],
                                              "methods": ["path_aware"]})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--jobs", "1"]) == 0
    err = capsys.readouterr().err
    assert "[2/2]" in err and "sweep complete" in err
    assert len(run_files(out)) == 2
    # A bad config: exit 2 and one line.
    bad = write_config(tmp_path / "bad.yaml", {**CONFIG, "seed": [0]})
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o2")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did you mean 'seeds'" in err[0]
    assert not (tmp_path / "o2").exists()
    # Figures from the folder.
    assert main(["plot", str(out)]) == 0
    assert {"cost_ratio.png", "coverage.png", "taus.png", "summary.md"} <= \
        {p.name for p in (out / "figures").iterdir()}


def test_sweep_on_a_local_dask_cluster(tmp_path):
    # Not skipped when Dask is missing: it is in the test extra, and CI must run it.
    import dask.distributed  # noqa: F401

    cfg = validate_config({**CONFIG, "scenes": [TINY], "methods": ["path_aware"],
                           "followers": {"astar": "grid_astar"}, "seeds": [0, 1]})
    s = run_sweep(cfg, tmp_path / "out", jobs=1, scheduler="local")
    assert (s.done, s.failed) == (2, [])
    assert len(run_files(tmp_path / "out")) == 2
