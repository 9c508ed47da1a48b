"""The table of bad inputs: every command refuses each with exit code 2, exactly one line
on stderr that names the problem (no traceback), and no file left behind.

``{tmp}`` in an argument is the test's folder, ``{maps}`` the authors' maps folder.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from scoutplan.cli import main

TINY = "mars:2?size=64x48&resolution=2"
GOOD = {"scenes": [TINY], "methods": ["path_aware"],
        "followers": {"astar": {"plugin": "grid_astar"}}, "seeds": [0]}


def _npz(path: Path, **arrays) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())
    return buf.getvalue()


def make_inputs(tmp: Path) -> None:
    """The bad files the table refers to."""
    scene = dict(cost=np.ones((8, 8)), traversable=np.ones((8, 8), bool),
                 resolution=np.float64(1.0), start=np.array([0.5, 0.5]),
                 goal=np.array([7.5, 7.5]))
    data = _npz(tmp / "good.npz", **scene)
    (tmp / "truncated.npz").write_bytes(data[: len(data) // 2])
    (tmp / "good.npz").unlink()
    (tmp / "garbage.npz").write_bytes(bytes(range(256)) * 4)
    nan_cost = scene["cost"].copy()
    nan_cost[3, 3] = np.nan
    _npz(tmp / "nan.npz", **{**scene, "cost": nan_cost})
    blocked = scene["traversable"].copy()
    blocked[0, 0] = False
    _npz(tmp / "blocked.npz", **{**scene, "traversable": blocked})
    _npz(tmp / "huge.npz", **{**scene, "start": np.array([1e9, 0.5])})
    (tmp / "afile.txt").write_text("not a folder\n")
    (tmp / "notjson.json").write_text("{ this is not json")
    (tmp / "noscene.json").write_text('{"status": "OPTIMAL"}')
    (tmp / "empty").mkdir()
    (tmp / "noimage.yaml").write_text("image: none.pgm\nresolution: 0.1\n"
                                      "origin: [0, 0, 0]\noccupied_thresh: 0.65\n"
                                      "free_thresh: 0.196\n")

    def cfg(name: str, text_or_dict) -> None:
        text = text_or_dict if isinstance(text_or_dict, str) else \
            yaml.safe_dump(text_or_dict)
        (tmp / name).write_text(text)

    cfg("c_yaml.yaml", "scenes: [unclosed\n")
    cfg("c_list.yaml", "- a\n- list\n")
    cfg("c_date.yaml", "scenes: [mars:1]\nseeds: [0]\nbudget: 2001-13-45\n")  # PyYAML: ValueError
    cfg("c_key.yaml", {**GOOD, "seed": [0]})
    cfg("c_seeds.yaml", {**GOOD, "seeds": [-1]})
    cfg("c_budget.yaml", {**GOOD, "budget": 0})
    cfg("c_plugin.yaml", {**GOOD, "followers": {"a": {"plugin": "grid_astr"}}})
    cfg("c_scene.yaml", {**GOOD, "scenes": ["mars:1?gradiant=high"]})
    cfg("c_method.yaml", {**GOOD, "methods": ["path_awre"]})
    cfg("c_scout.yaml", {**GOOD, "scout_options": {"c_min": 0}})
    cfg("c_fopt.yaml", {**GOOD, "followers": {"a": {"plugin": "grid_astar", "bogus": 1}}})
    cfg("good.yaml", GOOD)


RUN = ["run", "--out", "{tmp}/out.json", "--scene", TINY]

# (id, argv, regex the one stderr line must match)
CASES = [
    # -- run: scenes and map files
    ("scene-kind", ["run", "--out", "{tmp}/o.json", "--scene", "nosuch:1"],
     r"unknown scene kind 'nosuch'"),
    ("scene-seed", ["run", "--out", "{tmp}/o.json", "--scene", "mars:abc"],
     r"mars:abc: option 'seed': expected an integer"),
    ("scene-option", ["run", "--out", "{tmp}/o.json", "--scene", "mars:1?gradiant=high"],
     r"unknown option 'gradiant'.*did you mean 'gradient'"),
    ("scene-size", ["run", "--out", "{tmp}/o.json", "--scene", "mars:1?size=100000x100000"],
     r"width and height must be in \[16, 8192\]"),
    ("scene-empty", ["run", "--out", "{tmp}/o.json", "--scene", " "],
     r"scene spec must be a non-empty string"),
    ("file-missing", ["run", "--out", "{tmp}/o.json", "--scene", "file:{tmp}/missing.npz"],
     r"no such file .*missing\.npz"),
    ("file-garbage", ["run", "--out", "{tmp}/o.json", "--scene", "file:{tmp}/garbage.npz"],
     r"garbage\.npz.*(corrupt|not an npz)"),
    ("file-truncated", ["run", "--out", "{tmp}/o.json", "--scene",
                        "file:{tmp}/truncated.npz"],
     r"truncated\.npz.*(corrupt|truncated|not an npz)"),
    ("file-nan-cost", ["run", "--out", "{tmp}/o.json", "--scene", "file:{tmp}/nan.npz"],
     r"nan\.npz.*(NaN|nan)"),
    ("file-start-blocked", ["run", "--out", "{tmp}/o.json", "--scene",
                            "file:{tmp}/blocked.npz"],
     r"blocked\.npz.*start.*(blocked|not traversable)"),
    ("file-start-outside", ["run", "--out", "{tmp}/o.json", "--scene", "file:{tmp}/huge.npz"],
     r"huge\.npz.*start.*outside"),
    ("paper-unknown", ["run", "--out", "{tmp}/o.json", "--scene", "paper:map_1122",
                       "--maps-dir", "{maps}"],
     r"map_1122 not found.*did you mean 'map_1\d2'"),
    ("paper-no-folder", ["run", "--out", "{tmp}/o.json", "--scene", "paper:map_112",
                         "--maps-dir", "{tmp}/nomaps"],
     r"paper:map_112: .*nomaps"),
    ("ros-no-image", ["run", "--out", "{tmp}/o.json", "--scene", "ros:{tmp}/noimage.yaml"],
     r"none\.pgm: no such file"),
    ("dem-missing", ["run", "--out", "{tmp}/o.json", "--scene", "dem:{tmp}/none.tif"],
     r"no such file .*none\.tif"),
    ("dem-slope", ["run", "--out", "{tmp}/o.json", "--scene", "dem:jacksboro?max_slope=95"],
     r"'max_slope' must be < 90"),
    # -- run: method, follower, options, numbers
    ("method", RUN + ["--method", "path_awre"], r"did you mean 'path_aware'"),
    ("follower", RUN + ["--follower", "grid_astr"],
     r"unknown follower 'grid_astr'; did you mean 'grid_astar'"),
    ("follower-option", RUN + ["--follower-option", "bogus=1"],
     r"unknown option 'bogus' for follower 'grid_astar'"),
    ("follower-option-form", RUN + ["--follower-option", "time_limit"],
     r"expected KEY=VALUE, got 'time_limit'"),
    ("follower-option-twice", RUN + ["--follower-option", "corner_cutting=true",
                                     "--follower-option", "corner_cutting=false"],
     r"--follower-option corner_cutting is given twice"),
    ("time-limit-zero", RUN + ["--follower", "ompl_rrtstar", "--follower-option",
                               "time_limit=0"], r"time_limit must be > 0, got 0"),
    ("seed-negative", RUN + ["--seed", "-1"], r"seed must be an integer >= 0, got '-1'"),
    ("seed-text", RUN + ["--seed", "abc"], r"seed must be an integer >= 0, got 'abc'"),
    ("budget-zero", RUN + ["--budget", "0"], r"--budget: expected seconds > 0, got '0'"),
    ("budget-nan", RUN + ["--budget", "nan"], r"--budget: expected seconds > 0, got 'nan'"),
    ("scout-option", RUN + ["--scout-option", "v_mx=3"], r"did you mean 'v_max'"),
    ("c_min-zero", RUN + ["--scout-option", "c_min=0"],
     r"c_min must be a finite number > 0.*got 0$"),
    ("c_min-negative", RUN + ["--scout-option", "c_min=-1"],
     r"c_min must be a finite number > 0.*got -1$"),
    # Until presets exist this is an unknown option; then an unknown preset: both name it.
    ("preset-unknown", RUN + ["--scout-option", "preset=bogus"], r"preset"),
    ("out-is-folder", ["run", "--out", "{tmp}/empty", "--scene", TINY],
     r"--out .*empty is a folder"),
    ("out-missing", ["run", "--scene", TINY], r"the following arguments are required: --out"),
    # -- sweep
    ("sweep-no-config", ["sweep", "{tmp}/none.yaml", "--out", "{tmp}/o"],
     r"no such config file .*none\.yaml"),
    ("sweep-bad-yaml", ["sweep", "{tmp}/c_yaml.yaml", "--out", "{tmp}/o"],
     r"c_yaml\.yaml: not a readable YAML file"),
    ("sweep-bad-date", ["sweep", "{tmp}/c_date.yaml", "--out", "{tmp}/o"],
     r"c_date\.yaml: not a readable YAML file"),
    ("sweep-not-mapping", ["sweep", "{tmp}/c_list.yaml", "--out", "{tmp}/o"],
     r"must be a YAML mapping"),
    ("sweep-unknown-key", ["sweep", "{tmp}/c_key.yaml", "--out", "{tmp}/o"],
     r"unknown key 'seed'; did you mean 'seeds'\?"),
    ("sweep-seed", ["sweep", "{tmp}/c_seeds.yaml", "--out", "{tmp}/o"],
     r"seeds\[0\] must be an integer >= 0, got -1"),
    ("sweep-budget", ["sweep", "{tmp}/c_budget.yaml", "--out", "{tmp}/o"],
     r"'budget' must be a number of seconds > 0, got 0"),
    ("sweep-plugin", ["sweep", "{tmp}/c_plugin.yaml", "--out", "{tmp}/o"],
     r"followers\.a\.plugin: unknown follower 'grid_astr'; did you mean 'grid_astar'"),
    ("sweep-follower-option", ["sweep", "{tmp}/c_fopt.yaml", "--out", "{tmp}/o"],
     r"followers\.a: unknown option 'bogus'"),
    ("sweep-scene", ["sweep", "{tmp}/c_scene.yaml", "--out", "{tmp}/o"],
     r"scenes\[0\]: mars:1\?gradiant=high: unknown option 'gradiant'"),
    ("sweep-method", ["sweep", "{tmp}/c_method.yaml", "--out", "{tmp}/o"],
     r"unknown method 'path_awre'; did you mean 'path_aware'"),
    ("sweep-scout-option", ["sweep", "{tmp}/c_scout.yaml", "--out", "{tmp}/o"],
     r"scout_options: .*c_min"),
    ("sweep-jobs", ["sweep", "{tmp}/good.yaml", "--out", "{tmp}/o", "--jobs", "0"],
     r"--jobs: expected an integer >= 1, got '0'"),
    ("sweep-out-is-file", ["sweep", "{tmp}/good.yaml", "--out", "{tmp}/afile.txt"],
     r"afile\.txt exists and is not a folder"),
    # -- plot, list, the command itself
    ("plot-missing", ["plot", "{tmp}/nothing"], r"no such result folder or file"),
    ("plot-not-json", ["plot", "{tmp}/notjson.json"], r"notjson\.json: not a readable JSON"),
    ("plot-not-a-result", ["plot", "{tmp}/noscene.json"], r"not a scoutplan run result"),
    ("plot-empty-folder", ["plot", "{tmp}/empty"], r"empty holds no run results"),
    ("list-what", ["list", "bogus"], r"argument what: invalid choice: 'bogus'"),
    ("no-command", [], r"the following arguments are required: (command|\{)"),
    ("unknown-command", ["frobnicate"], r"invalid choice: 'frobnicate'"),
]


def snapshot(root: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in root.rglob("*")}


@pytest.fixture()
def inputs(tmp_path, monkeypatch):
    tmp = tmp_path / "work"
    tmp.mkdir()
    make_inputs(tmp)
    monkeypatch.chdir(tmp)  # a relative default output would land here, and be seen
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "cache"))
    return tmp


@pytest.mark.parametrize("argv, pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(inputs, maps_dir, capsys, argv, pattern):
    before = snapshot(inputs)
    args = [a.format(tmp=inputs, maps=maps_dir) for a in argv]
    code = main(args)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert code == 2, (code, err)
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err
    import re

    assert re.search(pattern, lines[0]), lines[0]
    assert snapshot(inputs) == before  # nothing written, nothing left half-written


def test_the_table_is_large_enough():
    assert len(CASES) >= 20 and len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize("argv", [["run", "--out", "{tmp}/o.json", "--scene",
                                   "file:{tmp}/truncated.npz"],
                                  ["sweep", "{tmp}/c_key.yaml", "--out", "{tmp}/o"]])
def test_the_installed_command_exits_2_with_one_line(inputs, argv):
    """The same through a real process (the console entry point, its exit status)."""
    before = snapshot(inputs)
    args = [a.format(tmp=inputs) for a in argv]
    p = subprocess.run([sys.executable, "-m", "scoutplan.cli", *args], capture_output=True,
                       text=True, timeout=300, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.splitlines()) == 1 and p.stderr.startswith("error: "), p.stderr
    assert p.stdout == ""
    assert snapshot(inputs) == before
