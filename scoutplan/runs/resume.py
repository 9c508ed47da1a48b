"""What a resumed sweep checks against the folder it resumes: the code that made the
finished runs (version, commit) and the map files its scenes read.

Rules (README, "Long sweeps"):

- a different ``scoutplan_version`` or ``git_commit`` in the finished runs is a
  warning (one line): the folder will mix results of both;
- the files a scene reads (``paper:`` PNG + YAML, ``file:``/``ros:``/``dem:`` files) are
  stored with their sha256 in ``config.json`` (``inputs``). A different ``maps_dir`` with
  the same bytes is accepted with a one-line note (a moved data folder); a file whose
  bytes differ is refused, as is a different ``maps_dir`` when the folder has no stored
  digests to compare with.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from scoutplan.errors import ConfigError, ScoutplanError
from scoutplan.runs.provenance import file_digest, provenance, short

__all__ = ["check_inputs", "check_provenance", "scene_inputs"]

Warn = Callable[[str], None]
_FILE_KINDS = ("paper", "file", "ros", "dem")  # scene kinds that read files
_META_FILES = ("png", "cfg", "path")  # where those kinds name their files in Scene.meta


def check_provenance(out: Path, records: Iterable[Mapping[str, Any]], warn: Warn) -> None:
    """Warn (one line) when finished runs were made by other code than this one."""
    now = provenance()
    fields = ("scoutplan_version", "git_commit")
    seen: dict[tuple[Any, ...], dict[str, Any]] = {}
    for r in records:
        key = tuple(r.get(k) for k in fields)
        if key != tuple(now.get(k) for k in fields) and key not in seen:
            seen[key] = {k: r.get(k) for k in fields if r.get(k) is not None}
    if not seen:
        return
    old = sorted(short(p) if p else "an unknown version" for p in seen.values())
    more = f" and {len(old) - 1} other version(s)" if len(old) > 1 else ""
    warn(f"warning: {out} holds runs made by scoutplan {old[0]}{more}; this is "
         f"{short(now)}: the folder will mix results of both")


def scene_inputs(scenes: Iterable[str], maps_dir: str | None) -> dict[str, dict[str, str]]:
    """Scene spec -> {file name: sha256} of the files each file-reading scene reads."""
    from scoutplan.scenes import load_scene, parse_spec

    out: dict[str, dict[str, str]] = {}
    for spec in scenes:
        try:
            kind = parse_spec(spec)[0]
        except ScoutplanError:
            continue
        if kind not in _FILE_KINDS:
            continue
        meta = load_scene(spec, maps_dir=maps_dir).meta
        files = [meta[k] for k in _META_FILES if isinstance(meta.get(k), str)]
        digests = {}
        for f in files:
            if os.path.isfile(f):  # dem:jacksboro names no file of ours
                digests[Path(f).name] = file_digest(f)
        if digests:
            out[spec] = digests
    return out


def check_inputs(out: Path, old: Mapping[str, Any], maps_dir: str | None,
                 inputs: Mapping[str, Mapping[str, str]], warn: Warn) -> None:
    """Refuse map files that changed under the same scene name; note a moved maps_dir.

    ``old`` is the folder's previous ``config.json``.

    Raises
    ------
    ConfigError
        If a file's bytes differ, or ``maps_dir`` differs without stored digests.
    """
    stored = old.get("inputs")
    old_dir = old.get("maps_dir")
    moved = "maps_dir" in old and old_dir != maps_dir
    if not isinstance(stored, Mapping):
        if moved:
            raise ConfigError(
                f"{out} holds runs made with maps_dir {old_dir}, not {maps_dir}; use the "
                "same maps_dir or another --out folder")
        return
    for spec, digests in inputs.items():
        before = stored.get(spec)
        if not isinstance(before, Mapping):
            continue
        for name, digest in digests.items():
            if name in before and before[name] != digest:
                raise ConfigError(
                    f"{out} holds runs of {spec} made from another {name}: its contents "
                    f"differ (sha256 {str(before[name])[:12]} then, {digest[:12]} now); use "
                    "another --out folder")
    if moved and any(spec in stored for spec in inputs):
        warn(f"note: maps_dir changed from {old_dir} to {maps_dir}; the map files this "
             "sweep reads are the same (sha256), resuming")
