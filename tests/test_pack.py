"""Packed sweep folders (``scoutplan pack``): the same records, resumable, byte-stable."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest

from scoutplan.cli import main
from scoutplan.errors import ResultFileError
from scoutplan.runs.results_io import PACKED, is_failed, load_runs, pack_runs, run_records
from scoutplan.runs.sweep import _Lock, pack_folder, run_key, run_sweep, validate_config

TINY = "mars:2?size=64x48&resolution=2"
CONFIG = {"scenes": [TINY], "methods": ["path_aware", "goal_aware"],
          "followers": {"astar": {"plugin": "grid_astar"}}, "seeds": [0, 1]}


def loose(out: Path) -> list[str]:
    return sorted(p.name for p in (out / "runs").glob("*.json"))


@pytest.fixture
def swept(tmp_path: Path) -> Path:
    out = tmp_path / "out"
    s = run_sweep(validate_config(CONFIG), out, jobs=1)
    assert s.done == 4
    return out


def test_pack_keeps_every_record_and_removes_the_run_files(swept):
    # The reference is the files themselves, read with json before packing.
    files = {p.stem: json.loads(p.read_text()) for p in (swept / "runs").glob("*.json")}
    assert len(files) == 4
    n, before, after = pack_runs(swept)
    assert n == 4 and loose(swept) == []
    assert before == sum(len(json.dumps(v, indent=1)) + 1 for v in files.values())
    assert 0 < after == (swept / PACKED).stat().st_size < before
    with gzip.open(swept / PACKED, "rt", encoding="utf-8") as f:
        lines = [json.loads(line) for line in f]
    assert [d["run_key"] for d in lines] == sorted(files)  # one line per run, key order
    assert {d["run_key"]: d for d in lines} == files
    assert load_runs(swept) == [files[k] for k in sorted(files)]
    assert {k for k, d in run_records(swept).items() if not is_failed(d)} == set(files)


def test_packing_twice_gives_the_same_bytes(swept):
    pack_runs(swept)
    first = (swept / PACKED).read_bytes()
    assert pack_runs(swept)[0] == 4
    assert (swept / PACKED).read_bytes() == first


def test_a_packed_folder_resumes_and_a_loose_file_wins(swept):
    pack_runs(swept)
    again = run_sweep(validate_config(CONFIG), swept, jobs=1)
    assert (again.skipped, again.done) == (4, 0) and loose(swept) == []
    more = run_sweep(validate_config({**CONFIG, "seeds": [0, 1, 2]}), swept, jobs=1)
    assert (more.skipped, more.done) == (4, 2) and len(loose(swept)) == 2
    assert len(load_runs(swept)) == 6
    # A loose file of a packed run (a retried run) is the record that counts.
    key = run_key(TINY, "path_aware", "astar", 0)
    rec = run_records(swept)[key]
    (swept / "runs" / f"{key}.json").write_text(json.dumps({**rec, "tau_term": 1.5}))
    assert run_records(swept)[key]["tau_term"] == 1.5
    assert pack_runs(swept)[0] == 6 and loose(swept) == []
    assert run_records(swept)[key]["tau_term"] == 1.5


def test_a_failed_run_in_a_pack_is_retried(swept):
    key = run_key(TINY, "goal_aware", "astar", 1)
    path = swept / "runs" / f"{key}.json"
    path.write_text(json.dumps({"scene": TINY, "method": "goal_aware", "seed": 1,
                                "follower_id": "astar", "run_key": key,
                                "status": "FAILED", "failure": "crash", "error": "x"}))
    pack_runs(swept)
    assert len(load_runs(swept)) == 3 and len(load_runs(swept, include_failed=True)) == 4
    s = run_sweep(validate_config(CONFIG), swept, jobs=1)
    assert (s.skipped, s.done) == (3, 1)
    assert run_records(swept)[key]["status"] != "FAILED"


def test_a_damaged_pack_is_an_error_not_an_empty_folder(swept):
    pack_runs(swept)
    data = (swept / PACKED).read_bytes()
    (swept / PACKED).write_bytes(data[: len(data) // 2])
    with pytest.raises(ResultFileError, match="cannot read the packed runs"):
        load_runs(swept)
    (swept / PACKED).write_bytes(gzip.compress(b'{"scene": "x"}\n'))
    with pytest.raises(ResultFileError, match="line 1 is not a run record"):
        run_records(swept)


def test_pack_command(swept, tmp_path, capsys):
    assert main(["pack", str(swept)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"4 runs -> {swept / PACKED} (") and "MB ->" in out
    assert main(["plot", str(swept)]) == 0  # a packed folder plots
    assert (swept / "figures" / "summary.md").is_file()
    # Bad input: one line, exit 2, nothing written.
    empty = tmp_path / "empty"
    empty.mkdir()
    for folder, message in ((tmp_path / "none", "is not a sweep folder"),
                            (empty, "holds no run results to pack")):
        capsys.readouterr()
        assert main(["pack", str(folder)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0]
    assert not (empty / PACKED).exists()


def test_pack_refuses_a_folder_a_sweep_is_running_on(swept):
    pytest.importorskip("fcntl")
    with _Lock(swept), pytest.raises(ValueError, match="another sweep is running"):
        pack_folder(swept)
    assert len(loose(swept)) == 4
