"""Long sweeps: a per-run wall-time bound (local processes and Dask), failed runs recorded
with their reason and retried or kept on resume, and run records that say which code
made them (version, commit), checked on resume together with the map files."""

from __future__ import annotations

import json
import shutil
import subprocess
from importlib.metadata import version
from pathlib import Path

import pytest
import yaml

from scoutplan.cli import main
from scoutplan.errors import ScoutplanError
from scoutplan.runs.sweep import load_runs, run_key, run_sweep, validate_config

TINY = "mars:2?size=64x48&resolution=2"
TIMEOUT = 8.0  # a tiny run takes well under a second; the hanging one never ends
MEASURED = ("status", "tau_first", "tau_opt", "tau_term", "coverage", "follower_cost",
            "optimal_cost")


def misbehaving_config(mark: Path, **extra) -> dict:
    return {"scenes": [TINY], "methods": ["path_aware"],
            "followers": {"astar": {"plugin": "grid_astar"},
                          "astar_cc": {"plugin": "grid_astar", "corner_cutting": True},
                          "hang": {"plugin": "misbehaving:HangingFollower", "mark": str(mark)},
                          "crash": {"plugin": "misbehaving:CrashingFollower"}},
            "seeds": [0], "run_timeout_s": TIMEOUT, **extra}


def record(out: Path, follower_id: str) -> dict:
    return json.loads((out / "runs" / f"{run_key(TINY, 'path_aware', follower_id, 0)}.json")
                      .read_text())


def check_failed_runs(out: Path, mark: Path, worker_sandbox: Path) -> None:
    hang, crash = record(out, "hang"), record(out, "crash")
    assert hang["status"] == crash["status"] == "FAILED"
    assert hang["failure"] == "timeout"
    # The hanging follower ignores SIGTERM: killed after the grace period.
    assert hang["error"] == f"stopped after the run time limit of {TIMEOUT:g} s (killed)"
    assert crash["failure"] == "crash"
    assert crash["error"].startswith("the worker process was killed by SIGSEGV")
    for r in (hang, crash):
        assert (r["scene"], r["method"], r["seed"], r["attempts"]) == (TINY, "path_aware", 0, 1)
        assert "coverage" not in r and "tau_first" not in r  # nothing was measured
    assert hang["follower"] == "misbehaving:HangingFollower"
    assert "Segmentation fault" in (out / "errors" / f"{run_key(TINY, 'path_aware', 'crash', 0)}"
                                    ".txt").read_text()
    # The hang made a temporary file before it hung: it went with its worker.
    assert mark.is_file() and not Path(mark.read_text()).exists()
    # (A local Dask cluster keeps its own scratch folder there.)
    assert [p for p in worker_sandbox.iterdir() if p.name != "dask-scratch-space"] == []
    assert not [p for p in (out / "runs").iterdir() if p.suffix != ".json"]


def test_a_hanging_and_a_crashing_follower_cost_only_their_runs(worker_sandbox, tmp_path):
    mark = tmp_path / "mark"
    out = tmp_path / "out"
    cfg = validate_config(misbehaving_config(mark))
    s = run_sweep(cfg, out, jobs=1)
    keys = {f: run_key(TINY, "path_aware", f, 0) for f in ("astar", "astar_cc", "hang", "crash")}
    assert (s.total, s.done) == (4, 2)
    assert sorted(s.failed) == sorted([keys["hang"], keys["crash"]])
    check_failed_runs(out, mark, worker_sandbox)
    # The others are complete, and the same as when run in this process without a bound.
    ref = run_sweep(validate_config({**misbehaving_config(mark), "run_timeout_s": None,
                                     "followers": {"astar": "grid_astar"}}),
                    tmp_path / "ref", jobs=1)
    assert ref.done == 1
    a, b = record(out, "astar"), record(tmp_path / "ref", "astar")
    assert a["status"] == "OPTIMAL" and all(a[k] == b[k] for k in MEASURED)
    assert record(out, "astar_cc")["status"] == "OPTIMAL"
    # Tables and figures read the complete runs; the failed ones are marked, not averaged.
    assert {r["follower_id"] for r in load_runs(out)} == {"astar", "astar_cc"}
    assert len(load_runs(out, include_failed=True)) == 4
    assert main(["plot", str(out)]) == 0
    summary = (out / "figures" / "summary.md").read_text()
    assert "FAILED 1" in summary and "2 runs failed" in summary

    # Resume, keeping failed runs: nothing runs, they stay failed (exit 1 from the CLI).
    kept = run_sweep(cfg, out, jobs=1, retry_failed=False)
    assert (kept.skipped, kept.done, sorted(kept.failed)) == (4, 0, sorted(s.failed))
    # Resume (the default): failed runs are retried; the crash crashes again.
    crash_only = {"crash": {"plugin": "misbehaving:CrashingFollower"}}
    only_crash = validate_config({**misbehaving_config(mark), "followers": crash_only})
    again = run_sweep(only_crash, out, jobs=1)
    assert (again.skipped, again.done, again.failed) == (0, 0, [keys["crash"]])
    assert record(out, "crash")["attempts"] == 2
    assert list(worker_sandbox.iterdir()) == []


def test_the_bound_holds_on_a_dask_cluster(worker_sandbox, tmp_path):
    pytest.importorskip("dask.distributed")
    mark = tmp_path / "mark"
    out = tmp_path / "out"
    s = run_sweep(validate_config(misbehaving_config(mark)), out, jobs=1, scheduler="local")
    assert s.done == 2 and len(s.failed) == 2
    check_failed_runs(out, mark, worker_sandbox)


def test_run_timeout_from_the_command_line(worker_sandbox, tmp_path, capsys):
    mark = tmp_path / "mark"
    cfg = misbehaving_config(mark, run_timeout_s=None)
    cfg["followers"] = {"astar": "grid_astar", "hang": cfg["followers"]["hang"]}
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(cfg))
    code = main(["sweep", str(path), "--out", str(tmp_path / "out"), "--jobs", "1",
                 "--run-timeout", f"{TIMEOUT:g}"])
    err = capsys.readouterr().err
    assert code == 1
    assert f"FAILED (timeout) stopped after the run time limit of {TIMEOUT:g} s" in err
    assert "1 run(s) failed" in err.splitlines()[-1]
    assert record(tmp_path / "out", "astar")["status"] == "OPTIMAL"


@pytest.mark.parametrize("value, fragment", [(0, "'run_timeout_s' must be"),
                                             (-1, "'run_timeout_s' must be"),
                                             ("ten", "'run_timeout_s' must be")])
def test_bad_run_timeout(value, fragment):
    with pytest.raises(ScoutplanError, match=fragment):
        validate_config({"scenes": [TINY], "methods": ["path_aware"],
                         "followers": {"a": "grid_astar"}, "seeds": [0],
                         "run_timeout_s": value})


# -- provenance -------------------------------------------------------------------------
def _git_head() -> str | None:
    repo = Path(__file__).resolve().parents[1]
    git = shutil.which("git")
    if git is None:
        return None
    p = subprocess.run([git, "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                       text=True)
    return p.stdout.strip() if p.returncode == 0 else None


def test_records_carry_version_and_commit(tmp_path, capsys):
    cfg = {"scenes": [TINY], "methods": ["path_aware"], "followers": {"a": "grid_astar"},
           "seeds": [0]}
    out = tmp_path / "out"
    run_sweep(validate_config(cfg), out, jobs=1)
    assert main(["run", "--scene", TINY, "--out", str(tmp_path / "r.json"), "-q"]) == 0
    head = _git_head()
    for rec in (record(out, "a"), json.loads((tmp_path / "r.json").read_text())):
        assert rec["scoutplan_version"] == version("scoutplan")
        if head is None:
            pytest.skip("not a git checkout")
        assert rec["git_commit"] == head and isinstance(rec["git_dirty"], bool)


def _fake_old_run(out: Path, **changes) -> None:
    p = out / "runs" / f"{run_key(TINY, 'path_aware', 'a', 0)}.json"
    rec = json.loads(p.read_text())
    rec.update(changes)
    p.write_text(json.dumps(rec))


def test_resume_warns_when_the_code_changed(tmp_path):
    cfg = validate_config({"scenes": [TINY], "methods": ["path_aware"],
                           "followers": {"a": "grid_astar"}, "seeds": [0, 1]})
    out = tmp_path / "out"
    run_sweep(validate_config({**cfg.to_dict(), "seeds": [0]}), out, jobs=1)
    _fake_old_run(out, scoutplan_version="0.0.1", git_commit="f" * 40)
    warnings: list[str] = []
    s = run_sweep(cfg, out, jobs=1, warn=warnings.append)
    assert s.done == 1  # resumed
    assert len(warnings) == 1 and "\n" not in warnings[0]
    assert "0.0.1 (commit ffffffff)" in warnings[0] and version("scoutplan") in warnings[0]
    warnings.clear()
    run_sweep(cfg, out, jobs=1, warn=warnings.append)  # nothing new to say twice? still true
    assert len(warnings) == 1


def _maps_copy(src: Path, dst: Path, name: str = "map_112") -> Path:
    (dst / "cfg").mkdir(parents=True)
    shutil.copy(src / f"{name}.png", dst / f"{name}.png")
    shutil.copy(src / "cfg" / f"{name}.yaml", dst / "cfg" / f"{name}.yaml")
    return dst


def test_resume_checks_the_maps_folder(tmp_path, maps_dir):
    a = _maps_copy(maps_dir, tmp_path / "a")
    b = _maps_copy(maps_dir, tmp_path / "b")
    cfg = {"scenes": ["paper:map_112"], "methods": ["path_aware"],
           "followers": {"a": "grid_astar"}, "seeds": [0], "budget": 1.0}
    out = tmp_path / "out"
    run_sweep(validate_config({**cfg, "maps_dir": str(a)}), out, jobs=1)
    # The same files in another folder: resumed, with a note.
    notes: list[str] = []
    s = run_sweep(validate_config({**cfg, "maps_dir": str(b)}), out, jobs=1, warn=notes.append)
    assert s.skipped == 1
    assert len(notes) == 1 and str(a) in notes[0] and str(b) in notes[0] and \
        "same" in notes[0]
    # Different contents under the same name: refused, naming the file.
    (b / "cfg" / "map_112.yaml").write_text((b / "cfg" / "map_112.yaml").read_text() + "\n#\n")
    with pytest.raises(ScoutplanError, match=r"another map_112\.yaml: its contents differ"):
        run_sweep(validate_config({**cfg, "maps_dir": str(b)}), out, jobs=1)
