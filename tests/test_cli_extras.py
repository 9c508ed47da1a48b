"""``scoutplan data fetch``, ``animate``, ``export``, ``plot RESULT.json`` and the option
listings: the contract's exit codes, one-line errors, no partial files."""

from __future__ import annotations

import csv
import gzip
import json
import shutil
from pathlib import Path

import pytest
from PIL import Image

from scoutplan.cli import main
from scoutplan.maps import data

TINY = "mars:2?size=64x48&resolution=2"
REPO = Path(__file__).resolve().parents[1]


def run_cli(capsys, *argv: str) -> tuple[int, str, list[str]]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, [line for line in err.splitlines() if line.strip()]


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


# -- data fetch -------------------------------------------------------------------------
def test_fetch_then_paper_scene_without_maps_dir(capsys, served, monkeypatch, tmp_path):
    monkeypatch.setenv("SCOUTPLAN_DATA_URL", served + "good/")
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    code, out, err = run_cli(capsys, "run", "--scene", "paper:map_112", "--out",
                             str(tmp_path / "r.json"))
    assert code == 2 and len(err) == 1 and "scoutplan data fetch map_112" in err[0]
    code, out, err = run_cli(capsys, "data", "fetch", "map_112")
    assert code == 0, err
    assert "3 file(s) verified" in out and "(3 downloaded" in out
    assert any("map_112.png: downloaded" in line for line in err)  # progress, on stderr
    assert _files(data.maps_cache_dir()) == ["cfg/map_112.yaml", "cfg/map_112_bounds.yaml",
                                             "map_112.png"]
    assert ((data.maps_cache_dir() / "map_112.png").stat().st_mode & 0o044) == 0o044
    code, out, err = run_cli(capsys, "run", "--scene", "paper:map_112", "--budget", "3",
                             "--quiet", "--out", str(tmp_path / "r.json"))
    assert code == 0, err
    record = json.loads((tmp_path / "r.json").read_text())
    assert record["scene"] == "paper:map_112" and record["status"] == "BUDGET_EXHAUSTED"
    code, out, _ = run_cli(capsys, "list", "scenes")
    assert "paper:map_112" in out.split()


def test_fetch_to_a_folder(capsys, served, monkeypatch, tmp_path, maps_dir):
    monkeypatch.setenv("SCOUTPLAN_DATA_URL", served + "good/")
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "cache"))
    dest = tmp_path / "m"
    code, out, err = run_cli(capsys, "data", "fetch", "map_116", "--dir", str(dest), "-q")
    assert code == 0 and not err
    assert f"3 file(s) verified in {dest} (3 downloaded" in out
    # The three files of map_116 are in the folder, laid out like the authors' and byte for
    # byte the served originals; nothing went to the cache.
    want = ["cfg/map_116.yaml", "cfg/map_116_bounds.yaml", "map_116.png"]
    assert _files(dest) == want
    for name in want:
        assert (dest / name).read_bytes() == (maps_dir / name).read_bytes(), name
    assert not (tmp_path / "cache").exists()
    code, out, err = run_cli(capsys, "list", "scenes", "--maps-dir", str(dest))
    assert code == 0 and not err
    assert "paper:map_116" in out.split()


def test_tampered_file_exits_2_and_leaves_nothing(capsys, served, monkeypatch, tmp_path):
    monkeypatch.setenv("SCOUTPLAN_DATA_URL", served + "tampered/")
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "cache"))
    code, out, err = run_cli(capsys, "data", "fetch", "map_112.png")
    assert code == 2 and out == ""
    registry = data.registry()["map_112.png"]
    assert len(err) == 1 and "map_112.png (sha256 mismatch: got " in err[0]
    assert f"registry {registry[:12]}" in err[0]
    assert list(tmp_path.iterdir()) == []
    code, out, err = run_cli(capsys, "data", "fetch", "map_112")  # the YAMLs are fine
    assert code == 2 and err[-1].startswith("error: 1 of 3 file(s) not fetched")
    assert _files(data.maps_cache_dir()) == ["cfg/map_112.yaml", "cfg/map_112_bounds.yaml"]


def test_fetch_bad_name(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "cache"))
    code, _, err = run_cli(capsys, "data", "fetch", "mapp_112")
    assert code == 2 and len(err) == 1 and "did you mean 'map_112'" in err[0]
    assert list(tmp_path.iterdir()) == []


# -- animate and plot -------------------------------------------------------------------
@pytest.fixture(scope="module")
def result(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("anim") / "run.json"
    assert main(["run", "--scene", TINY, "--quiet", "--out", str(out)]) == 0
    return out


def test_animate(capsys, result: Path, tmp_path: Path):
    gif = tmp_path / "ep.gif"
    code, out, err = run_cli(capsys, "animate", str(result), "--out", str(gif), "--dpi", "30",
                             "--max-frames", "10")
    assert code == 0, err
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 2
    assert f"-> {gif}" in out and "frames" in out


def test_plot_json_draws_the_bounds_too(capsys, result: Path, tmp_path: Path):
    code, out, err = run_cli(capsys, "plot", str(result), "--out", str(tmp_path))
    assert code == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.png", "run_bounds.png"]


@pytest.mark.parametrize("case, fragment", [
    ("not_json", "not a readable JSON result"),
    ("not_a_result", "not a scoutplan run result"),
    ("no_arrays", "written without arrays"),
    ("unknown_ext", "unknown animation format '.avi'"),
    ("unwritable", "is not a folder"),
    ("missing", "no such result file"),
])
def test_animate_bad_input(capsys, result: Path, tmp_path: Path, case, fragment):
    src, out = result, tmp_path / "out" / "x.gif"
    (tmp_path / "out").mkdir()
    if case == "not_json":
        src = tmp_path / "bad.json"
        src.write_text("{not json")
    elif case == "not_a_result":
        src = tmp_path / "bad.json"
        src.write_text('{"a": 1}')
    elif case == "no_arrays":
        src = tmp_path / "thin.json"
        rec = json.loads(result.read_text())
        for k in ("frames", "scout_path", "path_snapshots", "follower_path", "optimistic_path"):
            rec.pop(k)
        rec["arrays"] = False
        src.write_text(json.dumps(rec))
    elif case == "unknown_ext":
        out = tmp_path / "out" / "x.avi"
    elif case == "unwritable":
        (tmp_path / "out" / "file").write_text("x")
        out = tmp_path / "out" / "file" / "x.gif"
    elif case == "missing":
        src = tmp_path / "nothing.json"
    code, stdout, err = run_cli(capsys, "animate", str(src), "--out", str(out), "--dpi", "20",
                                "--stride", "1000", "-q")
    assert code == 2 and stdout == ""
    assert len(err) == 1 and fragment in err[0], err
    left = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert left == (["file"] if case == "unwritable" else [])


# -- export -----------------------------------------------------------------------------
def test_export(capsys, tmp_path: Path):
    folder = tmp_path / "box"
    folder.mkdir()
    shutil.copy(REPO / "results" / "sweeps" / "box" / "runs.jsonl.gz", folder)  # packed
    code, out, err = run_cli(capsys, "export", str(folder), "--out", str(tmp_path / "t.csv"))
    assert code == 0, err
    with open(tmp_path / "t.csv", encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    with gzip.open(folder / "runs.jsonl.gz", "rt", encoding="utf-8") as f:
        assert len(rows) == sum(1 for _ in f) == 80
    assert out.startswith(f"{len(rows)} runs x ")
    for argv, fragment in ([str(folder), "--out", str(tmp_path / "t.xlsx")], "unknown table"), \
            ([str(tmp_path / "none"), "--out", str(tmp_path / "u.csv")], "no such result"):
        code, _, err = run_cli(capsys, "export", *argv)
        assert code == 2 and len(err) == 1 and fragment in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["box", "t.csv"]


# -- list -------------------------------------------------------------------------------
def test_list_shows_options_and_defaults(capsys):
    code, out, _ = run_cli(capsys, "list", "followers")
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("grid_astar  A* over the 8-connected grid")
    assert lines[1].split() [:3] == ["corner_cutting", "=", "False"]
    assert any(line.split()[:3] == ["goal_bias", "=", "0.05"] for line in lines)
    code, out, _ = run_cli(capsys, "list", "methods")
    assert any(line.split()[:3] == ["horizon", "=", "40.0"] for line in out.splitlines())
    assert any(line.split()[:3] == ["v_max", "=", "10.0"] for line in out.splitlines())
    code, out, _ = run_cli(capsys, "list", "followers", "--names")
    assert out.split() == sorted(out.split()) and "grid_astar" in out.split()
