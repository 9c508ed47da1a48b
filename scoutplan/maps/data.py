"""The authors' maps on a user's machine: a sha256 registry shipped with the package, a
download with :mod:`pooch`, and the data cache that ``paper:NAME`` scenes read from.

The registry (``maps_registry.txt`` beside this module, one ``NAME SHA256`` a line) lists
the ten label maps of Rockenbauer et al. with their YAMLs, as in the authors' repository
at commit :data:`AUTHORS_COMMIT`, folder ``docker/data/maps/``. A file is fetched from
``BASE + NAME`` (``NAME`` as in the registry, e.g. ``cfg/map_112.yaml``), where ``BASE``
is ``$SCOUTPLAN_DATA_URL`` if set, else :data:`DEFAULT_DATA_URL`; it is kept only if its
sha256 matches the registry. pooch downloads to a temporary file beside the target and
renames it only after the hash check, so a rejected or interrupted download leaves no
file behind.

Cache layout: ``cache_dir() / "scouting-ipp-maps"`` is laid out like the authors' folder
(``NAME.png`` and ``cfg/NAME.yaml``), so it is a valid ``--maps-dir`` as well.
"""

from __future__ import annotations

import difflib
import hashlib
import logging
import os
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from scoutplan.errors import ScoutplanError

__all__ = [
    "AUTHORS_COMMIT",
    "CACHE_ENV",
    "DATA_URL_ENV",
    "DEFAULT_DATA_URL",
    "DataError",
    "FetchedFile",
    "cache_dir",
    "cached_map_folder",
    "data_url",
    "fetch_maps",
    "files_of",
    "map_names",
    "maps_cache_dir",
    "registry",
    "verified",
]

AUTHORS_COMMIT = "d897be59df277f55782fda1348528c8cc328194e"
"""Commit of the authors' repository (ethz-asl/scouting-ipp) the registry describes."""

DEFAULT_DATA_URL = (
    f"https://raw.githubusercontent.com/ethz-asl/scouting-ipp/{AUTHORS_COMMIT}/docker/data/maps/"
)
"""Download base when ``$SCOUTPLAN_DATA_URL`` is not set."""

DATA_URL_ENV = "SCOUTPLAN_DATA_URL"
"""Environment variable overriding the download base (a mirror, a local server)."""

CACHE_ENV = "SCOUTPLAN_CACHE"
"""Environment variable naming the data cache folder (default: the user cache)."""

MAPS_SUBDIR = "scouting-ipp-maps"
"""Folder of the authors' maps inside the data cache."""

_REGISTRY_FILE = "maps_registry.txt"

Progress = Callable[[str], None]


class DataError(ScoutplanError):
    """A data file is unknown, cannot be downloaded, or fails its hash check."""


@dataclass(frozen=True)
class FetchedFile:
    """One registry file after :func:`fetch_maps`.

    Attributes
    ----------
    name : str
        Registry name (``map_112.png``, ``cfg/map_112.yaml``).
    path : Path
        Where it is now.
    action : {"downloaded", "present"}
        Fetched now, or already there with the right hash.
    """

    name: str
    path: Path
    action: str


def registry() -> dict[str, str]:
    """The shipped registry: file name -> sha256 (hex), in file order."""
    text = resources.files("scoutplan").joinpath(_REGISTRY_FILE).read_text(encoding="utf-8")
    out: dict[str, str] = {}
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            name, digest = line.split()[:2]
            out[name] = digest.lower()
    return out


def map_names() -> list[str]:
    """The map names of the registry (``map_102``, ...), sorted."""
    return sorted(n[: -len(".png")] for n in registry() if "/" not in n and n.endswith(".png"))


def files_of(names: Iterable[str] | None = None) -> list[str]:
    """Registry file names for maps or files (``None``: all of them).

    A map name (``map_112``) stands for ``map_112.png``, ``cfg/map_112.yaml`` and
    ``cfg/map_112_bounds.yaml``; a registry file name stands for itself.

    Raises
    ------
    DataError
        For a name that is neither (with a suggestion).
    """
    reg = registry()
    if names is None:
        return list(reg)
    out: list[str] = []
    for name in names:
        if name in reg:
            picked = [name]
        elif f"{name}.png" in reg:
            picked = [n for n in (f"{name}.png", f"cfg/{name}.yaml", f"cfg/{name}_bounds.yaml")
                      if n in reg]
        else:
            close = difflib.get_close_matches(name, map_names(), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise DataError(f"unknown map {name!r}{hint} (known: {', '.join(map_names())})")
        out.extend(n for n in picked if n not in out)
    return out


def data_url() -> str:
    """The download base: ``$SCOUTPLAN_DATA_URL`` or :data:`DEFAULT_DATA_URL`, ending
    in ``/`` (one is added where missing, so ``BASE + NAME`` is a path below it)."""
    base = os.environ.get(DATA_URL_ENV) or DEFAULT_DATA_URL
    return base if base.endswith("/") else base + "/"


def cache_dir() -> Path:
    """The data cache folder: ``$SCOUTPLAN_CACHE``, else the platform's user cache
    (``pooch.os_cache("scoutplan")``: ``~/.cache/scoutplan`` on Linux)."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(os.path.expanduser(env))
    import pooch

    return Path(pooch.os_cache("scoutplan"))


def maps_cache_dir() -> Path:
    """Folder of the authors' maps in the data cache (a valid ``--maps-dir``)."""
    return cache_dir() / MAPS_SUBDIR


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 16), b""):
            h.update(block)
    return h.hexdigest()


def verified(folder: str | os.PathLike[str], name: str) -> bool:
    """True if registry file ``name`` is in ``folder`` with the registry's sha256."""
    path = Path(folder) / name
    return path.is_file() and _sha256(path) == registry()[name]


def cached_map_folder(name: str) -> Path | None:
    """The cache's maps folder if it holds map ``name`` (``NAME.png`` and
    ``cfg/NAME.yaml``) with the registry's hashes, else None."""
    folder = maps_cache_dir()
    reg = registry()
    needed = [f"{name}.png", f"cfg/{name}.yaml"]
    if all(n in reg for n in needed) and all(verified(folder, n) for n in needed):
        return folder
    return None


def _short(e: BaseException, url: str) -> str:
    """One line for a failed download: the HTTP status or the network error."""
    response = getattr(e, "response", None)
    if response is not None and getattr(response, "status_code", None):
        return f"HTTP {response.status_code} from {url}"
    if isinstance(e, ValueError) and "hash" in str(e).lower():
        # pooch: "... expected <registry hash> but got <downloaded hash> ..."
        digests = re.findall(r"[0-9a-f]{64}", str(e))
        got = f": got {digests[1][:12]}..., registry {digests[0][:12]}..." \
            if len(digests) >= 2 else ""
        return f"sha256 mismatch{got}"
    text = " ".join(str(e).split()) or type(e).__name__
    return f"{type(e).__name__} for {url}: {text[:160]}"


def fetch_maps(names: Sequence[str] | None = None, dest: str | os.PathLike[str] | None = None,
               *, progress: Progress | None = None) -> list[FetchedFile]:
    """Download the authors' maps (default: all ten) and check each against the registry.

    Parameters
    ----------
    names : sequence of str, optional
        Map names (``map_112``) or registry file names; default: every file.
    dest : path, optional
        Target folder (default: :func:`maps_cache_dir`). It ends up laid out like the
        authors' folder: ``NAME.png`` and ``cfg/NAME.yaml``.
    progress : callable, optional
        Receives one line per file (the CLI prints them; this function never prints).

    Returns
    -------
    list of FetchedFile
        Every requested file, in registry order.

    Raises
    ------
    DataError
        One line naming every file that failed (unreachable, HTTP error, or a sha256
        mismatch), after trying all of them. A file that fails is not kept: pooch
        writes to a temporary file and renames it only after the hash check; a stale
        file of the same name with a wrong hash is removed too. Files that verified
        stay, and folders this call created and left empty are removed.
    """
    import pooch
    import requests

    wanted = files_of(names)
    reg = registry()
    root = Path(dest) if dest is not None else maps_cache_dir()
    if root.exists() and not root.is_dir():
        raise DataError(f"{root} exists and is not a folder")
    base = data_url()
    say: Progress = progress or (lambda _line: None)
    # Folders this call may create (the cache's parents included), innermost first.
    created = [d for d in (root / "cfg", root, *root.parents) if not d.exists()]
    # retry_if_failed=0: a hash mismatch is final, and a local mirror either serves a
    # file or does not; the user re-runs the command to retry.
    pup = pooch.create(path=root, base_url=base, registry={n: reg[n] for n in wanted},
                       retry_if_failed=0)
    logger = pooch.get_logger()
    level = logger.level
    logger.setLevel(logging.WARNING)  # pooch logs each download on stderr: not here
    umask = os.umask(0)
    os.umask(umask)
    done: list[FetchedFile] = []
    failed: list[str] = []
    try:
        for k, name in enumerate(wanted, start=1):
            target = root / name
            if target.is_file() and _sha256(target) == reg[name]:
                done.append(FetchedFile(name, target, "present"))
                say(f"[{k}/{len(wanted)}] {name}: already there, sha256 ok")
                continue
            url = base + name
            try:
                pup.fetch(name)
            except (ValueError, OSError, requests.exceptions.RequestException) as e:
                if target.is_file():  # a stale file with the wrong hash: not kept either
                    target.unlink()
                # No progress line: the one error line at the end names the failure.
                failed.append(f"{name} ({_short(e, url)})")
                continue
            # pooch's temporary file was private (0600): give the file the usual mode.
            target.chmod(0o666 & ~umask)
            done.append(FetchedFile(name, target, "downloaded"))
            say(f"[{k}/{len(wanted)}] {name}: downloaded {target.stat().st_size / 1e3:.1f} kB, "
                "sha256 ok")
    finally:
        logger.setLevel(level)
        for d in created:  # cfg/ before its parents
            try:
                d.rmdir()  # only if empty
            except OSError:
                pass
    if failed:
        shown = "; ".join(failed[:3]) + (f"; and {len(failed) - 3} more" if len(failed) > 3
                                          else "")
        raise DataError(f"{len(failed)} of {len(wanted)} file(s) not fetched from {base}: "
                        f"{shown}")
    return done
