"""``scoutplan.maps.data``: the shipped registry, and the real pooch download code against a
local HTTP server on 127.0.0.1 that serves ../shared/data's maps (one copy intact, one
with a tampered file)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from scoutplan.maps import data

SHARED_MAPS = ("map_102", "map_112", "map_115", "map_116", "map_122")


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def test_registry_is_the_shared_one(maps_dir: Path):
    shipped = data.registry()
    lines = (maps_dir / "registry.txt").read_text(encoding="utf-8").splitlines()
    expected = dict(ln.split() for ln in lines if ln.strip() and not ln.startswith("#"))
    assert shipped == expected
    assert len(data.map_names()) == 10
    # the shared copies are the registered files
    for name in SHARED_MAPS:
        for f in data.files_of([name]):
            assert hashlib.sha256((maps_dir / f).read_bytes()).hexdigest() == shipped[f]


def test_names_and_urls(monkeypatch: pytest.MonkeyPatch):
    assert data.files_of(["map_112"]) == ["map_112.png", "cfg/map_112.yaml",
                                          "cfg/map_112_bounds.yaml"]
    assert data.files_of(["cfg/map_112.yaml", "map_112"])[0] == "cfg/map_112.yaml"
    with pytest.raises(data.DataError, match="did you mean 'map_112'"):
        data.files_of(["mapp_112"])
    monkeypatch.delenv(data.DATA_URL_ENV, raising=False)
    assert data.data_url() == (
        "https://raw.githubusercontent.com/ethz-asl/scouting-ipp/"
        "d897be59df277f55782fda1348528c8cc328194e/docker/data/maps/")
    monkeypatch.setenv(data.DATA_URL_ENV, "http://mirror.example/maps")
    assert data.data_url() == "http://mirror.example/maps/"


def test_cache_folder(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):
    monkeypatch.setenv(data.CACHE_ENV, str(tmp_path / "c"))
    assert data.maps_cache_dir() == tmp_path / "c" / "scouting-ipp-maps"
    monkeypatch.delenv(data.CACHE_ENV)
    import pooch

    assert data.cache_dir() == Path(pooch.os_cache("scoutplan"))


def test_fetch_fills_the_cache(served: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path):
    monkeypatch.setenv(data.DATA_URL_ENV, served + "good/")
    monkeypatch.setenv(data.CACHE_ENV, str(tmp_path / "cache"))
    lines: list[str] = []
    got = data.fetch_maps(["map_112", "map_102"], progress=lines.append)
    folder = data.maps_cache_dir()
    assert [f.action for f in got] == ["downloaded"] * 6
    assert _files(folder) == sorted(data.files_of(["map_112", "map_102"]))
    assert all(data.verified(folder, f.name) for f in got)
    assert len(lines) == 6 and "sha256 ok" in lines[0]
    assert data.cached_map_folder("map_112") == folder
    assert data.cached_map_folder("map_115") is None
    # a second fetch downloads nothing
    again = data.fetch_maps(["map_112"])
    assert [f.action for f in again] == ["present"] * 3


def test_fetch_all_reports_what_the_server_lacks(served: str, monkeypatch: pytest.MonkeyPatch,
                                                 tmp_path: Path):
    # The shared folder holds 5 of the 10 maps: the other 15 files are HTTP 404.
    monkeypatch.setenv(data.DATA_URL_ENV, served + "good/")
    dest = tmp_path / "maps"
    with pytest.raises(data.DataError) as err:
        data.fetch_maps(dest=dest)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("15 of 30 file(s) not fetched")
    assert "HTTP 404" in msg
    assert _files(dest) == sorted(f for m in SHARED_MAPS for f in data.files_of([m]))


def test_tampered_file_is_rejected_and_not_kept(served: str, monkeypatch: pytest.MonkeyPatch,
                                                tmp_path: Path):
    monkeypatch.setenv(data.DATA_URL_ENV, served + "tampered/")
    monkeypatch.setenv(data.CACHE_ENV, str(tmp_path / "cache"))
    with pytest.raises(data.DataError, match=r"map_112\.png \(sha256 mismatch") as err:
        data.fetch_maps(["map_112.png"])
    assert "\n" not in str(err.value)
    assert not (tmp_path / "cache").exists() or _files(tmp_path / "cache") == []
    assert list(tmp_path.rglob("*")) == []  # no temporary file, no empty folder


def test_stale_file_with_wrong_hash_is_replaced_or_removed(served: str, tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch):
    dest = tmp_path / "maps"
    dest.mkdir()
    (dest / "map_112.png").write_bytes(b"not a png")
    monkeypatch.setenv(data.DATA_URL_ENV, served + "good/")
    got = data.fetch_maps(["map_112.png"], dest=dest)
    assert got[0].action == "downloaded" and data.verified(dest, "map_112.png")
    (dest / "map_112.png").write_bytes(b"not a png")
    monkeypatch.setenv(data.DATA_URL_ENV, served + "tampered/")
    with pytest.raises(data.DataError):
        data.fetch_maps(["map_112.png"], dest=dest)
    assert _files(dest) == []


def test_unreachable_server_is_one_line(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):
    import socket

    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    monkeypatch.setenv(data.DATA_URL_ENV, f"http://127.0.0.1:{port}/")
    with pytest.raises(data.DataError, match="ConnectionError") as err:
        data.fetch_maps(["cfg/map_112.yaml"], dest=tmp_path / "d")
    assert "\n" not in str(err.value)
    assert not (tmp_path / "d").exists()
