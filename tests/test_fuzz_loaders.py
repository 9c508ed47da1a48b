"""Fuzzing every map loader: random, truncated and mutated bytes, wrong dtypes, absurd
sizes. The only exceptions that may come out are our typed errors (ScoutplanError
subclasses) with a one-line message; a header that claims more cells than the limit is
refused before anything of that size is allocated."""

from __future__ import annotations

import io
import struct
import tracemalloc
import zipfile
import zlib
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tifffile
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image

from scoutplan.errors import ScoutplanError
from scoutplan.maps.io import load_authors_map, load_map
from scoutplan.scenes import load_scene

FUZZ = settings(max_examples=40, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
HUGE = 10**9  # cells claimed by the absurd headers below
ALLOC_LIMIT = 64 * 2**20  # bytes a refused absurd file may cost at most


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """One folder per module; each example overwrites the files it needs."""
    return tmp_path_factory.mktemp("fuzz")


def typed_or_fine(load: Callable[[], Any]) -> str:
    """Call ``load``; pass if it returns or raises a one-line ScoutplanError."""
    try:
        load()
    except ScoutplanError as e:
        msg = str(e)
        assert msg and "\n" not in msg, repr(msg)
        return msg
    return ""


def refused_without_allocating(load: Callable[[], Any]) -> str:
    """``load`` must raise a ScoutplanError, having allocated less than ALLOC_LIMIT."""
    tracemalloc.start()
    try:
        with pytest.raises(ScoutplanError) as e:
            load()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < ALLOC_LIMIT, f"{peak / 2**20:.0f} MiB allocated before refusing"
    assert "\n" not in str(e.value)
    return str(e.value)


def mutate(data: bytes, cut: int, flips: list[tuple[int, int]]) -> bytes:
    """``data`` truncated to ``cut`` bytes with some bytes replaced."""
    b = bytearray(data[:cut])
    for pos, val in flips:
        if b:
            b[pos % len(b)] = val
    return bytes(b)


damage = st.tuples(st.floats(0, 1), st.lists(st.tuples(st.integers(0, 10**6),
                                                        st.integers(0, 255)), max_size=4))


def damaged(data: bytes, d: tuple[float, list[tuple[int, int]]]) -> bytes:
    return mutate(data, int(d[0] * len(data)), d[1])


# -- seeds: small valid files of each format ---------------------------------------------
def label_png_bytes(h: int = 6, w: int = 8) -> bytes:
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[..., 2] = 34  # label 2 everywhere: traversable
    rgb[0, 0] = 0  # one obstacle
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG")
    return buf.getvalue()


AUTHORS_YAML = {"resolution": [8, 6], "width": 0.5, "start_location": [0.1, 0.2],
                "goal_location": [0.4, 0.3], "unknown_id": 3599, "obstacle_ids_rov": [0]}


def pgm_bytes(h: int = 5, w: int = 4) -> bytes:
    return f"P5\n{w} {h}\n255\n".encode() + bytes([254] * (h * w))


ROS_YAML = {"image": "m.pgm", "resolution": 0.1, "origin": [0.0, 0.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}

MOVINGAI = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"


def npz_bytes(**arrays: Any) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


SCENE_NPZ = dict(cost=np.ones((4, 5)), traversable=np.ones((4, 5), bool),
                 resolution=np.float64(0.5), start=np.array([0.2, 0.2]),
                 goal=np.array([2.2, 1.8]))


def tif_bytes(h: np.ndarray) -> bytes:
    buf = io.BytesIO()
    tifffile.imwrite(buf, h, extratags=[(33550, "d", 3, (1.0, 1.0, 0.0), False)])
    return buf.getvalue()


def write(path: Path, data: bytes | str) -> Path:
    if isinstance(data, str):
        data = data.encode()
    path.write_bytes(data)
    return path


def test_the_seeds_are_valid(work):
    """The unharmed seed files load, so that damage to them is what the fuzzing tests."""
    d = work / "seeds"
    (d / "cfg").mkdir(parents=True)
    write(d / "a.png", label_png_bytes())
    write(d / "cfg" / "a.yaml", yaml.safe_dump(AUTHORS_YAML))
    assert load_authors_map(d / "a.png").grid.shape == (6, 8)
    write(d / "m.pgm", pgm_bytes())
    write(d / "m.yaml", yaml.safe_dump(ROS_YAML))
    assert load_map(d / "m.yaml").shape == (5, 4)
    assert load_map(write(d / "x.map", MOVINGAI)).shape == (3, 4)
    assert load_map(write(d / "x.npz", npz_bytes(**SCENE_NPZ))).shape == (4, 5)
    assert load_scene(f"file:{d / 'x.npz'}").grid.shape == (4, 5)
    write(d / "h.tif", tif_bytes(np.zeros((6, 7))))
    assert load_scene(f"dem:{d / 'h.tif'}").grid.shape == (6, 7)
    write(d / "h.npz", npz_bytes(height=np.zeros((6, 7)), resolution=np.float64(1.0)))
    assert load_scene(f"dem:{d / 'h.npz'}").grid.shape == (6, 7)


# -- random and damaged bytes ------------------------------------------------------------
EXTENSIONS = [".png", ".yaml", ".map", ".npz"]


@FUZZ
@given(data=st.binary(max_size=600), ext=st.sampled_from(EXTENSIONS))
def test_random_bytes_give_typed_errors(work, data, ext):
    typed_or_fine(lambda: load_map(write(work / f"r{ext}", data)))


@FUZZ
@given(data=st.binary(max_size=600),
       kind=st.sampled_from(["file:{}.npz", "dem:{}.npz", "dem:{}.tif", "dem:{}.npy?cell=1",
                             "ros:{}.yaml"]))
def test_random_bytes_as_scenes_give_typed_errors(work, data, kind):
    stem = work / "rs"
    path = Path(kind.format(stem).split(":", 1)[1].split("?")[0])
    write(path, data)
    typed_or_fine(lambda: load_scene(kind.format(stem)))


@FUZZ
@given(png=damage, yml=damage)
def test_damaged_authors_map(work, png, yml):
    d = work / "authors"
    (d / "cfg").mkdir(parents=True, exist_ok=True)
    write(d / "a.png", damaged(label_png_bytes(), png))
    write(d / "cfg" / "a.yaml", damaged(yaml.safe_dump(AUTHORS_YAML).encode(), yml))
    typed_or_fine(lambda: load_authors_map(d / "a.png"))
    typed_or_fine(lambda: load_map(d / "a.png"))


@FUZZ
@given(pgm=damage, yml=damage)
def test_damaged_ros_map(work, pgm, yml):
    d = work / "ros"
    d.mkdir(exist_ok=True)
    write(d / "m.pgm", damaged(pgm_bytes(), pgm))
    write(d / "m.yaml", damaged(yaml.safe_dump(ROS_YAML).encode(), yml))
    typed_or_fine(lambda: load_map(d / "m.yaml"))
    typed_or_fine(lambda: load_scene(f"ros:{d / 'm.yaml'}"))


@FUZZ
@given(d=damage)
def test_damaged_movingai_map(work, d):
    typed_or_fine(lambda: load_map(write(work / "d.map", damaged(MOVINGAI.encode(), d))))


@FUZZ
@given(d=damage)
def test_damaged_npz(work, d):
    path = write(work / "d.npz", damaged(npz_bytes(**SCENE_NPZ), d))
    typed_or_fine(lambda: load_map(path))
    typed_or_fine(lambda: load_scene(f"file:{path}"))


@FUZZ
@given(d=damage, fmt=st.sampled_from(["tif", "npz", "npy"]))
def test_damaged_dem(work, d, fmt):
    h = np.linspace(0, 3, 42).reshape(6, 7)
    data = {"tif": lambda: tif_bytes(h),
            "npz": lambda: npz_bytes(height=h, resolution=np.float64(1.0)),
            "npy": lambda: _npy_bytes(h)}[fmt]()
    path = write(work / f"d.{fmt}", damaged(data, d))
    typed_or_fine(lambda: load_scene(f"dem:{path}?cell=1" if fmt == "npy" else f"dem:{path}"))


def _npy_bytes(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a)
    return buf.getvalue()


# -- well-formed files with the wrong contents -------------------------------------------
dtypes = st.one_of(hnp.scalar_dtypes(), hnp.byte_string_dtypes(), hnp.unicode_string_dtypes(),
                   st.just(np.dtype([("a", "f8"), ("b", "i4")])))
odd_arrays = st.one_of(
    hnp.arrays(dtypes, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5)),
    st.builds(lambda v: np.array(v, dtype=object), st.lists(st.integers(), max_size=3)),
)


@FUZZ
@given(key=st.sampled_from(["cost", "traversable", "resolution", "origin", "start", "goal"]),
       value=odd_arrays)
def test_npz_arrays_of_wrong_dtype_and_shape(work, key, value):
    path = work / "w.npz"
    arrays = {**SCENE_NPZ, key: value}
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # object arrays are pickled: the loaders must refuse them
    write(path, buf.getvalue())
    typed_or_fine(lambda: load_map(path))
    typed_or_fine(lambda: load_scene(f"file:{path}"))


@FUZZ
@given(key=st.sampled_from(["height", "resolution"]), value=odd_arrays)
def test_dem_npz_arrays_of_wrong_dtype_and_shape(work, key, value):
    arrays = {"height": np.zeros((6, 7)), "resolution": np.float64(1.0), key: value}
    path = write(work / "w.npz", npz_bytes(**arrays))
    typed_or_fine(lambda: load_scene(f"dem:{path}"))


# Arrays tifffile writes as a real TIFF: every dtype it takes (complex too, which is no
# height), 1 to 3 dimensions of 1 to 5 (it cannot write empty sides, nor a bool array of
# one element); random values, or flat ground (which loads wherever dtype and shape do).
tif_dtypes = st.sampled_from([np.dtype(t) for t in ("?", "u1", "i1", "u2", "i2", "u4", "i4",
                                                      "u8", "i8", "f2", "f4", "f8", "c8",
                                                      "c16")])
tif_arrays = st.tuples(
    tif_dtypes, hnp.array_shapes(min_dims=1, max_dims=3, min_side=1, max_side=5)
).filter(lambda ds: not (ds[0].kind == "b" and ds[1] == (1,))).flatmap(
    lambda ds: st.one_of(hnp.arrays(*ds), st.just(np.zeros(ds[1], ds[0]))))


def _tif_problems(data: bytes) -> tuple[set[str], tuple[int, ...]]:
    """What is wrong with the dtype and shape of the TIFF's first page as tifffile reads
    it (the page the loader takes), by the loader's documented rules: the words a refusal
    names it with; and the page's shape."""
    with tifffile.TiffFile(io.BytesIO(data)) as tif:
        page = tif.pages[0]
        shape, kind = tuple(page.shape), np.dtype(page.dtype).kind
    problems = set()
    if len(shape) != 2 or min(shape) < 2:  # one band of at least 2 x 2 heights
        problems.add("shape")
    if kind not in "biuf":
        problems.add("must be numbers")
    return problems, shape


# tifffile warns that it will lay out 3-D arrays otherwise one day; _tif_problems reads the
# layout it wrote, so the test holds either way.
@pytest.mark.filterwarnings("ignore:.*are stored as RGB:DeprecationWarning")
def test_dem_tif_of_wrong_dtype_and_shape(work):
    """Every example is a real TIFF (written by tifffile) that reaches the loader. A page
    of the wrong dtype or shape is refused, naming the problem; any other page loads in
    its shape, or is refused for its terrain (NaN heights, nothing traversable), never
    for its dtype or shape."""
    outcomes: Counter[str] = Counter()

    @FUZZ
    @given(value=tif_arrays)
    def run(value):
        data = tif_bytes(value)
        problems, shape = _tif_problems(data)
        path = write(work / "w.tif", data)
        msg = typed_or_fine(lambda: load_scene(f"dem:{path}"))
        if problems:
            assert any(p in msg for p in problems), (value.dtype, shape, msg)
            outcome = "refused: " + " & ".join(sorted(problems))
        elif msg:
            assert "shape" not in msg and "must be numbers" not in msg, (value.dtype, msg)
            outcome = "refused: terrain"
        else:
            assert load_scene(f"dem:{path}").grid.shape == shape
            outcome = "loaded"
        event(outcome)  # the mix shows with --hypothesis-show-statistics
        outcomes[outcome] += 1

    run()
    # Every example ran the loader (none is skipped as unwritable any more).
    assert sum(outcomes.values()) >= 20, outcomes


yaml_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
              st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8)),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=5), inner, max_size=3)),
    max_leaves=8)


@FUZZ
@given(key=st.sampled_from(sorted(ROS_YAML) + ["mode"]), value=yaml_values)
def test_ros_yaml_with_odd_values(work, key, value):
    d = work / "rosv"
    d.mkdir(exist_ok=True)
    write(d / "m.pgm", pgm_bytes())
    write(d / "m.yaml", yaml.safe_dump({**ROS_YAML, key: value}))
    typed_or_fine(lambda: load_map(d / "m.yaml"))


@FUZZ
@given(key=st.sampled_from(sorted(AUTHORS_YAML) + ["height"]), value=yaml_values)
def test_authors_yaml_with_odd_values(work, key, value):
    d = work / "authv"
    (d / "cfg").mkdir(parents=True, exist_ok=True)
    write(d / "a.png", label_png_bytes())
    write(d / "cfg" / "a.yaml", yaml.safe_dump({**AUTHORS_YAML, key: value}))
    typed_or_fine(lambda: load_authors_map(d / "a.png"))


@FUZZ
@given(mode=st.sampled_from(["1", "L", "LA", "P", "I", "I;16", "F", "RGB", "RGBA", "CMYK",
                             "YCbCr", "HSV"]),
       fmt=st.sampled_from(["PNG", "TIFF", "BMP", "PPM"]), h=st.integers(1, 5),
       w=st.integers(1, 5))
def test_images_of_every_mode(work, mode, fmt, h, w):
    try:
        img = Image.new(mode, (w, h))
        buf = io.BytesIO()
        img.save(buf, format=fmt)
    except (OSError, ValueError, KeyError):
        return  # Pillow cannot write this mode in this format
    d = work / "modes"
    (d / "cfg").mkdir(parents=True, exist_ok=True)
    write(d / "a.png", buf.getvalue())
    write(d / "m.pgm", buf.getvalue())
    write(d / "m.yaml", yaml.safe_dump(ROS_YAML))
    typed_or_fine(lambda: load_map(d / "a.png"))
    typed_or_fine(lambda: load_map(d / "m.yaml"))


@FUZZ
@given(header=st.dictionaries(st.sampled_from(["type", "height", "width"]),
                              st.one_of(st.integers(-5, 10**12).map(str), st.text(max_size=6)),
                              max_size=3),
       rows=st.lists(st.text(alphabet=".@GSTWO x\t", max_size=6), max_size=6))
def test_movingai_headers_and_rows(work, header, rows):
    text = "".join(f"{k} {v}\n" for k, v in header.items()) + "map\n" + "\n".join(rows)
    typed_or_fine(lambda: load_map(write(work / "h.map", text)))


@FUZZ
@given(opts=st.dictionaries(st.sampled_from(["cell", "resolution", "max_slope", "scale",
                                              "cost_ratio", "start", "goal"]),
                            st.sampled_from(["1e-9", "1e-5", "0.001", "1e9", "1e300", "0",
                                             "-1", "nan", "inf", "5,5", "x"]), max_size=3))
def test_dem_options_cannot_ask_for_an_absurd_grid(work, opts, monkeypatch):
    # A low limit, so that "absurd" is cheap to reach: 0.001 m cells of a 5 x 6 m DEM
    # would be 30 million cells (under the default limit, and gigabytes of arrays).
    monkeypatch.setenv("SCOUTPLAN_MAX_CELLS", "100000")
    path = write(work / "o.npz", npz_bytes(height=np.linspace(0, 2, 30).reshape(5, 6),
                                           resolution=np.float64(1.0)))
    query = "&".join(f"{k}={v}" for k, v in opts.items())
    tracemalloc.start()
    try:
        typed_or_fine(lambda: load_scene(f"dem:{path}" + (f"?{query}" if query else "")))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < ALLOC_LIMIT


# -- absurd sizes: refused before allocating ---------------------------------------------
def png_claiming(w: int, h: int, colour_type: int = 2) -> bytes:
    """A PNG whose header says ``w`` x ``h`` pixels, with a few bytes of image data."""
    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + \
            struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 8, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + \
        chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b"")


def npy_header_claiming(shape: tuple[int, ...], dtype: str = "<f8") -> bytes:
    header = repr({"descr": dtype, "fortran_order": False, "shape": shape}).encode()
    header += b" " * (63 - (len(header) + 10) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header + b"\x00" * 64


def npz_claiming(shape: tuple[int, ...], names=("cost",), extra=SCENE_NPZ,
                 compress=False) -> bytes:
    buf = io.BytesIO()
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(buf, "w", method) as z:
        for k, v in extra.items():
            if k not in names:
                z.writestr(f"{k}.npy", _npy_bytes(np.asarray(v)))
        for k in names:
            z.writestr(f"{k}.npy", npy_header_claiming(shape))
    return buf.getvalue()


def tif_claiming(w: int, h: int) -> bytes:
    """A little-endian TIFF whose one strip claims ``w`` x ``h`` float64 samples."""
    entries = [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 1, 64), (259, 3, 1, 1),
               (262, 3, 1, 1), (273, 4, 1, 8 + 2 + 12 * 9 + 4), (277, 3, 1, 1),
               (279, 4, 1, 64), (339, 3, 1, 3)]
    ifd = struct.pack("<H", len(entries))
    for tag, typ, count, value in entries:
        ifd += struct.pack("<HHI", tag, typ, count) + (
            struct.pack("<HH", value, 0) if typ == 3 else struct.pack("<I", value))
    return b"II*\x00" + struct.pack("<I", 8) + ifd + struct.pack("<I", 0) + b"\x00" * 64


side = int(HUGE**0.5) + 1


@pytest.mark.parametrize("case", ["png", "png_grey", "pgm", "ros_png", "movingai", "npz",
                                  "npz_deflated", "npz_traversable", "file_scene", "dem_npz",
                                  "dem_npy", "dem_tif"])
def test_absurd_sizes_are_refused_before_allocating(work, case):
    d = work / f"absurd_{case}"
    (d / "cfg").mkdir(parents=True)
    if case in ("png", "png_grey"):
        write(d / "a.png", png_claiming(side, side, 2 if case == "png" else 0))
        write(d / "cfg" / "a.yaml", yaml.safe_dump({**AUTHORS_YAML,
                                                    "resolution": [side, side]}))
        msg = refused_without_allocating(lambda: load_authors_map(d / "a.png"))
        refused_without_allocating(lambda: load_map(d / "a.png"))
    elif case in ("pgm", "ros_png"):
        image = "m.pgm" if case == "pgm" else "m.png"
        data = f"P5\n{side} {side}\n255\n".encode() + b"\xfe" * 64 if case == "pgm" \
            else png_claiming(side, side, 0)
        write(d / image, data)
        write(d / "m.yaml", yaml.safe_dump({**ROS_YAML, "image": image}))
        msg = refused_without_allocating(lambda: load_map(d / "m.yaml"))
    elif case == "movingai":
        rows = "\n".join("." * 8 for _ in range(4))
        write(d / "m.map", f"type octile\nheight {side}\nwidth {side}\nmap\n{rows}\n")
        msg = refused_without_allocating(lambda: load_map(d / "m.map"))
    elif case in ("npz", "npz_deflated", "npz_traversable", "file_scene"):
        names = ("traversable",) if case == "npz_traversable" else ("cost",)
        write(d / "m.npz", npz_claiming((side, side), names, compress=case == "npz_deflated"))
        msg = refused_without_allocating(lambda: load_map(d / "m.npz"))
        if case == "file_scene":
            msg = refused_without_allocating(lambda: load_scene(f"file:{d / 'm.npz'}"))
    elif case == "dem_npz":
        write(d / "h.npz", npz_claiming((side, side), ("height",),
                                        extra={"resolution": np.float64(1.0)}))
        msg = refused_without_allocating(lambda: load_scene(f"dem:{d / 'h.npz'}"))
    elif case == "dem_npy":
        write(d / "h.npy", npy_header_claiming((side, side)))
        msg = refused_without_allocating(lambda: load_scene(f"dem:{d / 'h.npy'}?cell=1"))
    else:
        write(d / "h.tif", tif_claiming(side, side))
        msg = refused_without_allocating(lambda: load_scene(f"dem:{d / 'h.tif'}"))
    assert "cells" in msg or "too large" in msg, msg


NASTY_YAML = [
    "resolution: 2001-13-45\n",  # PyYAML raises ValueError on an impossible date
    "resolution: " + "[" * 3000 + "]" * 3000 + "\n",  # RecursionError in the composer
    "resolution: !!float abc\n",  # ValueError from an explicit tag
    "resolution: !!int 1e5\n",
    "resolution: !!python/object:os.system x\n",  # refused by safe_load
    "a: &x [1]\nb: *y\n",  # undefined alias
    "a: &a [1, 1]\nb: &b [*a, *a]\nc: &c [*b, *b]\nd: &d [*c, *c]\nresolution: [*d, *d]\n",
    "\t\tresolution:\t[8, 6]\n",
    "resolution: [8, 6]\nresolution: [8, 6]\n",
    "? [1, 2]\n: 3\n",  # a mapping with a list as key
    "\ufeffimage: m.pgm\n",
    "\x00\x01\x02",
]


@pytest.mark.parametrize("text", NASTY_YAML)
def test_nasty_yaml_texts(work, text):
    d = work / "nasty"
    (d / "cfg").mkdir(parents=True, exist_ok=True)
    write(d / "a.png", label_png_bytes())
    write(d / "m.pgm", pgm_bytes())
    write(d / "cfg" / "a.yaml", text)
    write(d / "m.yaml", text)
    typed_or_fine(lambda: load_authors_map(d / "a.png"))
    typed_or_fine(lambda: load_map(d / "m.yaml"))
    typed_or_fine(lambda: load_scene(f"ros:{d / 'm.yaml'}"))
