"""Scout options c_min, c_max, opt_rtol: impossible values are refused with one line, and
a c_min above the map's cheapest cell is caught when such a cell is revealed."""

from __future__ import annotations

import math

import numpy as np
import pytest

import scoutplan as sp
from scoutplan.cli import main

TINY = "mars:2?size=64x48&resolution=2"


@pytest.mark.parametrize("options, fragment", [
    ({"c_min": 0}, "c_min must be a finite number > 0"),
    ({"c_min": -1}, "c_min must be a finite number > 0"),
    ({"c_min": math.nan}, "c_min must be a finite number > 0"),
    ({"c_min": True}, "c_min must be a finite number > 0"),
    ({"c_max": 0.0}, "c_max must be a finite number > 0"),
    ({"c_max": math.inf}, "c_max must be a finite number > 0"),
    ({"c_min": 40.0, "c_max": 30.0}, "c_max (30.0) must be >= c_min (40.0)"),
    ({"opt_rtol": -0.1}, "opt_rtol must be a number in [0, 1)"),
    ({"opt_rtol": 1.0}, "opt_rtol must be a number in [0, 1)"),
    ({"opt_rtol": math.nan}, "opt_rtol must be a number in [0, 1)"),
    ({"opt_rtol": "tight"}, "opt_rtol must be a number in [0, 1)"),
])
def test_impossible_values_are_refused(options, fragment):
    with pytest.raises(sp.PlanningError) as e:
        sp.make_config(**options)
    assert fragment in str(e.value) and "\n" not in str(e.value)


def _two_soil_scene() -> sp.Scene:
    """20x20 cells at 1 m: cost 2 everywhere but a cheap strip (cost 1) at x in [10, 12)."""
    cost = np.full((20, 20), 2.0)
    cost[:, 10:12] = 1.0
    grid = sp.GridMap(cost, resolution=1.0)
    return sp.Scene("two-soil", grid, grid.cell_center(1, 1), grid.cell_center(18, 18))


def test_c_max_below_c_min_of_the_map_is_refused():
    scene = _two_soil_scene()  # true c_min = 1
    with pytest.raises(sp.PlanningError, match="below c_min"):
        sp.scout(scene, c_max=0.5, altitude=4.0)


def test_a_revealed_cell_cheaper_than_c_min_is_named():
    scene = _two_soil_scene()
    with pytest.raises(sp.CostBoundError) as e:
        sp.scout(scene, c_min=1.5, altitude=4.0)
    msg = str(e.value)
    assert "costs 1, below c_min = 1.5" in msg and "\n" not in msg
    i, j = (int(v) for v in msg.split("cell (")[1].split(")")[0].split(", "))
    assert scene.grid.cost[i, j] == 1.0  # the cell it names is one of the cheap strip


def test_the_true_c_min_and_a_lower_one_are_fine():
    scene = _two_soil_scene()
    exact = sp.scout(scene, altitude=4.0)
    lower = sp.scout(scene, c_min=0.5, altitude=4.0)
    assert exact.status.name == lower.status.name == "OPTIMAL"
    assert lower.follower_cost == pytest.approx(exact.optimal_cost, rel=1e-12)


def test_c_max_below_a_revealed_cost_keeps_the_verdicts_right():
    # Decided: c_max only guides the scout before the switch to c_min mode; no verdict
    # rests on it, so a cell dearer than c_max is allowed and the answer stays right.
    scene = _two_soil_scene()
    res = sp.scout(scene, c_max=1.2, altitude=4.0)
    assert res.status.name == "OPTIMAL"
    assert res.follower_cost == pytest.approx(res.optimal_cost, rel=1e-12)


def test_cli_exits_2_on_a_bad_c_min_without_output(capsys, tmp_path):
    for value, fragment in (("0", "c_min must be"), ("-1", "c_min must be"),
                            ("45", "below c_min = 45"), ("1000", "below c_min (1000)")):
        out = tmp_path / "r.json"
        code = main(["run", "--scene", TINY, "--scout-option", f"c_min={value}",
                     "--out", str(out), "-q"])
        err = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
        assert code == 2 and len(err) == 1 and fragment in err[0], err
        assert not out.exists()
