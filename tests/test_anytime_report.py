"""experiments/anytime_report.py on hand-made runs: the bars per class, and apart for
the layouts added later and the earlier ones."""

from __future__ import annotations

from experiment_scripts import load_script


def _report_module():
    return load_script("anytime_report")


def _run(scene, method, t1, ts, tt):
    return {"scene": scene, "method": method, "seed": 0, "status": "OPTIMAL",
            "tau_first": t1, "tau_opt": ts, "tau_term": tt, "follower_cost": 5.0,
            "exact_optimal_cost": 5.0, "run_key": f"{scene}-{method}"}


def test_layout_numbers():
    m = _report_module()
    assert m._layout("mars:317?gradient=high") == 317
    assert m._layout("mars:3") == 3
    assert m._layout("paper:map_112") is None
    assert m._layout("box:closed?seed=300") is None


def test_bars_apart_for_the_added_layouts():
    m = _report_module()
    old, new = "mars:300?gradient=low", "mars:320?gradient=low"
    runs = [_run(old, "path_aware", 100, 200, 400), _run(old, "anytime", 50, 100, 200),
            _run(new, "path_aware", 100, 100, 100), _run(new, "anytime", 50, 150, 70)]
    for r in runs:
        r["class"] = m.scene_class(r["scene"])
    text = m.report(runs, None)
    # Both layouts: means (50+50)/(100+100), (100+150)/(200+100), (200+70)/(400+100).
    assert "| 640x480, corners | 2 | 0.50 | 0.83 | 0.54 | NO |" in text
    added = text.split("The same, the layouts added at stop 36 (mars:317-332) alone:")[1]
    assert added.split("The same, the earlier")[0].count("| 640x480, corners | 1 | "
                                                          "0.50 | 1.50 | 0.70 | NO |") == 1
    earlier = text.split("The same, the earlier ones (before stop 36) alone:")[1]
    assert "| 640x480, corners | 1 | 0.50 | 0.50 | 0.50 | yes |" in earlier


def test_each_addition_apart_and_the_earlier_layouts_in_none():
    """A layout of stop 37 counts in its own part only, not among the earlier ones."""
    m = _report_module()
    old, s36, s37 = "mars:300?gradient=low", "mars:320?gradient=low", "mars:335?gradient=low"
    runs = [_run(old, "path_aware", 100, 200, 400), _run(old, "anytime", 50, 100, 200),
            _run(s36, "path_aware", 100, 100, 100), _run(s36, "anytime", 50, 150, 70),
            _run(s37, "path_aware", 100, 100, 100), _run(s37, "anytime", 200, 50, 50)]
    for r in runs:
        r["class"] = m.scene_class(r["scene"])
    text = m.report(runs, None)
    s37_part = text.split("added at stop 37 (mars:333-342) alone:")[1].split("The same")[0]
    assert "| 640x480, corners | 1 | 2.00 | 0.50 | 0.50 | NO |" in s37_part
    earlier = text.split("the earlier ones (before stop 36) alone:")[1].split("##")[0]
    assert "| 640x480, corners | 1 | 0.50 | 0.50 | 0.50 | yes |" in earlier
