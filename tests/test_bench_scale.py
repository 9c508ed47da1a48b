"""experiments/bench_scale.py's printout on hand-made records: which runs it pairs, and
what it says about their re-planning modes (replan="auto" re-plans per step on large
maps, so a pair can compare two modes)."""

from __future__ import annotations

from experiment_scripts import load_script


def _bench():
    return load_script("bench_scale")


def _rec(code, wall, replan=None, sim=100.0, size="2560x1920", seed=0):
    r = {"size": size, "cells": 4915200, "seed": seed, "budget": None, "status": "OPTIMAL",
         "sim_s": sim, "wall_s": wall, "cpu_s": wall, "frames": 200, "timings": {},
         "tau_term": sim, "coverage": 0.5, "maxrss_mib": 1000.0, "code": code}
    if replan is not None:
        r["replan"] = replan
    return r


def test_a_per_step_run_against_an_older_per_frame_ref_says_so():
    # An older checkout's record has no "replan": it re-planned per frame.
    text = _bench().table([_rec("new", 100.0, "step", sim=101.0), _rec("ref", 500.0)])
    assert "ref/new wall 5.00x, cpu 5.00x (replan step here against hold: episodes differ)" in text
    assert "per-frame/step" not in text  # two checkouts: the ratio line only


def test_same_mode_pairs_keep_the_plain_label():
    text = _bench().table([_rec("new", 100.0, "hold"), _rec("ref", 150.0)])
    assert "ref/new wall 1.50x, cpu 1.50x (same episode)" in text


def test_hold_against_this_checkouts_default_gives_the_step_speed_up():
    # --replan hold --ref . on a large map: the ref is this checkout's auto (per step).
    text = _bench().table([_rec("hold", 130.0, "hold"), _rec("ref", 100.0, "step", sim=101.0)])
    assert "per-frame/step cpu 1.30x, wall 1.30x; tau_inf 100.00 s vs 101.00 s" in text


def test_old_step_records_are_still_read_as_per_step():
    text = _bench().table([_rec("new", 130.0), _rec("step", 100.0)])
    assert "per-frame/step cpu 1.30x, wall 1.30x" in text


def test_repeats_give_medians_and_same_round_ratios():
    # Two seeds, two rounds: anytime's factors 100, 200, 50, 150 (median 125) against
    # path_aware's 100, 100, 100, 50 in the same rounds (ratios 1, 2, 0.5, 3: median 1.5).
    recs = []
    for k, (pa, an) in enumerate([(1.0, 1.0), (1.0, 0.5), (1.0, 2.0), (2.0, 2 / 3)]):
        for method, wall in (("path_aware", pa), ("anytime", an)):
            r = {**_rec("new", wall, size="640x480", seed=k % 2), "method": method}
            if k // 2:
                r["repeat"] = k // 2
            recs.append(r)
    text = _bench().table(recs)
    assert "640x480  path_aware: 4 runs, 100x [50x, 100x]" in text
    assert "640x480     anytime: 4 runs, 125x [50x, 200x], 1.50x path_aware's" in text
    assert "640x480 seed 0 new round 1: path_aware 100x" in text
