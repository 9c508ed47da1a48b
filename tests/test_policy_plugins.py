"""Method plug-ins from outside the repository: a policy module written to a temporary
folder runs by import path in ``scoutplan run``, in a sweep, through ``scoutplan.scout``
and as an installed entry point, with right verdicts; a missing or broken one is one
clean line (``run``: exit 2, no file) or one FAILED record (a sweep: the others finish).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.core.episode import RUN_METADATA
from scoutplan.runs.sweep import load_runs, run_sweep
from scoutplan.scout import policy as policy_mod

SCENE = "mars:0?size=48x32&resolution=4"

PLUGINS = '''
"""Scouts written outside scoutplan (the test's temporary folder)."""
import numpy as np
import scoutplan as sp


class GridSweep(sp.ScoutPolicy):
    """A lattice of points, row by row, every step metres, then the nearest unseen cell."""

    def __init__(self, step: float = 30.0):
        self.step = step

    def reset(self, scene, seed):
        xmin, ymin, xmax, ymax = scene.grid.bounds
        xs = np.arange(xmin + self.step / 2, xmax, self.step)
        ys = np.arange(ymin + self.step / 2, ymax, self.step)
        self.todo = [(x, y) for k, y in enumerate(ys) for x in (xs if k % 2 == 0 else xs[::-1])]

    def next_target(self, state):
        if self.todo:
            return self.todo.pop(0)
        i, j = np.nonzero(~state.explored)
        cells = np.column_stack(state.cell_to_world(i, j))
        return tuple(cells[np.argmin(np.hypot(*(cells - state.pose).T))])


def make_sweep(step: float = 25.0):
    """A factory that returns a policy."""
    return GridSweep(step)


class NotAPolicy:
    def next_target(self, state):
        return state.goal


def make_nothing():
    return 42


class Raises(sp.ScoutPolicy):
    def next_target(self, state):
        raise RuntimeError("lost the map")


class NaNScout(sp.ScoutPolicy):
    def next_target(self, state):
        return (float("nan"), 0.0)


class OffMap(sp.ScoutPolicy):
    def next_target(self, state):
        return (-100.0, -100.0)
'''

BROKEN = '''
import a_module_nobody_installed  # noqa: F401


class Scout:
    pass
'''

# import path -> what the one line of `run` must say
BAD = {
    "no_such_scouts:Scout": "cannot be loaded",
    "outside_scouts:Nope": "cannot be loaded",
    "broken_scouts:Scout": "a_module_nobody_installed",
    "outside_scouts:NotAPolicy": "not a ScoutPolicy",
    "outside_scouts:make_nothing": "gave int, not a ScoutPolicy",
    "outside_scouts:Raises": "RuntimeError: lost the map",
    "outside_scouts:NaNScout": "not finite",
    "outside_scouts:OffMap": "off the map",
}


@pytest.fixture
def plugins(tmp_path_factory, monkeypatch) -> Path:
    """A folder outside the repository holding the plug-in modules, on sys.path and on
    PYTHONPATH (for sweep workers and subprocesses)."""
    d = tmp_path_factory.mktemp("outside")
    (d / "outside_scouts.py").write_text(PLUGINS)
    (d / "broken_scouts.py").write_text(BROKEN)
    monkeypatch.syspath_prepend(str(d))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [str(d)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    # A fresh registry per test: nothing resolved in one test leaks into the next.
    monkeypatch.setattr(policy_mod, "_POLICIES", {})
    monkeypatch.setattr(policy_mod, "_entry_points_loaded", False)
    for mod in ("outside_scouts", "broken_scouts"):
        monkeypatch.delitem(sys.modules, mod, raising=False)
    return d


def assert_right(rec: dict) -> None:
    assert rec["status"] in ("OPTIMAL", "INFEASIBLE")
    assert rec["follower_cost"] == rec["exact_optimal_cost"]


def test_run_by_import_path(plugins, tmp_path, capsys):
    out = tmp_path / "run.json"
    code = main(["run", "--scene", SCENE, "--method", "outside_scouts:GridSweep",
                 "--scout-option", "step=35", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    rec = json.loads(out.read_text())
    assert rec["method"] == "outside_scouts:GridSweep"
    assert_right(rec)
    # the factory, with its own default step
    out2 = tmp_path / "run2.json"
    assert main(["run", "--scene", SCENE, "--method", "outside_scouts:make_sweep",
                 "--out", str(out2), "--quiet"]) == 0
    assert_right(json.loads(out2.read_text()))


@pytest.mark.parametrize("path", sorted(BAD))
def test_a_missing_or_broken_plugin_is_one_line_and_no_file(plugins, tmp_path, capsys, path):
    out = tmp_path / "run.json"
    code = main(["run", "--scene", SCENE, "--method", path, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert path in err and BAD[path] in err and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_an_unknown_plugin_option_is_named(plugins, tmp_path, capsys):
    code = main(["run", "--scene", SCENE, "--method", "outside_scouts:GridSweep",
                 "--scout-option", "stpe=3", "--out", str(tmp_path / "r.json"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "'stpe'" in err and err.count("\n") == 1


def test_the_installed_command_runs_a_plugin_from_pythonpath(plugins, tmp_path):
    out = tmp_path / "run.json"
    exe = Path(sys.executable).with_name("scoutplan")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "scoutplan.cli"]
    p = subprocess.run(cmd + ["run", "--scene", SCENE, "--method", "outside_scouts:GridSweep",
                              "--out", str(out), "--quiet"],
                       capture_output=True, text=True, env=os.environ.copy(), timeout=600)
    assert p.returncode == 0, p.stderr
    assert_right(json.loads(out.read_text()))
    bad = subprocess.run(cmd + ["run", "--scene", SCENE, "--method", "broken_scouts:Scout",
                                "--out", str(tmp_path / "bad.json")],
                         capture_output=True, text=True, env=os.environ.copy(), timeout=600)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
    assert "broken_scouts:Scout" in bad.stderr and not (tmp_path / "bad.json").exists()


def test_a_sweep_runs_plugins_and_records_the_broken_ones_failed(plugins, tmp_path):
    cfg = {
        "scenes": [SCENE],
        "methods": {
            "sweeper": {"plugin": "outside_scouts:GridSweep", "step": 35},
            "factory": {"plugin": "outside_scouts:make_sweep"},
            "path_aware": {},
            "missing": {"plugin": "no_such_scouts:Scout"},
            "broken": {"plugin": "broken_scouts:Scout"},
            "raises": {"plugin": "outside_scouts:Raises"},
            "nan": {"plugin": "outside_scouts:NaNScout"},
        },
        "followers": {"astar": {"plugin": "grid_astar"}},
        "seeds": [0],
    }
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(cfg))
    summary = run_sweep(path, tmp_path / "out", jobs=1)
    assert summary.total == 7 and summary.done == 3  # done: finished without failing
    runs = {r["method"]: r for r in load_runs(tmp_path / "out", include_failed=True)}
    for ok in ("sweeper", "factory", "path_aware"):
        assert_right(runs[ok])
    assert runs["sweeper"]["method_plugin"] == "outside_scouts:GridSweep"
    assert runs["sweeper"]["method_options"] == {"step": 35}
    assert runs["sweeper"]["exact_optimal_cost"] == runs["path_aware"]["exact_optimal_cost"]
    reasons = {"missing": "cannot be loaded", "broken": "a_module_nobody_installed",
               "raises": "RuntimeError: lost the map", "nan": "not finite"}
    for mid, words in reasons.items():
        assert runs[mid]["status"] == "FAILED"
        assert "PolicyError" in runs[mid]["error"] and words in runs[mid]["error"]
        assert cfg["methods"][mid]["plugin"] in runs[mid]["error"]
    assert len(summary.failed) == len(reasons)
    assert all(any(f"__{m}__" in k for m in reasons) for k in summary.failed)


def test_scout_takes_a_name_an_import_path_or_an_instance(plugins):
    scene = sp.load_scene(SCENE)
    import outside_scouts

    by_path = sp.scout(scene, method="outside_scouts:GridSweep", step=35)
    by_instance = sp.scout(scene, method=outside_scouts.GridSweep(step=35))
    sp.register_method("my_sweep", outside_scouts.GridSweep)
    by_name = sp.scout(scene, method="my_sweep", step=35)
    assert "my_sweep" in sp.list_methods()
    a, b, c = (r.to_dict() for r in (by_path, by_instance, by_name))
    for d in (a, b, c):
        # Clocks, names, and how the options were given (as keywords or in an instance).
        for k in ("wall_time_s", "timings", "method", "method_plugin", *RUN_METADATA):
            d.pop(k)
    assert a == b == c
    assert by_instance.method.endswith("outside_scouts:GridSweep")
    assert by_name.method == "my_sweep"
    assert_right(by_path.to_dict())


def test_entry_points_are_listed_with_their_options_and_run(plugins, tmp_path, capsys):
    dist = plugins / "outside_scouts-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: outside-scouts\n"
                                   "Version: 0.1\n")
    (dist / "entry_points.txt").write_text(textwrap.dedent("""\
        [scoutplan.methods]
        sweeper = outside_scouts:GridSweep
        broken_ep = broken_scouts:Scout
        path_aware = outside_scouts:Raises
        """))
    assert main(["list", "methods"]) == 0
    out = capsys.readouterr().out.splitlines()
    i = next(k for k, line in enumerate(out) if line.startswith("sweeper  "))
    assert "[plug-in] A lattice of points, row by row" in out[i]
    assert out[i + 1].split() == ["step", "=", "30.0"]
    assert any(line.startswith("broken_ep  [plug-in] (cannot be loaded") for line in out)
    assert main(["list", "methods", "--names"]) == 0
    names = capsys.readouterr().out.split()
    assert {"sweeper", "broken_ep", "path_aware"} <= set(names)
    res = sp.scout(sp.load_scene(SCENE), method="sweeper")
    assert res.method == "sweeper"
    assert_right(res.to_dict())
    # an installed package cannot replace a built-in method
    assert isinstance(sp.make_policy("path_aware"), policy_mod.GainPolicy)


# -- the docs' example (docs/howto/scout.md) ------------------------------------------
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_docs_show_the_example_scout_as_it_is():
    howto = (EXAMPLES.parent / "docs" / "howto" / "scout.md").read_text()
    code = (EXAMPLES / "nearest_scout.py").read_text()
    body = code[code.index("import numpy"):]
    assert body in howto
    assert len(body.strip().splitlines()) <= 30


def test_the_example_scout_runs_by_import_path(plugins, tmp_path, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLES))
    out = tmp_path / "run.json"
    code = main(["run", "--scene", SCENE, "--method", "nearest_scout:NearestOnPath",
                 "--seed", "1", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    rec = json.loads(out.read_text())
    assert rec["method"] == "nearest_scout:NearestOnPath"
    assert_right(rec)
