"""Shared fixtures (the external data folder ../shared/data beside the checkout) and the
hypothesis profiles.

Hypothesis profiles, chosen by the environment variable ``HYPOTHESIS_PROFILE``:

``dev`` (the default, for local runs)
    Random exploration: new examples on every run (failures are saved in
    ``.hypothesis/`` and replayed first next time).
``ci`` (what ``.ci/run`` sets)
    Deterministic: ``derandomize=True`` draws the same examples on every run and machine,
    no example database, a fixed number of examples (a test's own ``max_examples``, else
    100).

Both have no deadline and no "too slow" health check: wall-clock limits fail at random
on a loaded machine.
"""

from __future__ import annotations

import functools
import http.server
import os
import shutil
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "dev", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile(
    "ci", derandomize=True, database=None, max_examples=100, deadline=None,
    print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path of ../shared/data; the test is skipped (with the reason) when it is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"external data folder {SHARED_DATA} is absent")
    return SHARED_DATA


@pytest.fixture(scope="session")
def maps_dir(shared_data: Path) -> Path:
    """The authors' label maps (scouting-ipp-maps)."""
    return shared_data / "scouting-ipp-maps"


@pytest.fixture(scope="session", autouse=True)
def _private_data_cache(tmp_path_factory: pytest.TempPathFactory):
    """Every test sees an empty data cache of its own and no download mirror or maps
    folder from the environment, so no result depends on what this machine has cached."""
    import os

    saved = {k: os.environ.get(k) for k in ("SCOUTPLAN_CACHE", "SCOUTPLAN_DATA_URL",
                                            "SCOUTPLAN_MAPS")}
    os.environ["SCOUTPLAN_CACHE"] = str(tmp_path_factory.mktemp("scoutplan-cache"))
    os.environ.pop("SCOUTPLAN_DATA_URL", None)
    os.environ.pop("SCOUTPLAN_MAPS", None)
    yield
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:  # noqa: A002
        pass  # no request lines in the test output


@pytest.fixture(scope="session")
def served(tmp_path_factory: pytest.TempPathFactory, maps_dir: Path) -> Iterator[str]:
    """``http://127.0.0.1:PORT/`` (a random free port) serving ``good/`` (a copy of the
    shared maps) and ``tampered/`` (the same with one byte of map_112.png changed)."""
    root = tmp_path_factory.mktemp("served")
    shutil.copytree(maps_dir, root / "good")
    shutil.copytree(maps_dir, root / "tampered")
    png = root / "tampered" / "map_112.png"
    png.chmod(0o644)
    raw = bytearray(png.read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    png.write_bytes(bytes(raw))
    handler = functools.partial(_QuietHandler, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


@pytest.fixture()
def worker_sandbox(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """For the supervised-worker tests: the misbehaving plugins (tests/plugins) importable
    here and in child processes, temporary files in a fresh folder of this test (so that
    anything a killed worker leaves behind is seen), and a short TERM-to-KILL grace."""
    import tempfile

    from scoutplan.runs import workers

    d = tmp_path / "tmp"
    d.mkdir()
    monkeypatch.setenv("TMPDIR", str(d))
    monkeypatch.setattr(tempfile, "tempdir", str(d))
    monkeypatch.syspath_prepend(str(REPO / "tests" / "plugins"))
    monkeypatch.setattr(workers, "GRACE_S", 1.0)
    return d
