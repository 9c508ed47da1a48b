"""Map files: ROS map_server, the authors' label PNGs, MovingAI, npz, and bad files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

from scoutplan.errors import MapError
from scoutplan.followers import make_follower
from scoutplan.maps.grid import GridMap
from scoutplan.maps.io import (
    AuthorsMap,
    load_authors_map,
    load_map,
    read_movingai_scen,
    read_ros_occupancy,
    save_npz,
)

# Nav2's own expectation for its test map (../shared/data/README.md), row 0 = bottom.
NAV2_TESTMAP = np.array(
    [
        [0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
        [100, 100, 100, 100, 0, 0, 100, 100, 100, 0],
        [100, 100, 100, 100, 0, 0, 100, 100, 100, 0],
        [100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
        [100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
        [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
        [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
        [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
        [100, 0, 0, 0, 0, 0, 100, 100, 0, 0],
        [100, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    ]
)


def _ros(tmp_path: Path, pixels, *, name="m", mode=None, negate=0, occ=0.65, free=0.196,
         origin=(0.0, 0.0, 0.0), res=0.1, ext=".pgm") -> Path:
    """Write an image and its map_server YAML; ``pixels`` row 0 is the image's top row.

    uint16 pixels give a 16-bit image, (H, W, 2) grey + alpha, (H, W, 3) RGB."""
    a = np.asarray(pixels)
    Image.fromarray(a if a.dtype == np.uint16 else a.astype(np.uint8)).save(
        tmp_path / f"{name}{ext}"
    )
    lines = [f"image: {name}{ext}", f"resolution: {res}", f"origin: {list(origin)}",
             f"negate: {negate}", f"occupied_thresh: {occ}", f"free_thresh: {free}"]
    if mode is not None:
        lines.append(f"mode: {mode}")
    y = tmp_path / f"{name}.yaml"
    y.write_text("\n".join(lines) + "\n")
    return y


# Top image row [0, 100, 255], bottom [254, 205, 128]: occupancy 1 - p/255 is
# 1.0, 0.608, 0.0 / 0.004, 0.196078 (just above free_thresh 0.196), 0.498.
PIX = [[0, 100, 255], [254, 205, 128]]


# -- ROS map_server ---------------------------------------------------------------------
def test_nav2_testmap_occupancy_is_exact(shared_data):
    occ, res, origin = read_ros_occupancy(shared_data / "rosmaps/nav2-testmap/testmap.yaml")
    assert occ.dtype == np.int8
    assert np.array_equal(occ, NAV2_TESTMAP)
    assert res == 0.1 and origin == (2.0, 3.0, 1.0)


def test_nav2_testmap_pgm_gives_the_same_array(shared_data, tmp_path):
    pgm = shared_data / "rosmaps/nav2-testmap/testmap.pgm"
    y = tmp_path / "t.yaml"
    y.write_text(f"image: {pgm}\nresolution: 0.1\norigin: [2.0, 3.0, 0.0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n")
    assert np.array_equal(read_ros_occupancy(y)[0], NAV2_TESTMAP)


def test_nav2_testmap_as_a_grid_map(shared_data):
    y = shared_data / "rosmaps/nav2-testmap/testmap.yaml"
    m = load_map(y)
    assert m.shape == (10, 10) and m.resolution == 0.1 and m.origin == (2.0, 3.0)
    assert np.array_equal(m.traversable, NAV2_TESTMAP == 0)
    assert np.all(m.cost[m.traversable] == 1.0)
    # Row 0 is the image's bottom row: y in [3.0, 3.1) is free, the row above is a wall.
    assert m.traversable[m.cell_of(2.05, 3.05)] and not m.traversable[m.cell_of(2.05, 3.15)]
    # Its origin has yaw 1.0, which an axis-aligned GridMap cannot hold.
    with pytest.raises(MapError, match=r"testmap\.yaml: origin yaw 1\.0 is not zero"):
        load_map(y, yaw="error")


def test_trinary_flip_and_thresholds(tmp_path):
    occ, res, origin = read_ros_occupancy(_ros(tmp_path, PIX))
    assert np.array_equal(occ, [[0, -1, -1], [100, -1, 0]])  # flipped: bottom row first
    assert res == 0.1 and origin == (0.0, 0.0, 0.0)
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, PIX, occ=0.4, free=0.3))
    assert np.array_equal(occ, [[0, 0, 100], [100, 100, 0]])


def test_negate(tmp_path):
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, PIX, negate=1))
    # occupancy = p/255: 0.996, 0.804, 0.502 / 0, 0.392, 1.0
    assert np.array_equal(occ, [[100, 100, -1], [0, -1, 100]])


def test_scale_mode(tmp_path):
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, PIX, mode="scale"))
    # Between the thresholds: round((occ - 0.196) / (0.65 - 0.196) * 100):
    # 128 -> 66.5 -> 67, 205 -> 0.02 -> 0, 100 -> 90.7 -> 91.
    assert np.array_equal(occ, [[0, 0, 67], [100, 91, 0]])


def test_scale_mode_transparent_pixels_are_unknown(tmp_path):
    la = np.zeros((1, 2, 2), dtype=np.uint8)
    la[0, :, 0] = 255  # white
    la[0, :, 1] = [255, 0]  # opaque, transparent
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, la, mode="scale", ext=".png"))
    assert np.array_equal(occ, [[0, -1]])
    # nav2's trinary mode averages alpha in: transparent white -> shade 0.75 -> unknown.
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, la, ext=".png"))
    assert np.array_equal(occ, [[0, -1]])


def test_raw_mode(tmp_path):
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, [[0, 37, 100, 101, 255]], mode="raw"))
    assert np.array_equal(occ, [[0, 37, 100, -1, -1]])
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, [[0, 37]], mode="raw", negate=1))
    assert np.array_equal(occ, [[0, 37]])  # raw ignores negate, as nav2


def test_colour_and_16_bit_images(tmp_path):
    rgb = np.array([[[255, 0, 0], [0, 255, 255], [255, 255, 255]]], dtype=np.uint8)
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, rgb, ext=".png"))
    # Mean of the channels: 85 -> occupancy 0.667, 170 -> 0.333, 255 -> 0.
    assert np.array_equal(occ, [[100, -1, 0]])
    a16 = np.array([[0, 30000, 65535]], dtype=np.uint16)
    occ, _, _ = read_ros_occupancy(_ros(tmp_path, a16, ext=".png"))
    assert np.array_equal(occ, [[100, -1, 0]])


def test_origin_resolution_and_cost_options(tmp_path):
    y = _ros(tmp_path, PIX, mode="scale", origin=(-1.5, 2.25, 0.0), res=0.25)
    m = load_map(y)
    assert m.origin == (-1.5, 2.25) and m.resolution == 0.25
    assert m.bounds == (-1.5, 2.25, -0.75, 2.75)
    # Occupancy [[0, 0, 67], [100, 91, 0]]: below 100 (nav2's lethal) is traversable.
    assert np.array_equal(m.traversable, [[True, True, True], [False, True, True]])
    assert np.all(m.cost[m.traversable] == 1.0)
    w = load_map(y, occupancy_weight=2.0)
    assert w.cost[0, 2] == pytest.approx(1 + 2 * 0.67) and w.cost[1, 1] == pytest.approx(2.82)
    lethal = load_map(y, lethal_threshold=50)
    assert np.array_equal(lethal.traversable, [[True, True, False], [False, False, True]])
    assert load_map(y, resolution=2.0).resolution == 2.0


def test_unknown_cells(tmp_path):
    y = _ros(tmp_path, PIX)  # occupancy [[0, -1, -1], [100, -1, 0]]
    assert np.array_equal(load_map(y).traversable, [[True, False, False], [False, False, True]])
    m = load_map(y, unknown_traversable=True, unknown_cost=3.0)
    assert np.array_equal(m.traversable, [[True, True, True], [False, True, True]])
    assert m.cost[0, 1] == 3.0 and m.cost[0, 0] == 1.0


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"colour": 1}, "unexpected option(s) colour for a .yaml map (allowed: lethal_threshold"),
        ({"yaw": "rotate"}, "yaw must be 'ignore' or 'error'"),
        ({"unknown_cost": 0.0}, "unknown_cost must be finite and > 0"),
        ({"occupancy_weight": -1.0}, "occupancy_weight must be finite and >= 0"),
        ({"lethal_threshold": 0}, "lethal_threshold must be an int in 1..101"),
        ({"resolution": -1.0}, "resolution must be finite and > 0"),
    ],
)
def test_bad_ros_options(tmp_path, kw, needle):
    with pytest.raises(MapError) as e:
        load_map(_ros(tmp_path, PIX), **kw)
    assert needle in str(e.value)


def test_depot_and_turtlebot3(shared_data):
    for sub, shape, origin in [
        ("nav2-depot/depot", (307, 604), (0.0, 0.0)),
        ("turtlebot3/map", (384, 384), (-10.0, -10.0)),
    ]:
        y = shared_data / "rosmaps" / f"{sub}.yaml"
        m = load_map(y)
        assert m.shape == shape and m.resolution == 0.05 and m.origin == origin
        # The README's rule, computed here directly from the image.
        pix = np.asarray(Image.open(y.with_suffix(".pgm")), dtype=np.float64)
        p = (255 - pix) / 255
        free_t = 0.25 if "depot" in sub else 0.196
        expected = np.where(p > 0.65, 100, np.where(p < free_t, 0, -1))[::-1]
        assert np.array_equal(read_ros_occupancy(y)[0], expected)
        assert np.array_equal(m.traversable, expected == 0)
    assert 0 < m.traversable.mean() < 0.1  # turtlebot3: mostly unknown around the room


# -- the authors' label PNGs ------------------------------------------------------------
def _labels_from_png(png: Path) -> np.ndarray:
    """The mission's formula, written out independently of mapio."""
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=np.float64)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (np.round(b * 15 / 255) + 15 * np.round(g * 15 / 255)
            + 225 * np.round(r * 15 / 255)).astype(int)


def test_map_112_shape_orientation_and_labels(maps_dir):
    png = maps_dir / "map_112.png"
    am = load_authors_map(png)
    assert isinstance(am, AuthorsMap)
    m = am.grid
    assert m.shape == (480, 640) and m.resolution == 0.0625 and m.origin == (0.0, 0.0)
    assert m.bounds == (0.0, 0.0, 40.0, 30.0)
    labels = _labels_from_png(png)
    # No flip: PNG row i is y = i * r. The map is not symmetric, so this tells.
    assert not np.array_equal(labels, labels[::-1])
    assert np.array_equal(m.traversable, labels != 0)
    assert np.array_equal(m.cost[m.traversable], labels[labels != 0].astype(float))
    assert m.cell_of(0.01, 0.01) == (0, 0) and m.cost[0, 0] == labels[0, 0] == 60
    i, j = 100, 500
    assert m.cell_of((j + 0.5) * 0.0625, (i + 0.5) * 0.0625) == (i, j)
    # The authors' own metadata agrees with the decoding.
    assert set(np.unique(labels)) == set(am.meta["present_ids"])
    assert (m.c_min, m.c_max) == (30.0, 120.0)


def test_map_112_start_goal_and_meta(maps_dir):
    am = load_authors_map(maps_dir / "map_112.png")
    assert am.start == (0.5, 0.5) and am.goal == (39.5, 29.5)
    assert am.grid.traversable[am.grid.cell_of(*am.start)]
    assert am.grid.traversable[am.grid.cell_of(*am.goal)]
    meta = am.meta
    assert meta["optimal_rrt_rov_path_cost"] == 2459.78
    assert meta["optimal_prm_rov_path_cost"] == 2692.22
    assert meta["native_resolution"] == 0.0625 and meta["scale"] == 1.0
    assert meta["name"] == "map_112" and meta["resolution"] == [640, 480]
    assert meta["yaml_path"].endswith("cfg/map_112.yaml")


def test_map_112_at_the_papers_resolution(maps_dir):
    am = load_authors_map(maps_dir / "map_112.png", resolution=0.5)
    assert am.grid.resolution == 0.5 and am.grid.bounds == (0.0, 0.0, 320.0, 240.0)
    assert am.start == (4.0, 4.0) and am.goal == (316.0, 236.0)  # x8
    assert am.meta["scale"] == 8.0
    assert am.grid.cell_of(*am.start) == (8, 8)  # the same cell as at 0.0625
    same = load_map(maps_dir / "map_112.png", resolution=0.5)
    assert np.array_equal(same.cost, am.grid.cost) and same.resolution == 0.5


@pytest.mark.parametrize("name", ["map_102", "map_112", "map_115", "map_116", "map_122"])
def test_explorable_free_space_matches_the_authors(maps_dir, name):
    # Their explorable_free_space is the 8-connected free component of the start (m^2).
    am = load_authors_map(maps_dir / f"{name}.png")
    lab, _ = ndimage.label(am.grid.traversable, np.ones((3, 3)))
    comp = lab == lab[am.grid.cell_of(*am.start)]
    assert comp.sum() * 0.0625**2 == am.meta["explorable_free_space"]


def test_map_116_closed_box(maps_dir):
    am = load_authors_map(maps_dir / "map_116.png", resolution=0.5)
    assert am.meta["optimal_rrt_rov_path_cost"] == -1.0  # the authors' "infeasible"
    assert am.start == (120.0, 120.0) and am.goal == (212.5, 120.0)
    res = make_follower("grid_astar").plan(am.grid, am.start, am.goal)
    assert res.status.name == "NOT_FOUND" and math.isinf(res.cost)


def _encode(labels: np.ndarray) -> np.ndarray:
    lab = np.asarray(labels)
    return np.stack([(lab // 225) * 17, ((lab % 225) // 15) * 17, (lab % 15) * 17], axis=-1)


def test_synthetic_label_png_with_and_without_yaml(tmp_path):
    labels = np.array([[0, 30, 3599], [1, 240, 3375]])
    Image.fromarray(_encode(labels).astype(np.uint8)).save(tmp_path / "s.png")
    m = load_map(tmp_path / "s.png")
    assert m.resolution == 0.0625  # no YAML: the authors' native resolution
    assert np.array_equal(m.traversable, [[False, True, False], [True, True, True]])
    assert m.cost[0, 1] == 30 and m.cost[1, 0] == 1 and m.cost[1, 2] == 3375
    with pytest.raises(MapError, match="no YAML with start/goal found"):
        load_authors_map(tmp_path / "s.png")
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "s.yaml").write_text(
        "resolution: [3, 2]\t #[px]\nwidth: 1.5\t #[m]\nheight: 1.0\n"
        "start_location: [0.25, 0.75]\ngoal_location: [1.25, 0.25]\n"
    )
    am = load_authors_map(tmp_path / "s.png", resolution=1.0)
    assert am.meta["native_resolution"] == 0.5 and am.grid.resolution == 1.0
    assert am.start == (0.5, 1.5) and am.goal == (2.5, 0.5)
    (tmp_path / "cfg" / "s.yaml").write_text("resolution: [4, 2]\nwidth: 2.0\n")
    with pytest.raises(MapError, match=r"s\.yaml: resolution \[4, 2\] px does not match"):
        load_map(tmp_path / "s.png")


# -- MovingAI ---------------------------------------------------------------------------
def test_movingai_symbols_crlf_and_coordinates(tmp_path):
    p = tmp_path / "t.map"
    p.write_bytes(b"type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n.G@T\r\nSOW.\r\n")
    m = load_map(p)
    assert m.shape == (2, 4) and m.resolution == 1.0 and m.origin == (0.0, 0.0)
    # Row 0 = first line; MovingAI (x, y) = (column, row) has centre (x + 0.5, y + 0.5).
    assert np.array_equal(m.traversable, [[True, True, False, False], [True, False, False, True]])
    assert m.traversable[m.cell_of(3.5, 1.5)] and np.all(m.cost[m.traversable] == 1.0)
    assert load_map(p, resolution=0.25).bounds == (0.0, 0.0, 1.0, 0.5)


def test_movingai_benchmark_files(shared_data):
    d = shared_data / "movingai"
    arena = load_map(d / "arena2.map")
    assert arena.shape == (209, 281)
    scen = read_movingai_scen(d / "arena2.map.scen")
    assert len(scen) == 910
    assert scen[0] == ((99, 159), (101, 162), 3.82842712)
    assert all(arena.traversable[y, x] and arena.traversable[gy, gx]
               for (x, y), (gx, gy), _ in scen)
    maze = load_map(d / "maze512-1-0.map")
    assert maze.shape == (512, 512) and 0.4 < maze.traversable.mean() < 0.6
    assert len(read_movingai_scen(d / "maze512-1-0.map.scen")) == 12120


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", "truncated: header says 3 rows, found 2"),
        ("type octile\nheight 1\nwidth 3\nmap\n..\n", "map row 0 has 2 characters"),
        ("type octile\nheight 1\nwidth 2\nmap\n.x\n", "unknown terrain symbol 'x' at row 0"),
        ("type octile\nheight 1\nmap\n..\n", "MovingAI header lacks 'width'"),
        ("type octile\nheight one\nwidth 2\nmap\n..\n", "non-integer height/width"),
        ("type octile\nheight 1\nwidth 2\n", "no 'map' line after the header"),
        ("type octile\nheight 1\nwidth 2\nmap\n..\n..\n", "non-empty line(s) after the 1 map rows"),
    ],
)
def test_bad_movingai_maps(tmp_path, content, needle):
    p = tmp_path / "bad.map"
    p.write_text(content)
    with pytest.raises(MapError) as e:
        load_map(p)
    assert str(e.value).startswith(str(p)) and needle in str(e.value)


def test_bad_scenario_file(tmp_path):
    p = tmp_path / "s.scen"
    p.write_text("version 1\n0\tx.map\t2\t2\t0\t0\t1\n")
    with pytest.raises(MapError, match="line 2: expected 9 fields, got 7"):
        read_movingai_scen(p)


# -- npz --------------------------------------------------------------------------------
def test_npz_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    t = rng.random((5, 7)) > 0.3
    m = GridMap(rng.uniform(1, 4, (5, 7)), t, resolution=0.3, origin=(-2.0, 5.5))
    save_npz(tmp_path / "m.npz", m, start=(1.0, 2.0), goal=np.array([0.5, 6.0]))
    back = load_map(tmp_path / "m.npz")
    assert back.same_geometry(m)
    assert np.array_equal(back.cost, m.cost) and np.array_equal(back.traversable, t)
    with np.load(tmp_path / "m.npz") as z:
        assert np.array_equal(z["start"], [1.0, 2.0]) and np.array_equal(z["goal"], [0.5, 6.0])
    assert load_map(tmp_path / "m.npz", resolution=1.0).resolution == 1.0


def test_npz_minimal_and_bad_contents(tmp_path):
    np.savez(tmp_path / "a.npz", cost=np.array([[1.0, np.inf]]), resolution=2.0)
    m = load_map(tmp_path / "a.npz")  # no mask: inf marks the blocked cell
    assert np.array_equal(m.traversable, [[True, False]]) and m.origin == (0.0, 0.0)
    np.savez(tmp_path / "b.npz", cost=np.ones((2, 2)))
    with pytest.raises(MapError, match=r"b\.npz: missing scalar 'resolution'"):
        load_map(tmp_path / "b.npz")
    np.savez(tmp_path / "c.npz", costs=np.ones((2, 2)), resolution=1.0)
    with pytest.raises(MapError, match=r"c\.npz: missing array 'cost' \(has: costs, resolution\)"):
        load_map(tmp_path / "c.npz")
    np.savez(tmp_path / "d.npz", cost=np.array([[1.0, np.nan]]), resolution=1.0)
    with pytest.raises(MapError, match=r"d\.npz: cost must be finite .* cell \[0, 1\] has nan"):
        load_map(tmp_path / "d.npz")
    np.savez(tmp_path / "e.npz", cost=np.ones((2, 2)), resolution=1.0, origin=[1.0, 2.0, 3.0])
    with pytest.raises(MapError, match=r"'origin' must hold \(x, y\), got 3 values"):
        load_map(tmp_path / "e.npz")


def test_save_npz_rejects_bad_extras(tmp_path):
    m = GridMap(np.ones((2, 2)))
    with pytest.raises(MapError, match="extra array name 'cost' is reserved"):
        save_npz(tmp_path / "x.npz", m, cost=np.ones(2))
    with pytest.raises(MapError, match="extra array 'meta' is not numeric"):
        save_npz(tmp_path / "x.npz", m, meta={"a": 1})
    with pytest.raises(MapError, match="needs a GridMap, got ndarray"):
        save_npz(tmp_path / "x.npz", np.ones((2, 2)))


# -- bad files: each names the file and the problem -------------------------------------
def _corrupt_png(d: Path) -> Path:
    p = d / "c.png"
    p.write_bytes(b"\x89PNG\r\n\x1a\n" + b"garbage" * 10)
    return p


def _write(d: Path, name: str, text: str | bytes) -> Path:
    p = d / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return p


ROS_OK = "resolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda d: d / "missing.png", "missing.png: no such file"),
        (lambda d: d / "missing.yaml", "missing.yaml: no such file"),
        (lambda d: _write(d, "e.png", b""), "e.png: file is empty"),
        (lambda d: _write(d, "e.map", b""), "e.map: file is empty"),
        (_corrupt_png, "c.png: cannot read image (corrupt or unsupported)"),
        (lambda d: _write(d, "t.png", b"not an image at all"), "t.png: cannot read image"),
        (lambda d: _write(d, "n.yaml", ROS_OK), "n.yaml: missing key 'image'"),
        (lambda d: _write(d, "b.yaml", "image: x.pgm\nmode: fancy\n" + ROS_OK),
         "b.yaml: key 'mode' must be 'trinary', 'scale' or 'raw', got 'fancy'"),
        (lambda d: _write(d, "i.yaml", "image: nothere.pgm\n" + ROS_OK),
         "nothere.pgm: no such file"),
        (lambda d: _write(d, "r.yaml", "image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\n"),
         "r.yaml: key 'resolution' must be > 0"),
        (lambda d: _write(d, "o.yaml", "image: x.pgm\nresolution: 1\norigin: [0]\n"),
         "o.yaml: key 'origin' must be [x, y, yaw] numbers"),
        (lambda d: _write(d, "th.yaml", "image: x.pgm\n" + ROS_OK.replace("0.196", "0.9")),
         "th.yaml: free_thresh 0.9 exceeds occupied_thresh 0.65"),
        (lambda d: _write(d, "q.yaml", "image: x.pgm\n" + ROS_OK.replace("0.65", "'high'")),
         "q.yaml: key 'occupied_thresh' must be a finite number, got 'high'"),
        (lambda d: _write(d, "y.yaml", "image: [unclosed\n"), "y.yaml: corrupt YAML"),
        (lambda d: _write(d, "l.yaml", "- a\n- b\n"), "l.yaml: YAML must be a mapping of keys"),
        (lambda d: _write(d, "a.yaml", "start_location: [1, 2]\nwidth: 40\n"),
         "missing key 'image' (this looks like an authors' map config: load the PNG instead)"),
        (lambda d: _write(d, "m.tif", b"II*\x00"), "m.tif: unknown map format '.tif'"),
        (lambda d: _write(d, "noext", b"x"), "unknown map format '(no extension)'"),
        (lambda d: _write(d, "z.npz", b"PK\x03\x04 broken"), "z.npz: cannot read .npz"),
        (lambda d: _write(d, "u.map", b"type octile\nheight 1\nwidth 1\nmap\n\xff\n"),
         "u.map: cannot read MovingAI map"),
    ],
)
def test_bad_files_raise_map_error_naming_the_problem(tmp_path, make, needle):
    path = make(tmp_path)
    with pytest.raises(MapError) as e:
        load_map(path)
    msg = str(e.value)
    assert needle in msg
    assert "\n" not in msg
    assert isinstance(e.value, ValueError)


def test_directory_named_like_a_map(tmp_path):
    d = tmp_path / "dir.map"
    d.mkdir()
    with pytest.raises(MapError, match=r"dir\.map: is not a regular file"):
        load_map(d)


def test_truncated_png_and_unexpected_options(tmp_path, maps_dir):
    data = (maps_dir / "map_112.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(MapError, match=r"cut\.png: cannot read image"):
        load_map(tmp_path / "cut.png")
    with pytest.raises(MapError, match=r"unexpected option\(s\) negate for a \.png map"):
        load_map(maps_dir / "map_112.png", negate=1)
