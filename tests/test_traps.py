"""Issue 30, part 5: smaller traps a newcomer hit, each pinned by a test that fails on the
old behaviour (named in each test's docstring)."""

from __future__ import annotations

import csv
import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from experiment_scripts import load_script
from PIL import Image

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.core import episode
from scoutplan.errors import MapError, PlanningError
from scoutplan.maps.io import load_authors_map, load_map
from scoutplan.runs.export import flatten_record
from scoutplan.runs.results_io import to_jsonable

REPO = Path(__file__).resolve().parents[1]
TINY = "mars:2?size=64x48&resolution=2"


def run_cli(capsys, *argv: str) -> tuple[int, str, list[str]]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, [line for line in err.splitlines() if line.strip()]


@pytest.fixture()
def no_scouting(monkeypatch):
    """Makes any episode fail loudly: an output check must come before the work."""
    def scout(*_a, **_k):
        raise AssertionError("scouted before checking the output")

    monkeypatch.setattr(episode, "scout", scout)


@pytest.fixture(scope="module")
def run_json(tmp_path_factory) -> Path:
    """One tiny run written by the CLI, with arrays."""
    out = tmp_path_factory.mktemp("run") / "run.json"
    assert main(["run", "--scene", TINY, "--out", str(out), "-q"]) == 0
    return out


# -- run --out: checked before the work ----------------------------------------------------
@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_run_out_in_an_unwritable_folder_fails_before_scouting(capsys, no_scouting):
    """Old: scouted for the whole episode, then failed to write (here: the patched scout
    raises, an internal error with exit code 1)."""
    code, out, err = run_cli(capsys, "run", "--scene", TINY, "--out", "/proc/x.json")
    assert code == 2 and out == "" and len(err) == 1
    assert err[0].startswith("error: cannot write --out /proc/x.json: no new file can be "
                             "made in /proc")
    assert not Path("/proc/x.json").exists()


def test_run_out_under_a_file_and_plot_checked_first(capsys, tmp_path, no_scouting):
    """Old: both scouted first (the patched scout raises: exit code 1)."""
    (tmp_path / "afile").write_text("x")
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", tmp_path / "afile" / "r.json")
    assert code == 2 and err == [f"error: cannot write --out {tmp_path}/afile/r.json: "
                                 f"{tmp_path}/afile is not a folder"]
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", tmp_path / "r.json",
                           "--plot", tmp_path / "afile" / "deeper" / "r.png")
    assert code == 2 and len(err) == 1 and "cannot write --plot" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]  # nothing left


def test_run_out_csv_is_refused_not_filled_with_json(capsys, tmp_path, no_scouting):
    """Old: exit 0 and a.csv held the JSON record."""
    code, out, err = run_cli(capsys, "run", "--scene", TINY, "--out", tmp_path / "a.csv")
    assert code == 2 and out == "" and len(err) == 1
    assert "give a file ending in .json" in err[0]
    assert f"scoutplan export {tmp_path / 'a.json'} --out {tmp_path / 'a.csv'}" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_run_out_in_a_new_folder_still_works(capsys, tmp_path):
    """The check must not refuse what worked: a missing folder is created at the end."""
    out = tmp_path / "new" / "deeper" / "r.json"
    code, _, _ = run_cli(capsys, "run", "--scene", TINY, "--out", out, "-q", "--no-arrays")
    assert code == 0 and json.loads(out.read_text())["scene"] == TINY
    assert [p.name for p in out.parent.iterdir()] == ["r.json"]  # no probe file left


# -- a PNG that is not a label map ---------------------------------------------------------
def _plot_png(path: Path) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2), dpi=60)
    ax = fig.add_subplot()
    ax.plot([0, 1, 2], [0, 1, 4], label="a curve")
    ax.legend()
    fig.savefig(path)
    return path


def test_a_plot_png_is_not_a_label_map(tmp_path):
    """Old: loaded silently as a map of nonsense costs."""
    png = _plot_png(tmp_path / "plot.png")
    with pytest.raises(MapError, match=r"plot\.png: is not a label map: [\d,]+ of [\d,]+ "
                       r"pixels have channel values off the authors' levels \(RGBA image"):
        load_map(png)
    (tmp_path / "cfg").mkdir()  # with a YAML beside it as well
    (tmp_path / "cfg" / "plot.yaml").write_text("resolution: [180, 120]\nwidth: 11.25\n"
                                                "start_location: [1, 1]\ngoal_location: [2, 2]\n")
    with pytest.raises(MapError, match="is not a label map"):
        load_authors_map(png)


def test_ros_picture_and_transparent_png_are_not_label_maps(shared_data, tmp_path):
    """Old: nav2's test map picture (black and white) loaded, white as label 3615, and so
    did a see-through label PNG."""
    png = tmp_path / "testmap.png"  # without nav2's YAML beside it
    png.write_bytes((shared_data / "rosmaps" / "nav2-testmap" / "testmap.png").read_bytes())
    with pytest.raises(MapError, match=r"testmap\.png: is not a label map: [\d,]+ of 100 "
                       r"pixels .*\(RGB image; RGB \(255, 255, 255\).*a ROS map_server "
                       r"image: load its \.yaml instead\)$"):
        load_map(png)
    rgba = np.zeros((4, 5, 4), np.uint8)
    rgba[..., 2] = 34
    rgba[..., 3] = 255
    rgba[2, 3, 3] = 0
    Image.fromarray(rgba).save(tmp_path / "clear.png")
    with pytest.raises(MapError, match=r"1 of 20 pixels are not opaque \(alpha 0 at row 2, "
                       r"column 3\)"):
        load_map(tmp_path / "clear.png")
    rgba[2, 3, 3] = 255  # opaque: the same labels load
    Image.fromarray(rgba).save(tmp_path / "opaque.png")
    assert np.array_equal(load_map(tmp_path / "opaque.png").cost, np.full((4, 5), 2.0))


def test_the_authors_maps_still_load_as_their_labels(maps_dir):
    """Every authors' map in the shared data still loads, as label = B/17 + 15 G/17 +
    225 R/17 read independently of mapio."""
    names = sorted(p.stem for p in maps_dir.glob("map_*.png"))
    assert names == ["map_102", "map_112", "map_115", "map_116", "map_122"]
    for name in names:
        rgb = np.asarray(Image.open(maps_dir / f"{name}.png").convert("RGB"), dtype=np.int64)
        assert np.all(rgb % 17 == 0)
        labels = rgb[..., 2] // 17 + 15 * (rgb[..., 1] // 17) + 225 * (rgb[..., 0] // 17)
        m = load_authors_map(maps_dir / f"{name}.png", resolution=0.5)
        free = (labels != 0) & (labels != 3599)
        assert np.array_equal(m.grid.traversable, free)
        assert np.array_equal(m.grid.cost[free], labels[free].astype(np.float64))


# -- sp.scout on something that is not a Scene ---------------------------------------------
def test_scout_on_a_grid_map_or_a_spec_says_what_it_needs():
    """Old: a bare AttributeError ('GridMap' object has no attribute 'grid')."""
    scene = sp.load_scene(TINY)
    with pytest.raises(PlanningError, match=r"^scene must be a Scene \(from sp\.load_scene or "
                       r"sp\.make_scene\), got GridMap: give the map its start and goal, "
                       r"sp\.Scene\(name, grid, start, goal\)$"):
        sp.scout(scene.grid)
    with pytest.raises(PlanningError, match=re.escape(
            f"got str: build it first, sp.scout(sp.load_scene('{TINY}'))")):
        sp.scout(TINY)
    # The way the message points to works.
    same = sp.Scene("mine", scene.grid, scene.start, scene.goal)
    assert sp.scout(same, budget=5).status == sp.scout(scene, budget=5).status


# -- export FILE.json ------------------------------------------------------------------------
def test_export_reads_one_run_json(capsys, run_json, tmp_path):
    """Old: 'no such result folder' although the file exists (exit code 2)."""
    out = tmp_path / "one.csv"
    code, stdout, err = run_cli(capsys, "export", run_json, "--out", out)
    assert code == 0 and err == []
    with open(out, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    record = json.loads(run_json.read_text())
    flat = flatten_record(record)
    assert len(rows) == 1 and set(rows[0]) == set(flat)
    assert rows[0]["scene"] == TINY and rows[0]["seed"] == "0"
    assert float(rows[0]["tau_term"]) == record["tau_term"]
    assert stdout.strip() == f"1 runs x {len(flat)} columns -> {out}"
    code, _, err = run_cli(capsys, "export", tmp_path / "none.json", "--out", out)
    assert code == 2 and len(err) == 1 and "no such result folder or run file" in err[0]
    (tmp_path / "junk.json").write_text("[1, 2]")
    code, _, err = run_cli(capsys, "export", tmp_path / "junk.json", "--out", tmp_path / "j.csv")
    assert code == 2 and len(err) == 1 and "not a scoutplan run result" in err[0]
    assert not (tmp_path / "j.csv").exists()


# -- animate: the progress and the result count the same frames ----------------------------
def test_animate_progress_and_final_count_agree(capsys, run_json, tmp_path):
    """Old: progress counted the 2 s hold's 20 repeats ("frame 28/28"), the result the
    GIF's 8 frames."""
    gif = tmp_path / "a.gif"
    code, out, err = run_cli(capsys, "animate", run_json, "--out", gif, "--max-frames", "8",
                             "--dpi", "30")
    assert code == 0
    last = re.fullmatch(r"\s*drawing frame (\d+)/(\d+)", err[-1])
    shown = re.match(r"(\d+) frames \(stride (\d+)\)", out)
    assert last and shown and last[1] == last[2] == shown[1]
    n_cam = len(json.loads(run_json.read_text())["frames"])
    stride = int(shown[2])
    assert stride == -(-n_cam // 8)
    expected = len(range(0, n_cam, stride)) + (0 if (n_cam - 1) % stride == 0 else 1)
    assert int(shown[1]) == expected
    with Image.open(gif) as im:
        assert im.n_frames == expected
        im.seek(expected - 1)
        # The hold is still there: the last frame lasts its own 100 ms + 2 s.
        assert im.info["duration"] == pytest.approx(2100, abs=20)


# -- paper_tables.py table1 names what it leaves out ---------------------------------------
def _paper_tables():
    return load_script("paper_tables", as_name="paper_tables_traps")


def _run(scene: str, seed: int) -> dict:
    return {"scene": scene, "method": "path_aware", "method_plugin": "path_aware",
            "seed": seed, "follower": "grid_astar", "config": {"preset": "default"},
            "tau_first": 10.0, "tau_opt": 20.0, "tau_term": 30.0, "optimal_cost": 5.0,
            "coverage": 0.5, "history": []}


def test_table1_names_the_scenes_it_leaves_out(capsys):
    """Old: the mars:9 runs vanished from the table without a word."""
    pt = _paper_tables()
    runs = [_run("paper:map_112", 0), _run("paper:map_112", 1), _run("mars:9", 0),
            _run("box:open", 0), _run("box:open", 1)]
    text = pt.cmd_table1(runs)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(
        "note: table1 leaves out 3 run(s) of 2 scene(s) that are not Table I's "
        "(box:open, mars:9); it reads paper:map_102, paper:map_112")
    assert "| runs (scenes) | 2 (1) |" in text  # the table itself is as before
    with pytest.raises(pt.NoTableError, match="none of the runs is on a Table I scene"):
        pt.cmd_table1([_run("mars:9", 0)])


# -- the scout() docstring names the route proof_aware flies -------------------------------
def test_scout_docstring_matches_the_methods_defaults():
    """Old: the docstring said proof_aware flies route="legs"; it flies "band"."""
    from scoutplan.scout.gains import method_scout_options

    doc = " ".join(sp.scout.__doc__.split())
    for method in ("proof_aware", "oracle"):
        d = method_scout_options(method, {})
        said = f'``{method}``: ``route="{d["route"]}"``, ``reveal_penalty={d["reveal_penalty"]:g}'
        assert said in doc
    assert method_scout_options("proof_aware", {})["route"] == "band"


# -- a Dask sweep whose workers lack SCOUTPLAN_MAPS ----------------------------------------
def test_dask_workers_without_the_clients_maps_folder(tmp_path, maps_dir, monkeypatch):
    """Old: the client found paper:map_112 through $SCOUTPLAN_MAPS, the workers (started
    without it, with an empty data cache) looked again and failed every paper run."""
    distributed = pytest.importorskip("dask.distributed")
    from scoutplan.runs.sweep import run_sweep, validate_config

    assert "SCOUTPLAN_MAPS" not in os.environ  # conftest: not set, the cache is empty
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
    try:
        monkeypatch.setenv("SCOUTPLAN_MAPS", str(maps_dir))  # the client's alone
        cfg = validate_config({"scenes": ["paper:map_112", TINY], "methods": ["path_aware"],
                               "followers": {"astar": "grid_astar"}, "seeds": [0, 1],
                               "budget": 5})
        s = run_sweep(cfg, tmp_path / "out", scheduler=cluster.scheduler_address)
    finally:
        cluster.close()
    assert s.failed == [] and s.done == 4
    # The same episodes as here, in this process.
    scene = sp.load_scene("paper:map_112")
    for seed in (0, 1):
        key = f"paper_map_112__path_aware__astar__{seed}"
        rec = json.loads((tmp_path / "out" / "runs" / f"{key}.json").read_text())
        here = sp.scout(scene, method="path_aware", seed=seed, budget=5).to_dict(arrays=False)
        for k in ("status", "coverage", "follower_cost", "sim_time_s", "tau_first"):
            assert rec[k] == to_jsonable({k: here[k]})[k]
        assert "maps_dir" not in rec  # the record is as before: the config named none


# -- a map the first frame sees whole -------------------------------------------------------
def test_small_ros_map_seen_in_the_first_frame_is_noted(capsys, shared_data, tmp_path):
    """Old: turtlebot3's 19.2 m map under the 40 m footprint ended at tau_inf 0 s without a
    word about why."""
    yaml = shared_data / "rosmaps" / "turtlebot3" / "map.yaml"
    out = tmp_path / "tb3.json"
    code, stdout, err = run_cli(capsys, "run", "--scene", f"ros:{yaml}", "--out", out, "-q")
    assert code == 0 and json.loads(out.read_text())["tau_term"] == 0.0
    assert err == ["note: the camera's 40 m footprint (altitude 20 m, fov_deg 90) sees all "
                   "of this 19.2 x 19.2 m map from the start, so the episode is decided in "
                   "the first frame; a smaller footprint, e.g. --scout-option altitude=2.4, "
                   "makes the scout explore"]
    # The option it names does change that: no note, and the scout has to fly.
    code, _, err = run_cli(capsys, "run", "--scene", f"ros:{yaml}", "--out", out, "-q",
                           "--scout-option", "altitude=2.4")
    assert code == 0 and err == [] and json.loads(out.read_text())["tau_term"] > 0


def test_footprint_note_on_part_of_a_map(shared_data):
    """nav2's depot (30.2 x 15.35 m): the first frame sees 66 % of it, noted as such; the
    paper's scenes and the default get no note."""
    from scoutplan.cli import _footprint_note

    depot = sp.load_scene(f"ros:{shared_data / 'rosmaps' / 'nav2-depot' / 'depot.yaml'}")
    grid = depot.grid
    i0, i1, j0, j1 = sp.make_config().camera.window(*depot.start, grid.origin,
                                                    grid.resolution, grid.shape)
    share = (i1 - i0) * (j1 - j0) / grid.cost.size
    assert 0.5 <= share < 1
    camera = sp.make_config().camera  # path_aware's: it has no scout defaults of its own
    assert _footprint_note(depot, camera) == (
        "note: the camera's 40 m footprint (altitude 20 m, fov_deg 90) sees "
        f"{share:.0%} of this 30.2 x 15.35 m map from the start, so the scout has little "
        "left to explore; a smaller footprint, e.g. --scout-option altitude=1.92, makes the "
        "scout explore")
    assert _footprint_note(depot, sp.make_config(altitude=1.92).camera) is None
    assert _footprint_note(sp.load_scene("default"), camera) is None


def test_no_footprint_note_on_the_usual_scenes(capsys, tmp_path):
    code, _, err = run_cli(capsys, "run", "--scene", TINY, "--out", tmp_path / "r.json", "-q",
                           "--no-arrays")
    assert code == 0 and err == []


def test_label_png_bytes_round_trip(tmp_path):
    """Every label the encoding can write (0..3599: R 16 levels, G and B 15) loads, as
    itself; a white pixel (G or B at 255) does not."""
    r, g, b = np.meshgrid(np.arange(16) * 17, np.arange(15) * 17, np.arange(15) * 17,
                          indexing="ij")
    rgb = np.stack([r.ravel(), g.ravel(), b.ravel()], axis=-1).reshape(60, 60, 3)
    buf = io.BytesIO()
    Image.fromarray(rgb.astype(np.uint8)).save(buf, format="PNG")
    (tmp_path / "all.png").write_bytes(buf.getvalue())
    m = load_map(tmp_path / "all.png")
    want = rgb[..., 2] // 17 + 15 * (rgb[..., 1] // 17) + 225 * (rgb[..., 0] // 17)
    assert np.array_equal(np.unique(want), np.arange(3600))
    free = (want != 0) & (want != 3599)
    assert np.array_equal(m.traversable, free)
    assert np.array_equal(m.cost[free], want[free].astype(np.float64))
    rgb[5, 7] = (0, 0, 255)
    Image.fromarray(rgb.astype(np.uint8)).save(tmp_path / "white.png")
    with pytest.raises(MapError, match=r"1 of 3,600 pixels have channel values off the "
                       r"authors' levels \(RGB image; RGB \(0, 0, 255\) at row 5, column 7\)"):
        load_map(tmp_path / "white.png")
