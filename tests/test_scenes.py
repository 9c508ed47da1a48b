"""Scene specs: every kind, determinism, and one-line errors for bad specs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from scoutplan.errors import SceneError
from scoutplan.scenes import (
    C_MIN,
    DEFAULT_SCENE,
    list_paper_maps,
    list_scene_kinds,
    load_scene,
    make_scene,
    parse_spec,
    scene_kind_help,
)

SMALL = "size=96x64&resolution=2"


def connected(grid, a, b) -> bool:
    """Start and goal in one 4-connected traversable region (no corner cutting needed)."""
    labels, _ = ndimage.label(grid.traversable)
    ia, ib = grid.cell_of(*a), grid.cell_of(*b)
    return labels[ia] != 0 and labels[ia] == labels[ib]


def assert_endpoints_ok(scene) -> None:
    for p in (scene.start, scene.goal):
        i, j = scene.grid.cell_of(*p)
        assert scene.grid.traversable[i, j]
        assert all(isinstance(v, float) for v in p)


def test_kinds_are_listed_with_help():
    kinds = list_scene_kinds()
    assert kinds == sorted(kinds)
    assert {"paper", "mars", "box", "file", "ros", "dem"} <= set(kinds)
    assert "gradient=medium" not in scene_kind_help("mars")  # defaults are shown resolved
    assert scene_kind_help("mars").startswith("mars:SEED")


def test_parse_spec():
    assert parse_spec("mars:3?gradient=high&obstacles=0.3") == (
        "mars", "3", {"gradient": "high", "obstacles": "0.3"})
    assert parse_spec(" box:open ") == ("box", "open", {})


# -- mars ---------------------------------------------------------------------------------
def test_mars_is_deterministic_in_its_seed():
    a = load_scene(f"mars:7?{SMALL}&obstacles=0.25")
    b = load_scene(f"mars:7?{SMALL}&obstacles=0.25")
    c = load_scene(f"mars:8?{SMALL}&obstacles=0.25")
    np.testing.assert_array_equal(a.grid.cost, b.grid.cost)
    np.testing.assert_array_equal(a.grid.traversable, b.grid.traversable)
    assert (a.start, a.goal) == (b.start, b.goal)
    assert not np.array_equal(a.grid.traversable, c.grid.traversable)


def test_mars_full_size_matches_the_paper_scene_geometry():
    s = load_scene("mars:3?gradient=high&obstacles=0.3")
    assert s.grid.shape == (480, 640)
    assert s.grid.resolution == 0.5
    assert s.grid.bounds == (0.0, 0.0, 320.0, 240.0)
    assert abs(s.meta["obstacle_fraction"] - 0.3) < 0.02
    assert_endpoints_ok(s)
    # Near opposite corners, like the authors' (4, 4) and (316, 236) m.
    assert s.start[0] < 10 and s.start[1] < 10
    assert s.goal[0] > 310 and s.goal[1] > 230
    assert connected(s.grid, s.start, s.goal)


@pytest.mark.parametrize("gradient, ratio", [("low", 2.0), ("medium", 4.0), ("high", 8.0),
                                             ("3", 3.0)])
def test_mars_soils_follow_the_cost_gradient(gradient, ratio):
    s = load_scene(f"mars:1?gradient={gradient}&obstacles=0")
    cost = s.grid.cost
    assert s.grid.traversable.all()
    assert math.isclose(cost.min(), C_MIN) and math.isclose(cost.max(), C_MIN * ratio)
    # Three soils C_MIN * ratio**(k/2), each a sizeable share of the scene ...
    pure = np.zeros(cost.shape, dtype=bool)
    for k in range(3):
        soil = np.isclose(cost, C_MIN * ratio ** (k / 2))
        assert soil.mean() > 0.1, (k, soil.mean())
        pure |= soil
    # ... with blended borders between them, like the authors' maps (a third of map_112).
    assert 0.15 < 1.0 - pure.mean() < 0.5


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.326])
def test_mars_obstacle_fraction(fraction):
    s = load_scene(f"mars:4?obstacles={fraction}&size=200x150&resolution=1")
    blocked = 1.0 - s.grid.traversable.mean()
    assert abs(blocked - fraction) < 0.02
    assert_endpoints_ok(s)
    assert connected(s.grid, s.start, s.goal)


def test_mars_rocks_do_not_change_the_soil():
    a = load_scene(f"mars:5?obstacles=0.1&{SMALL}").grid
    b = load_scene(f"mars:5?obstacles=0.3&{SMALL}").grid
    both = a.traversable & b.traversable
    np.testing.assert_array_equal(a.cost[both], b.cost[both])
    assert (~b.traversable).sum() > (~a.traversable).sum()


def test_mars_rocks_vary_in_size():
    s = load_scene("mars:2?obstacles=0.25")
    labels, n = ndimage.label(~s.grid.traversable)
    sizes = np.bincount(labels.ravel())[1:]
    assert n > 50
    assert sizes.max() > 20 * np.median(sizes)


def test_make_scene_names_a_spec_that_rebuilds_it():
    s = make_scene("mars", seed=3, gradient="high", obstacles=0.3, size=(96, 64), resolution=2)
    assert s.name == "mars:3?gradient=high&obstacles=0.3&size=96x64&resolution=2"
    t = load_scene(s.name)
    np.testing.assert_array_equal(s.grid.cost, t.grid.cost)
    assert make_scene("mars").name == "mars:0"


def test_default_scene_needs_no_data():
    s = load_scene("default")
    assert s.name == DEFAULT_SCENE
    assert s.meta["alias"] == "default"
    assert s.grid.shape == (480, 640)
    assert_endpoints_ok(s)
    assert connected(s.grid, s.start, s.goal)


# -- box ----------------------------------------------------------------------------------
def test_box_open_is_feasible_and_closed_is_not():
    opened, closed = load_scene("box:open"), load_scene("box:closed")
    assert opened.start == closed.start == (120.25, 120.25)  # the authors' (15, 15) m x 8
    assert opened.goal == closed.goal
    assert connected(opened.grid, opened.start, opened.goal)
    # Closed: not even 8-connected, so no follower can find a path.
    labels, _ = ndimage.label(closed.grid.traversable, structure=np.ones((3, 3)))
    assert labels[closed.grid.cell_of(*closed.start)] != labels[closed.grid.cell_of(*closed.goal)]
    assert closed.meta["feasible"] is False
    # The door is the only difference.
    assert (opened.grid.traversable & ~closed.grid.traversable).sum() > 0
    assert not (closed.grid.traversable & ~opened.grid.traversable).any()


def test_box_around_goal_swaps_the_ends():
    a = load_scene("box:open")
    b = load_scene("box:open?around=goal")
    assert (b.start, b.goal) == (a.goal, a.start)


# -- paper --------------------------------------------------------------------------------
def test_paper_map_112(maps_dir: Path):
    s = load_scene("paper:map_112", maps_dir=maps_dir)
    assert s.name == "paper:map_112"
    assert s.grid.shape == (480, 640) and s.grid.resolution == 0.5
    assert s.start == pytest.approx((4.0, 4.0))
    assert s.goal == pytest.approx((316.0, 236.0))
    assert s.meta["authors"]["optimal_prm_rov_path_cost"] == pytest.approx(2692.22)
    assert set(np.unique(s.grid.cost[s.grid.traversable])) <= set(range(30, 121))


def test_paper_maps_dir_from_environment(maps_dir: Path, monkeypatch):
    monkeypatch.setenv("SCOUTPLAN_MAPS", str(maps_dir))
    assert load_scene("paper:map_116").goal == pytest.approx((212.5, 120.0))
    assert {"map_102", "map_112", "map_115", "map_116", "map_122"} <= set(list_paper_maps())


def test_paper_missing_map_lists_the_available_ones(maps_dir: Path):
    with pytest.raises(SceneError) as e:
        load_scene("paper:map_113", maps_dir=maps_dir)
    msg = str(e.value)
    assert str(maps_dir) in msg and "map_112" in msg and "available" in msg
    assert "scoutplan data fetch map_113" in msg  # in the registry, not in the folder
    assert "\n" not in msg
    with pytest.raises(SceneError, match="not one of the authors' maps; did you mean "
                       "'map_112'"):
        load_scene("paper:mapp_112", maps_dir=maps_dir)


def test_paper_without_a_maps_folder(monkeypatch, tmp_path):
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(tmp_path / "empty-cache"))
    with pytest.raises(SceneError, match="SCOUTPLAN_MAPS") as e:
        load_scene("paper:map_112")
    assert "the data cache" in str(e.value)
    assert "run `scoutplan data fetch map_112`" in str(e.value)
    with pytest.raises(SceneError, match="does not exist"):
        load_scene("paper:map_112", maps_dir=tmp_path / "nowhere")
    with pytest.raises(SceneError, match="available: none"):
        load_scene("paper:map_112", maps_dir=tmp_path)


def test_paper_search_order(maps_dir: Path, monkeypatch, tmp_path):
    """--maps-dir, then $SCOUTPLAN_MAPS, then the (hash-checked) data cache."""
    import shutil

    from scoutplan.maps import data

    cache = tmp_path / "cache"
    monkeypatch.setenv("SCOUTPLAN_CACHE", str(cache))
    monkeypatch.delenv("SCOUTPLAN_MAPS", raising=False)
    folder = data.maps_cache_dir()
    (folder / "cfg").mkdir(parents=True)
    for f in ("map_112.png", "cfg/map_112.yaml"):
        shutil.copy(maps_dir / f, folder / f)
    assert load_scene("paper:map_112").meta["png"] == str(folder / "map_112.png")
    monkeypatch.setenv("SCOUTPLAN_MAPS", str(maps_dir))
    assert load_scene("paper:map_112").meta["png"] == str(maps_dir / "map_112.png")
    other = tmp_path / "other"
    (other / "cfg").mkdir(parents=True)  # holds no map_112: the search goes on
    assert load_scene("paper:map_112", maps_dir=other).meta["png"] == \
        str(maps_dir / "map_112.png")
    monkeypatch.delenv("SCOUTPLAN_MAPS")
    (folder / "cfg" / "map_112.yaml").chmod(0o644)
    with open(folder / "cfg" / "map_112.yaml", "a", encoding="utf-8") as f:
        f.write("# edited\n")
    with pytest.raises(SceneError, match="fails its sha256 check; run `scoutplan data fetch"):
        load_scene("paper:map_112")


# -- file ---------------------------------------------------------------------------------
def _save(path: Path, **arrays) -> str:
    np.savez(path, **arrays)
    return f"file:{path}"


def test_file_scene(tmp_path: Path):
    cost = np.ones((10, 20))
    trav = np.ones((10, 20), dtype=bool)
    trav[5, 10] = False
    spec = _save(tmp_path / "s.npz", cost=cost, traversable=trav, resolution=0.5,
                 start=[0.25, 0.25], goal=[9.75, 4.75])
    s = load_scene(spec)
    assert s.grid.shape == (10, 20) and s.grid.resolution == 0.5
    assert (s.start, s.goal) == ((0.25, 0.25), (9.75, 4.75))
    assert not s.grid.traversable[5, 10]


def test_file_scene_errors(tmp_path: Path):
    cost = np.ones((10, 20))
    trav = np.ones((10, 20), dtype=bool)
    trav[0, 0] = False
    blocked = _save(tmp_path / "b.npz", cost=cost, traversable=trav, resolution=0.5,
                    start=[0.25, 0.25], goal=[9.75, 4.75])
    with pytest.raises(SceneError, match="start.*blocked"):
        load_scene(blocked)
    outside = _save(tmp_path / "o.npz", cost=cost, resolution=0.5, start=[1, 1], goal=[50, 1])
    with pytest.raises(SceneError, match="goal.*outside"):
        load_scene(outside)
    lacking = _save(tmp_path / "l.npz", cost=cost, resolution=0.5)
    with pytest.raises(SceneError, match="lacks array.*start, goal"):
        load_scene(lacking)
    bad_cost = _save(tmp_path / "c.npz", cost=-cost, resolution=0.5, start=[1, 1], goal=[2, 2])
    with pytest.raises(SceneError, match="cost"):
        load_scene(bad_cost)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip file")
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(f"file:{junk}")


# -- ros ----------------------------------------------------------------------------------
def test_ros_scene(shared_data: Path):
    yaml_path = shared_data / "rosmaps" / "nav2-testmap" / "testmap.yaml"
    s = load_scene(f"ros:{yaml_path}?start=2.05,3.05&goal=2.95,3.95")
    assert s.grid.shape == (10, 10) and s.grid.origin == (2.0, 3.0)
    assert (s.start, s.goal) == ((2.05, 3.05), (2.95, 3.95))
    d = load_scene(f"ros:{yaml_path}")  # default: free cells nearest opposite corners
    assert_endpoints_ok(d)
    assert connected(d.grid, d.start, d.goal)
    with pytest.raises(SceneError, match="start.*blocked"):
        load_scene(f"ros:{yaml_path}?start=2.05,3.15&goal=2.95,3.95")  # row 1 is occupied


# -- dem ----------------------------------------------------------------------------------
def test_dem_slope_cost_and_blocking(tmp_path: Path):
    # A ramp rising 30 degrees along x, flat ground either side of it.
    x = np.arange(60) * 1.0
    z = np.clip(x - 20, 0, 20) * math.tan(math.radians(30))
    np.save(tmp_path / "ramp.npy", np.tile(z, (30, 1)))
    spec = f"dem:{tmp_path / 'ramp.npy'}?cell=1"
    steep = load_scene(spec + "&max_slope=25&start=5,15&goal=55,15")
    assert not steep.grid.traversable[:, 25:35].any()  # the ramp is too steep
    assert steep.grid.cost[:, :15].max() == pytest.approx(C_MIN)  # flat: the cheapest cost
    easy = load_scene(spec + "&max_slope=40&cost_ratio=4&start=5,15&goal=55,15")
    assert easy.grid.traversable.all()
    ramp_cost = easy.grid.cost[15, 30]
    assert ramp_cost == pytest.approx(C_MIN * (1 + 3 * 30 / 40), rel=1e-6)
    # Scaling all three axes keeps the slopes.
    big = load_scene(spec + "&max_slope=40&cost_ratio=4&scale=2")
    assert big.grid.resolution == 2.0
    np.testing.assert_allclose(big.grid.cost, easy.grid.cost)


def test_dem_npz_and_matplotlib_sample(tmp_path: Path):
    np.savez(tmp_path / "h.npz", height=np.zeros((20, 30)), resolution=0.5)
    s = load_scene(f"dem:{tmp_path / 'h.npz'}")
    assert s.grid.shape == (20, 30) and s.grid.traversable.all()
    j = load_scene("dem:jacksboro?scale=0.01")
    # 3 arc-seconds: ~92.8 m north-south, ~74.5 m east-west at 36.6 N, resampled square.
    assert j.grid.resolution == pytest.approx(0.745, abs=0.01)
    assert 0.5 < j.grid.traversable.mean() < 1.0
    assert_endpoints_ok(j)


def test_dem_marsyard_geotiff(shared_data: Path):
    pytest.importorskip("tifffile")
    tif = shared_data / "terrain" / "marsyard2022_terrain_hm.tif"
    s = load_scene(f"dem:{tif}?max_slope=25")
    assert s.grid.shape == (257, 257)
    assert s.grid.bounds == pytest.approx((-25.0, -25.0, 25.0, 25.0))
    assert 0.02 < 1.0 - s.grid.traversable.mean() < 0.5
    assert_endpoints_ok(s)
    assert connected(s.grid, s.start, s.goal)


# -- errors -------------------------------------------------------------------------------
@pytest.mark.parametrize("spec, fragment", [
    ("", "non-empty"),
    ("nonsense", "not KIND:BODY"),
    ("marz:1", "did you mean 'mars'"),
    ("mars:x", "integer"),
    ("mars:-1", ">= 0"),
    ("mars:1?gradiant=high", "unknown option 'gradiant'.*did you mean 'gradient'"),
    ("mars:1?gradient=steep", "low, medium, high"),
    ("mars:1?obstacles=0.9", "fraction"),
    ("mars:1?size=10x10", "width and height"),
    ("mars:1?size=big", "WIDTHxHEIGHT"),
    ("mars:1?gradient=high&gradient=low", "twice"),
    ("mars:1?gradient", "key=value"),
    ("box:ajar", "open, closed"),
    ("box:", "missing 'variant'"),
    ("file:/no/such/file.npz", "no such file"),
    ("ros:/no/such/map.yaml", "no such file"),
    ("dem:/no/such/dem.tif", "no such file"),
    ("dem:jacksboro?max_slope=95", "< 90"),
    ("default?x=1", "not KIND:BODY|unknown"),
])
def test_bad_specs_raise_one_line_scene_errors(spec, fragment):
    with pytest.raises(SceneError, match=fragment) as e:
        load_scene(spec)
    assert "\n" not in str(e.value)


def test_make_scene_rejects_unknown_kind_and_option():
    with pytest.raises(SceneError, match="did you mean 'box'"):
        make_scene("bax", variant="open")
    with pytest.raises(SceneError, match="unknown option 'obstacle'.*did you mean 'obstacles'"):
        make_scene("mars", obstacle=0.3)


@pytest.mark.parametrize("keep", [0.5, 0.9, 30])
def test_a_truncated_npz_is_a_one_line_scene_error(tmp_path, keep):
    # One npz reader (scoutplan.maps.io.read_npz) for file: and dem: scenes and load_map.
    import scoutplan as sp

    grid = sp.GridMap(np.arange(1.0, 401.0).reshape(20, 20), resolution=1.0)
    full = tmp_path / "full.npz"
    np.savez_compressed(full, cost=grid.cost, resolution=1.0, start=[0.5, 0.5],
                        goal=[19.5, 19.5], height=grid.cost, traversable=grid.traversable)
    data = full.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: int(len(data) * keep)] if keep < 1 else data[:keep])
    for spec in (f"file:{cut}", f"dem:{cut}?cell=1"):
        with pytest.raises(SceneError) as e:
            load_scene(spec)
        msg = str(e.value)
        assert "\n" not in msg and "cannot read .npz" in msg and str(cut) in msg
    with pytest.raises(sp.MapError, match="cannot read .npz"):
        sp.load_map(cut)
    assert load_scene(f"file:{full}").grid.shape == (20, 20)  # the whole file reads


def test_dem_jacksboro_still_reads():
    assert load_scene("dem:jacksboro?resolution=200").meta["kind"] == "dem"


def test_mars_placements_put_start_and_goal_where_they_say():
    # 640 x 480 cells of 0.5 m: the ends sit 8 cells (4 m) in from the edges.
    want = {"corners": ((4.25, 4.25), (315.75, 235.75)),
            "flipped": ((4.25, 235.75), (315.75, 4.25)),
            "sides": ((4.25, 120.25), (315.75, 120.25)),
            "vertical": ((160.25, 4.25), (160.25, 235.75))}
    base = load_scene("mars:7")
    for placement, (start, goal) in want.items():
        scene = load_scene(f"mars:7?placement={placement}")
        assert (scene.start, scene.goal) == (start, goal)
        # the soil is the seed's whatever the placement
        assert np.array_equal(scene.grid.cost[100:200, 100:200], base.grid.cost[100:200, 100:200])
    assert load_scene("mars:7").start == want["corners"][0]
    for seed in range(6):  # random: far apart, on free cells, the same on every build
        a, b = (load_scene(f"mars:{seed}?placement=random") for _ in range(2))
        assert (a.start, a.goal) == (b.start, b.goal)
        assert np.hypot(a.goal[0] - a.start[0], a.goal[1] - a.start[1]) >= 0.5 * np.hypot(320, 240)
        for p in (a.start, a.goal):
            assert a.grid.traversable[a.grid.cell_of(*p)]
