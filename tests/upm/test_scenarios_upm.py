"""Small seeded runs of the UPM scenarios asserting what they must achieve."""

from __future__ import annotations

import numpy as np

from feedsim.runner import run_scenario


def _metrics(summary):
    return summary["metrics"], {c["name"]: c for c in summary["checks"]}


def test_bowtie_short_run_tracks_the_curve():
    s = run_scenario("upm-bowtie", seed=1, overrides={"loops": "0.03", "n_predict": "6"}, record=False)
    m, checks = _metrics(s)
    assert m["loops_completed"] >= 0.03
    assert m["fell_off"] == 0
    assert m["rms_tracking_error_m"] < 0.006  # goal 5 mm; short runs measure 4-5 mm
    assert m["rms_spacing_error_m"] < 0.006  # equidistant within the tracking error
    assert m["focused_along_sim_m"] > 0.002  # jets move the focused penny along their direction
    assert np.isfinite(m["loop_time_s"])
    assert checks["no_penny_fell_off"]["passed"]


def test_sort_two_chips_reach_opposite_halves(tmp_path):
    s = run_scenario(
        "upm-sort",
        seed=3,
        overrides={"n_chips": "2", "start_half_m": "0.06", "max_time_s": "10", "n_predict": "4"},
        out=tmp_path / "sort.mcap",
    )
    m, checks = _metrics(s)
    assert (tmp_path / "sort.mcap").stat().st_size > 0
    assert m["chips_sorted"] + m["chips_fell_off"] == 2
    assert m["sort_time_s"] <= 10.0
    assert checks["chips_on_correct_half"]["passed"]
