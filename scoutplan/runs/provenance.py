"""Where a result came from: the package version and, from a git checkout, the commit.

Every run record carries :func:`provenance` (``scoutplan_version``, and ``git_commit``
plus ``git_dirty`` when the package is imported from a git work tree), computed once per
process by the process that ran the episode (on a cluster: the worker's own code).
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["file_digest", "provenance", "short"]

_PACKAGE_DIR = Path(__file__).resolve().parents[1]  # scoutplan/, not scoutplan/runs/


def _version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover - Python < 3.8
        PackageNotFoundError, version = Exception, None  # type: ignore[assignment]
    if version is not None:
        try:
            return version("scoutplan")
        except PackageNotFoundError:
            pass
    from scoutplan import __version__

    return __version__


def _git(*args: str) -> str | None:
    git = shutil.which("git")
    if git is None:
        return None
    try:
        p = subprocess.run([git, "-C", str(_PACKAGE_DIR), *args], capture_output=True,
                           text=True, timeout=10, stdin=subprocess.DEVNULL,
                           env={**os.environ, "GIT_OPTIONAL_LOCKS": "0"})
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout.strip() if p.returncode == 0 else None


@functools.lru_cache(maxsize=1)
def provenance() -> dict[str, Any]:
    """``{"scoutplan_version": ..., "git_commit": ..., "git_dirty": ...}`` of this code.

    ``git_commit`` (40 hex digits) and ``git_dirty`` (tracked files differ from the
    commit) are present only when the package lives in a git work tree whose files it
    is (not, e.g., a site-packages folder inside someone's home repository).
    """
    out: dict[str, Any] = {"scoutplan_version": _version()}
    top = _git("rev-parse", "--show-toplevel")
    if top and _git("ls-files", "--error-unmatch", "__init__.py") is not None:
        commit = _git("rev-parse", "HEAD")
        if commit:
            out["git_commit"] = commit
            status = _git("status", "--porcelain", "--untracked-files=no")
            if status is not None:
                out["git_dirty"] = bool(status)
    return out


def short(p: dict[str, Any]) -> str:
    """``"0.1.0 (commit 1a2b3c4d, modified)"``, for messages."""
    s = str(p.get("scoutplan_version", "?"))
    if p.get("git_commit"):
        s += f" (commit {str(p['git_commit'])[:8]}{', modified' if p.get('git_dirty') else ''})"
    return s


def file_digest(path: str | os.PathLike[str]) -> str:
    """sha256 of a file's bytes, hex."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
