"""The docs stay complete: every public name has an API page entry, the contract page
names every record field and keeps the shared contract whole, and the gallery needs no
data. Cheap text checks; the Sphinx build itself runs in .ci/run (``sphinx -W``)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

import scoutplan as sp

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
SHARED_CONTRACT = REPO.parent / "shared" / "docs" / "interface.md"


def _api_entries() -> set[str]:
    """The names listed in docs/api.rst's autosummary blocks (indented, one a line)."""
    text = (DOCS / "api.rst").read_text(encoding="utf-8")
    return set(re.findall(r"^   ([A-Za-z_][A-Za-z0-9_]*)$", text, flags=re.M))


def test_every_public_name_is_in_the_api_page():
    missing = sorted(set(sp.__all__) - _api_entries())
    assert not missing, f"add these names of scoutplan.__all__ to docs/api.rst: {missing}"


def test_the_api_page_lists_only_public_names():
    extra = sorted(_api_entries() - set(sp.__all__))
    assert not extra, f"docs/api.rst lists names outside scoutplan.__all__: {extra}"


def test_the_issue_names_are_documented():
    for name in ("GridMap", "FollowerPlanner", "ScoutPolicy", "make_follower", "load_runs",
                 "scout", "run_sweep", "EpisodeResult"):
        assert name in _api_entries(), name


def _contract() -> str:
    return (DOCS / "contract.md").read_text(encoding="utf-8")


def test_contract_names_every_episode_result_field():
    text = _contract()
    fields = [f.name for f in dataclasses.fields(sp.EpisodeResult)] + ["cost_ratio_to_exact"]
    missing = [f for f in fields if f"`{f}`" not in text and not re.search(
        rf"`[^`]*\b{f}\b[^`]*`", text)]
    assert not missing, f"docs/contract.md does not name these record fields: {missing}"


def test_contract_names_the_run_fields_and_additions():
    text = _contract()
    for name in ("scene", "method", "follower", "seed", "status", "tau_first", "tau_opt",
                 "tau_term", "coverage", "follower_cost", "optimal_cost", "sim_time_s",
                 "wall_time_s", "follower_options", "follower_settings", "scout_options",
                 "non_default_options", "reproducible", "FollowerOutputError",
                 "PolicyError", "ScoutState", "ScoutPolicy", "start_episode", "ScoutEpisode",
                 "replan=\"auto\"", "maps_dir", "run_sweep", "res.save", "res.plot",
                 "cell_of", "support_cells"):
        assert name in text, f"docs/contract.md does not name {name}"


def test_contract_names_every_scout_state_field():
    import inspect

    text = _contract()
    params = [p for p in inspect.signature(sp.ScoutState.__init__).parameters
              if p not in ("self", "cost", "episode")]  # internals: known_cost is the public view
    params += ["known_cost", "extent", "shape", "world_to_cell", "cell_to_world"]
    missing = [p for p in params if f"`{p}`" not in text and f"`{p}(" not in text]
    assert not missing, f"docs/contract.md does not name these ScoutState fields: {missing}"


def test_contract_keeps_the_shared_contract_whole():
    """The contract is only ever added to: the shared interface.md is contained in it
    verbatim (skipped where ../shared is absent)."""
    if not SHARED_CONTRACT.exists():
        pytest.skip(f"{SHARED_CONTRACT} not found")
    assert SHARED_CONTRACT.read_text(encoding="utf-8").strip() in _contract()


def test_gallery_uses_built_in_scenes_only():
    """A user's docs build has neither ../shared/data nor the fetched maps."""
    scripts = sorted((DOCS / "examples").glob("plot_*.py"))
    assert len(scripts) >= 4
    for path in scripts:
        text = path.read_text(encoding="utf-8")
        assert "paper:" not in text and "shared" not in text, path.name
        assert "ompl_" not in text, f"{path.name}: no OMPL followers in the gallery"


def _parser_texts(parser, name="scoutplan"):
    """(command, text) of every description and help string of the parser tree."""
    import argparse

    yield name, parser.description or ""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub_name, sub in action.choices.items():
                yield from _parser_texts(sub, sub_name)
        elif action.help and action.help != argparse.SUPPRESS:
            yield name, action.help


def test_cli_help_texts_are_clean_restructuredtext():
    """sphinx-argparse parses each help text as reST in a document of its own, whose
    warnings bypass ``sphinx -W``: a bare ``*`` (``runs/*.json``) would render broken
    without failing the build. Texts docs/cli.rst replaces (``NAME : @replace``) are
    exempt."""
    pytest.importorskip("docutils", reason="docutils comes with the docs extra: "
                        "pip install -e '.[docs]'")
    from docutils.core import publish_doctree
    from docutils.utils import SystemMessage

    from scoutplan.cli import _build_parser

    replaced = set(re.findall(r"^   (\w+) : @replace$",
                              (DOCS / "cli.rst").read_text(encoding="utf-8"), flags=re.M))
    bad = []
    for command, text in _parser_texts(_build_parser()):
        if command in replaced or not text:
            continue
        try:
            publish_doctree(text, settings_overrides={"report_level": 5, "halt_level": 2})
        except SystemMessage as e:
            bad.append(f"{command}: {text[:60]!r}: {e}")
    assert not bad, bad
