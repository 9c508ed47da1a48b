"""The follower registry: names, lazy factories, overwrite rule, entry points, errors."""

from __future__ import annotations

import importlib.metadata
import sys
import textwrap

import numpy as np
import pytest

import scoutplan.followers as fl
from scoutplan.errors import PlanningError, UnknownNameError
from scoutplan.followers import (
    Capabilities,
    FollowerPlanner,
    PlanStatus,
    list_followers,
    make_follower,
    register_follower,
)
from scoutplan.maps.grid import GridMap, path_cost
from scoutplan.planners.grid_astar import GridAStar


@pytest.fixture(autouse=True)
def _isolated_registry(monkeypatch):
    """Each test sees (and may change) a copy of the registry."""
    monkeypatch.setattr(fl, "_REGISTRY", dict(fl._REGISTRY))
    monkeypatch.setattr(fl, "_entry_points_loaded", fl._entry_points_loaded)


class Straight(FollowerPlanner):
    """Test follower: the straight segment from start to goal."""

    name = "straight"
    capabilities = Capabilities(optimal=False, complete=False, deterministic=True)

    def __init__(self, bend: float = 0.0) -> None:
        self.bend = bend
        self.calls = 0

    def _plan(self, grid, start, goal):
        self.calls += 1
        mid = ((start[0] + goal[0]) / 2, (start[1] + goal[1]) / 2 + self.bend)
        return np.array([start, mid, goal]), {"bend": self.bend}


def test_built_in_followers_are_listed_sorted():
    names = list_followers()
    assert names == sorted(names)
    assert {"grid_astar", "ompl_prmstar", "ompl_rrtstar"} <= set(names)


def test_make_grid_astar_with_options():
    f = make_follower("grid_astar")
    assert isinstance(f, GridAStar) and f.options.corner_cutting is False
    assert f.capabilities.optimal and f.capabilities.complete
    assert make_follower("grid_astar", corner_cutting=True).options.corner_cutting is True


def test_typo_gets_a_did_you_mean():
    with pytest.raises(UnknownNameError) as e:
        make_follower("grid_astr")
    msg = str(e.value)
    assert msg.startswith("unknown follower 'grid_astr'; did you mean 'grid_astar'?")
    assert "(known: " in msg and "grid_astar, " in msg
    assert isinstance(e.value, KeyError) and isinstance(e.value, ValueError)
    with pytest.raises(UnknownNameError) as e:
        make_follower("zzzz")
    assert "did you mean" not in str(e.value)


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        ({"corner_cuting": True}, "unknown option 'corner_cuting' for follower 'grid_astar'; "
         "did you mean 'corner_cutting'"),
        ({"corner_cutting": "yes"}, "corner_cutting must be True or False"),
        ({"corner_cutting": 1}, "corner_cutting must be True or False"),
    ],
)
def test_bad_options_are_planning_errors(options, needle):
    with pytest.raises(PlanningError) as e:
        make_follower("grid_astar", **options)
    assert needle in str(e.value)


def test_register_a_callable_and_plan_with_it():
    register_follower("straight", Straight)
    assert "straight" in list_followers()
    f = make_follower("straight", bend=0.5)
    m = GridMap(np.array([[1.0, 2.0], [3.0, 4.0]]), resolution=1.0)
    res = f.plan(m, (0.5, 0.5), (1.5, 0.5))
    # plan() scores every follower's path with path_cost.
    assert res.status is PlanStatus.FOUND and res.info["bend"] == 0.5
    assert res.cost == path_cost(m, res.path) and res.cost > 1.5
    # plan() checks the request before the follower sees it.
    with pytest.raises(PlanningError, match="goal: point .* outside the map"):
        f.plan(m, (0.5, 0.5), (5.0, 0.5))
    assert f.calls == 1


def test_lazy_string_factory_is_imported_on_first_use(tmp_path, monkeypatch):
    mod = "scoutplan_test_lazy_follower"
    (tmp_path / f"{mod}.py").write_text(textwrap.dedent(f"""
        from {__name__} import Straight as Lazy
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    register_follower("lazy_one", f"{mod}:Lazy")
    assert mod not in sys.modules  # registering did not import it
    assert "lazy_one" in list_followers()
    f = make_follower("lazy_one")
    assert mod in sys.modules and type(f).__name__ == "Straight"
    monkeypatch.delitem(sys.modules, mod)


def test_broken_lazy_factory_is_a_planning_error():
    register_follower("ghost", "no_such_module_xyz:Planner")
    with pytest.raises(PlanningError, match="follower 'ghost' cannot be loaded from"):
        make_follower("ghost")
    register_follower("ghost2", "scoutplan.planners.grid_astar:NoSuchClass")
    with pytest.raises(PlanningError, match="NoSuchClass"):
        make_follower("ghost2")


def test_overwrite_rule():
    register_follower("straight", Straight)
    with pytest.raises(PlanningError, match="'straight' is already registered"):
        register_follower("straight", Straight)
    with pytest.raises(PlanningError, match="'grid_astar' is already registered"):
        register_follower("grid_astar", Straight)
    register_follower("straight", lambda: Straight(bend=1.0), overwrite=True)
    assert make_follower("straight").bend == 1.0


@pytest.mark.parametrize("name", ["Grid", "my-planner", "", "2fast", None])
def test_bad_names(name):
    with pytest.raises(PlanningError, match="lower_snake identifier"):
        register_follower(name, Straight)


@pytest.mark.parametrize("factory", [42, "no_colon_here", None])
def test_bad_factories(factory):
    with pytest.raises(PlanningError, match="must be callable or a 'module:attribute' string"):
        register_follower("fine_name", factory)


def test_factory_must_return_a_follower():
    register_follower("not_a_planner", lambda: object())
    with pytest.raises(PlanningError, match="returned object, not a FollowerPlanner"):
        make_follower("not_a_planner")


def _fake_entry_points(*eps):
    def entry_points(group=None):
        return [ep for ep in eps if ep.group == group]

    return entry_points


def test_entry_points_are_found_lazily(monkeypatch):
    ep = importlib.metadata.EntryPoint(
        name="ep_straight", value=f"{__name__}:Straight", group=fl.ENTRY_POINT_GROUP
    )
    other = importlib.metadata.EntryPoint(
        name="elsewhere", value=f"{__name__}:Straight", group="some.other.group"
    )
    # A plugin may not shadow a built-in name: the built-in wins.
    clash = importlib.metadata.EntryPoint(
        name="grid_astar", value=f"{__name__}:Straight", group=fl.ENTRY_POINT_GROUP
    )
    monkeypatch.setattr(fl, "entry_points", _fake_entry_points(ep, other, clash))
    monkeypatch.setattr(fl, "_entry_points_loaded", False)
    names = list_followers()
    assert "ep_straight" in names and "elsewhere" not in names
    assert isinstance(make_follower("ep_straight"), Straight)
    assert isinstance(make_follower("grid_astar"), GridAStar)


def test_entry_point_from_an_installed_distribution(tmp_path, monkeypatch):
    # A real (if tiny) installed package: dist-info metadata on sys.path.
    pkg = "scoutplan_test_plugin"
    (tmp_path / f"{pkg}.py").write_text(f"from {__name__} import Straight as Plugin\n")
    info = tmp_path / f"{pkg}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {pkg}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        f"[{fl.ENTRY_POINT_GROUP}]\nplugin_straight = {pkg}:Plugin\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(fl, "_entry_points_loaded", False)
    assert "plugin_straight" in list_followers()
    f = make_follower("plugin_straight", bend=2.0)
    assert type(f).__name__ == "Straight" and f.bend == 2.0
    monkeypatch.delitem(sys.modules, pkg, raising=False)


def test_unknown_option_of_an_ompl_follower_names_the_closest():
    with pytest.raises(PlanningError, match="did you mean 'time_limit'"):
        make_follower("ompl_rrtstar", time_limt=1.0)
