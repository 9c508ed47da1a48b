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

import os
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
