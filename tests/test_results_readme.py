"""results/README.md names exactly the files under results/.

What counts as a name: every word inside a backtick span of results/README.md that looks
like a file path (it ends in one of ``_EXTENSIONS``, or in ``/*``: every file of a folder)
or a folder (it ends in ``/``).
A word is relative to ``results/`` (a leading ``results/`` is dropped), except one that
starts with ``experiments/``, which is relative to the repository root. A file word may
be a glob, ``*`` matching within one path component (``sweeps/*/config.json``,
``episodes/map_1*.png``), so that one entry names several files; ``{a,b}`` expands to
both.

The two checks: every word names something that exists (a file word at least one file,
a folder word a folder), and every file under results/ (tracked by git, or a walk of the
folder outside a git checkout), results/README.md itself excepted, is named by a file
word. A new results folder (e.g. another branch's results/gym/) must thus add its lines
to the README.
"""

from __future__ import annotations

import fnmatch
import re
import subprocess

from conftest import REPO

RESULTS = REPO / "results"
_EXTENSIONS = ("json", "jsonl", "gz", "txt", "md", "png", "gif", "csv", "log", "py", "yaml",
               "zip")
_FILE = re.compile(r"^[\w.*{},/-]+(?:\.(?:" + "|".join(_EXTENSIONS) + r")|/\*)$")
_FOLDER = re.compile(r"^[\w.*-]+(?:/[\w.*-]+)*/$")


def _expand(word: str) -> list[str]:
    """``a{b,c}d`` -> ``abd``, ``acd`` (any number of brace groups, not nested)."""
    m = re.search(r"\{([^{}]*)\}", word)
    if m is None:
        return [word]
    return [x for alt in m.group(1).split(",")
            for x in _expand(word[:m.start()] + alt + word[m.end():])]


def _matches(pattern: str, path: str) -> bool:
    """A glob match where ``*`` and ``?`` stay within one path component."""
    pp, parts = pattern.split("/"), path.split("/")
    if len(pp) != len(parts):
        return False
    return all(fnmatch.fnmatchcase(a, p) for p, a in zip(pp, parts, strict=True))


def names(text: str) -> tuple[list[str], list[str], list[str]]:
    """The README's (results file patterns, results folders, repository file patterns)."""
    files, folders, repo = [], [], []
    for span in re.findall(r"`([^`\n]+)`", text):
        for word in span.split():
            word = word.rstrip(",;:)")
            for w in _expand(word):
                if w.startswith("experiments/"):
                    if _FILE.match(w):
                        repo.append(w)
                    continue
                w = w.removeprefix("results/")
                if _FILE.match(w):
                    files.append(w)
                elif _FOLDER.match(w):
                    folders.append(w.rstrip("/"))
    return files, folders, repo


def results_files() -> list[str]:
    """Every file under results/ (git's list in a checkout), relative to results/."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--", "."], cwd=RESULTS,
                             capture_output=True, check=True).stdout.decode()
        found = [f for f in out.split("\0") if f]
    except (OSError, subprocess.CalledProcessError):  # no git, or not a checkout
        found = []
    if not found:
        found = [p.relative_to(RESULTS).as_posix() for p in RESULTS.rglob("*") if p.is_file()]
    # A file removed in the working tree but not yet from git's index is not there.
    return sorted(f for f in found if f != "README.md" and (RESULTS / f).is_file())


def test_names_handles_globs_braces_folders_and_repo_paths():
    text = ("`sweeps/*/config.json` and `a/{b,c}.png` (`experiments/x.py --out "
            "results/scale/y.txt`), `sweeps/box/`, `ompl/*`, `replan=\"hold\"`, `sp.load_runs`")
    assert names(text) == (
        ["sweeps/*/config.json", "a/b.png", "a/c.png", "scale/y.txt", "ompl/*"],
        ["sweeps/box"], ["experiments/x.py"])
    assert _matches("sweeps/*/config.json", "sweeps/box/config.json")
    assert not _matches("sweeps/*/config.json", "sweeps/box/figures/config.json")
    assert not _matches("*.png", "episodes/map_112.png")


def test_every_name_in_results_readme_exists():
    files, folders, repo = names((RESULTS / "README.md").read_text(encoding="utf-8"))
    present = results_files()
    missing = [f for f in files if not any(_matches(f, p) for p in present)]
    assert missing == [], f"results/README.md names files that are not there: {missing}"
    assert [d for d in folders if not (RESULTS / d).is_dir()] == []
    gone = [f for f in repo if not any(True for _ in REPO.glob(f))]
    assert gone == [], f"results/README.md names scripts that are not there: {gone}"


def test_every_results_file_is_named_in_the_readme():
    files, _, _ = names((RESULTS / "README.md").read_text(encoding="utf-8"))
    present = results_files()
    assert len(present) > 50  # the listing worked
    unnamed = [p for p in present if not any(_matches(f, p) for f in files)]
    assert unnamed == [], f"files under results/ that results/README.md does not name: {unnamed}"
