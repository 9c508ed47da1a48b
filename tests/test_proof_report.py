"""experiments/proof_report.py and dev/proof_tune.py on hand-made records: the statement of
which seeds ran (a partial sweep must say so), the baselines read once per run, and the
tuning summary's ratios, checked against numbers worked out by hand."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from experiment_scripts import load_script

REPO = Path(__file__).resolve().parents[1]


def _load(name: str, folder: str = "experiments"):
    return load_script(name, folder)


pr = _load("proof_report")
pt = _load("proof_tune", "experiments/dev")


@pytest.mark.parametrize("seeds, text", [([], ""), ([3], "3"), ([0, 1, 2, 5], "0–2, 5"),
                                         ([0, 2, 4, 5, 6], "0, 2, 4–6")])
def test_spans(seeds, text):
    assert pr._spans(seeds) == text


def test_a_partial_sweep_says_which_seeds_ran(tmp_path):
    (tmp_path / "config.json").write_text(json.dumps(
        {"scenes": ["a", "b"], "methods": {"path_aware": {}, "oracle": {}},
         "seeds": [0, 1, 2, 3]}))
    rows = [{"scene": s, "method": m, "seed": k} for s in "ab" for m in ("path_aware",
                                                                         "oracle")
            for k in (0, 1)]
    rows.append({"scene": "a", "method": "oracle", "seed": 3})
    out = pr.coverage_of_config(tmp_path, rows)
    assert out[0].startswith("Runs: 9 of the config's 16 (2 scenes × 4 seeds × 2 methods)")
    assert "- path_aware: 4 runs; seeds 0–1 on 2 scene(s)" in out
    assert "- oracle: 5 runs; seeds 0–1, 3 on 1 scene(s); seeds 0–1 on 1 scene(s)" in out
    full = [{"scene": s, "method": m, "seed": k} for s in "ab"
            for m in ("path_aware", "oracle") for k in range(4)]
    assert pr.coverage_of_config(tmp_path, full) == [
        "Runs: 16 of the config's 16 (2 scenes × 4 seeds × 2 methods).", ""]


def test_baselines_count_a_run_found_twice_once(tmp_path):
    rec = {"scene": "paper:map_102", "method": "goal_aware", "seed": 0, "status": "OPTIMAL",
           "tau_first": 1.0, "tau_opt": 2.0, "tau_term": 3.0, "coverage": 0.5}
    for d in ("x", "y"):
        (tmp_path / d / "runs").mkdir(parents=True)
        (tmp_path / d / "runs" / "r.json").write_text(json.dumps(rec))
    other = {**rec, "scene": "mars:9"}  # not a Table I scene: left out
    (tmp_path / "y" / "runs" / "o.json").write_text(json.dumps(other))
    got = pr.baselines([str(tmp_path / "x"), str(tmp_path / "y"), str(tmp_path / "none")],
                       pr.TABLE1_MAPS)
    assert got == {"goal_aware (1 runs)": [{"tau_first": 1.0, "tau_opt": 2.0,
                                            "tau_term": 3.0, "coverage": 0.5}]}


def test_tuning_summary_ratios(tmp_path):
    def rec(scene, method, tau_opt, tau_term, coverage):
        return {"scene": scene, "seed": 0, "method": method, "status": "OPTIMAL",
                "tau_first": 1.0, "tau_opt": tau_opt, "tau_term": tau_term,
                "coverage": coverage, "cpu_s": 1.0}
    rows = [rec("s1", "path_aware", 100, 200, 0.5), rec("s1", "pa", 50, 100, 0.7),
            rec("s2", "path_aware", 100, 200, 0.5), rec("s2", "pa", 150, 200, 0.9),
            rec("s2", "tw0.2", 100, 300, 0.6)]
    path = tmp_path / "t.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = pt.summary(path, ["pa", "tw0.2"])
    # pa over s1, s2: tau_inf (100 + 200) / (200 + 200) = 0.75, tau* 200 / 200 = 1.
    assert "pa              2   0.750x  1.000x 0.800 vs 0.500" in out
    # like for like (only s2 has both): pa 200 / 200, tw0.2 300 / 200.
    i = next(k for k, line in enumerate(out) if "like for like" in line)
    assert out[i + 2] == "pa              1   1.000x  1.500x 0.900 vs 0.500"
    assert out[i + 3] == "tw0.2           1   1.500x  1.000x 0.600 vs 0.500"
    # The per-pair lines name every variant that ran, a dash where it did not.
    assert "s1 seed 0: path_aware=200.0 pa=100.0 tw0.2=–" in out
    assert "s2 seed 0: path_aware=200.0 pa=200.0 tw0.2=300.0" in out


def test_motion_report_pairs_and_ratios():
    mr = _load("motion_report", "experiments/dev")

    def rec(method, scene, seed, tau, cov, status="OPTIMAL"):
        return {"method": method, "scene": scene, "seed": seed, "status": status,
                "tau_first": tau / 2, "tau_opt": tau - 10, "tau_term": tau, "coverage": cov}
    runs = [rec("path_aware", "s", 0, 300, 0.5), rec("lawnmower", "s", 0, 150, 0.9),
            rec("path_aware", "s", 1, 500, 0.7), rec("lawnmower", "s", 1, 150, 0.9),
            rec("path_aware", "t", 0, 400, 0.6),  # no lawnmower run: not a pair
            rec("path_aware_a100", "s", 0, 200, 0.5),
            rec("lawnmower_a100", "s", 0, 100, 0.8, "MAX_TIME_REACHED")]  # not OPTIMAL
    ps = mr.pairs(runs, "")
    assert sorted(ps) == [("s", 0), ("s", 1)]
    assert mr.pairs(runs, "_a100") == {}
    rows = mr.block(ps)
    # tau_inf: path_aware (300 + 500) / 2 = 400, lawnmower 150, ratio 0.375 -> 0.38.
    assert "| τ∞ [s] | 400 | 150 | 0.38× |" in rows
    assert "| coverage | 0.60 | 0.90 | 1.50× |" in rows


hr = _load("hold_report", "experiments/dev")


def test_hold_report_counts_the_same_episodes_and_sums_the_replans(tmp_path, capsys):
    def rec(method, seed, tau_term, plans, follower_s):
        return {"scene": "mars:1", "seed": seed, "method": method, "status": "OPTIMAL",
                "tau_first": 80.0, "tau_opt": 200.0, "tau_term": tau_term,
                "sim_time_s": tau_term, "coverage": 0.5, "follower_cost": 10.0,
                "timings": {"optimistic_plans": plans, "follower_s": follower_s}}
    runs = tmp_path / "runs"
    runs.mkdir()
    rows = [rec("path_aware_frame", 0, 300.0, 100.0, 4.0), rec("path_aware", 0, 300.0, 40.0, 3.0),
            rec("path_aware_frame", 1, 400.0, 100.0, 6.0), rec("path_aware", 1, 410.0, 60.0, 3.0),
            rec("path_aware", 2, 500.0, 10.0, 1.0)]  # no frame run: no pair
    for k, r in enumerate(rows):
        (runs / f"r{k}.json").write_text(json.dumps(r))
    assert hr.main([str(tmp_path)]) == 0
    text = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert "2 (scene, seed) pairs; **1 the same episode** under both." in text
    assert "| τ∞ [s] | 350.0 | 355.0 | 1.014× |" in text
    assert "| optimistic re-plans, total | 200 | 100 | 0.500× |" in text
    assert "| follower time [s], total | 10 | 6 | 0.600× |" in text
    assert "- mars:1 seed 1: τ* 200.0 → 200.0 s, τ∞ 400.0 → 410.0 s" in text
    capsys.readouterr()
    lone = tmp_path / "lone"  # runs, but no pair of them
    (lone / "runs").mkdir(parents=True)
    (lone / "runs" / "r.json").write_text(json.dumps(rows[-1]))
    empty = tmp_path / "empty"
    (empty / "runs").mkdir(parents=True)
    for folder, message in ((lone, "holds no hold/frame pairs"),
                            (empty, "holds no run results")):
        assert hr.main([str(folder)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err
        assert not (folder / "summary.md").exists()


def test_the_oracle_section_sets_coverage_beside_the_proof_sets(tmp_path):
    """Each method's coverage is its mean over the scene's pairs (by hand: 0.5 and 0.6
    give 55 %, 0.7 and 0.9 give 80 %); the proof sets are fractions of the map."""
    scene = "mars:1?size=64x48"
    pairs = {(scene, 0): {"path_aware": {"tau_term": 100.0, "coverage": 0.5},
                          "oracle": {"tau_term": 80.0, "coverage": 0.7}},
             (scene, 1): {"path_aware": {"tau_term": 120.0, "coverage": 0.6},
                          "oracle": {"tau_term": 90.0, "coverage": 0.9}}}
    lines = pr.oracle_section(pairs, [scene], str(tmp_path), ["path_aware", "oracle"])
    head = lines.index("| scene | must-see | sufficient set | footprint proof | "
                       "path_aware coverage | oracle coverage |")
    row, pooled = lines[head + 2], lines[head + 3]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[0] == scene and cells[-2:] == ["55 %", "80 %"]
    assert all(0.0 <= float(c.rstrip(" %")) <= 100.0 for c in cells[1:4])
    assert pooled.startswith("| mean over pairs |") and pooled.endswith("| 55 % | 80 % |")
