"""The 1JAG scenarios log their own metrics over time (issue 8): per throw, and 1jag-map during its throw.

Each test records a short run, reads ``/feedsim/metrics`` back and ties the series to what else the
recording holds (the landing predictions, the ``/tf`` frames, the summary's metrics), so a series
logged at the wrong time, from the wrong state or not at all fails.
"""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.playback.blueprints import MAX_METRIC_VIEWS
from feedsim.playback.summary import metric_groups, split_metrics
from feedsim.recording.reader import read_recording
from feedsim.runner import run_scenario

PER_THROW = ("r1_m", "r1_pred_m", "abs_dr1_mm", "edge1", "edge1_pred", "same_edge_fraction")
FLIGHT = ("r_m", "r_minus_r1_pred_mm", "psi_to_landing_rad")
# The part creeps a few micrometres between the start of the settle test (the checks' R1, which the
# per-throw sample logs) and the end of the throw's last 0.25 s rollout chunk (the sample's time, and
# the /tf frame there; 1jag-map's last per-frame sample): measured 5-6 um; 20 um leaves margin and is
# 150x below the checks' 3 mm.
CREEP_TOL_M = 2e-5
# |dR1| logged in mm from the same R1 and R1_pred the summary takes in m: *1e3 and /1e3 rounding only
MM_REL_TOL = 1e-12


def _record(tmp_path, name, seed, **overrides):
    path = tmp_path / f"{name}.mcap"
    s = run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, out=path)
    return s, read_recording(path)


def _own_series_in_views(rec, names):
    # the blueprint plots a metric with >= 2 samples in its unit group's view; <= MAX_METRIC_VIEWS
    # groups means every group keeps a view of its own (more would share a "more metrics" view)
    series, once = split_metrics(rec.metrics)
    assert set(names) <= set(series)
    assert not once  # the runner writes no end-of-run sample for a scenario with time series
    assert len(metric_groups(series)) <= MAX_METRIC_VIEWS


@pytest.mark.parametrize(
    ("name", "seed", "throws"), [("1jag-triangle", 3, 4), ("1jag-bracket", 1, 3), ("1jag-basin", 2, 3)]
)
def test_every_throw_logs_its_landing_against_the_map(tmp_path, name, seed, throws):
    s, rec = _record(tmp_path, name, seed, throws=throws)
    landings = [p for p in rec.predictions if p["label"] == "landing"]
    n = s["metrics"]["throws"]
    assert n == throws and len(landings) == n  # every throw predicted (valid map) here
    _own_series_in_views(rec, PER_THROW)
    t = rec.metrics["r1_m"][0]
    assert len(t) == n and np.all(np.diff(t) > 0)
    for m in PER_THROW:
        assert np.array_equal(rec.metrics[m][0], t)  # one message per throw
    # logged when the throw has settled: the simulated time its landing prediction was issued
    assert np.array_equal(t, [p["issued_t_s"] for p in landings])
    assert np.all(t >= [p["t_s"] for p in landings])
    # the predicted R1 is the prediction's; the simulated landing is the settled part's R
    assert np.array_equal(rec.metrics["r1_pred_m"][1], [p["pos_m"][0] for p in landings])
    k = rec.frame_names.index("part")
    at = np.argmin(np.abs(rec.tf_times_s[None, :] - t[:, None]), axis=1)  # the /tf frame of each sample
    assert np.allclose(rec.tf_times_s[at], t, rtol=0, atol=1e-9)  # a throw's rollouts end on a frame (ns stamps)
    # the body frame is the centre of mass (x = R): the part's R at that frame, crept from R1
    assert np.allclose(rec.metrics["r1_m"][1], rec.positions[at, k, 0], rtol=0, atol=CREEP_TOL_M)
    same = rec.metrics["edge1"][1] == rec.metrics["edge1_pred"][1]
    assert np.array_equal(rec.metrics["same_edge_fraction"][1], np.cumsum(same) / np.arange(1, n + 1))
    assert rec.metrics["same_edge_fraction"][1][-1] == s["metrics"]["same_edge_fraction"]
    dr = rec.metrics["abs_dr1_mm"][1]
    assert np.array_equal(np.isnan(dr), ~same)  # |dR1| only where the edges agree (as the checks)
    want = np.abs(rec.metrics["r1_m"][1] - rec.metrics["r1_pred_m"][1]) * 1e3
    assert np.allclose(dr[same], want[same], rtol=MM_REL_TOL, atol=0)
    if same.any():  # the checks' R1 itself: the summary's median and max |dR1| to rounding
        assert np.isclose(np.nanmedian(dr) / 1e3, s["metrics"]["median_abs_dr1_m"], rtol=MM_REL_TOL, atol=0)
        assert np.isclose(np.nanmax(dr) / 1e3, s["metrics"]["max_abs_dr1_m"], rtol=MM_REL_TOL, atol=0)


def test_map_logs_the_throw_at_every_frame(tmp_path):
    s, rec = _record(tmp_path, "1jag-map", 0)
    m = s["metrics"]
    _own_series_in_views(rec, FLIGHT)
    t = rec.metrics["r_m"][0]
    assert np.allclose(t, rec.tf_times_s[1:], rtol=0, atol=1e-9)  # every recorded frame after t = 0 (ns stamps)
    assert len(t) >= 10
    k = rec.frame_names.index("part")
    # the part's R is its body frame's x (the frame is at the centre of mass); 1e-12 m: float rounding
    # of the joint reference in the body's world position
    assert np.allclose(rec.metrics["r_m"][1], rec.positions[1:, k, 0], rtol=0, atol=1e-12)
    want = (rec.metrics["r_m"][1] - m["r1_pred_m"]) * 1e3
    assert np.allclose(rec.metrics["r_minus_r1_pred_mm"][1], want, rtol=0, atol=1e-12)  # mm: rounding only
    # it ends at the landing error the checks compare
    assert abs(rec.metrics["r_minus_r1_pred_mm"][1][-1] / 1e3 - (m["r1_m"] - m["r1_pred_m"])) <= CREEP_TOL_M
    assert abs(rec.metrics["psi_to_landing_rad"][1][-1]) < 0.05  # the settle test's flatness bound (analyse)


def test_map_recording_is_byte_identical_for_the_same_seed(tmp_path):
    a = run_scenario("1jag-map", seed=7, out=tmp_path / "a.mcap")
    b = run_scenario("1jag-map", seed=7, out=tmp_path / "b.mcap")
    assert a["metrics"] == b["metrics"]
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


@pytest.mark.slow  # the triangle's 151-throw release-rate schedule: ~50 s
def test_design_logs_every_throw_of_the_schedule(tmp_path):
    s, rec = _record(tmp_path, "1jag-design", 0)
    n = s["metrics"]["throws"]
    _own_series_in_views(rec, PER_THROW)
    t = rec.metrics["r1_m"][0]
    landings = [p for p in rec.predictions if p["label"] == "landing"]
    assert len(t) == len(landings) and len(t) >= n - 2  # a throw the map cannot predict gets no sample
    assert np.all(np.diff(t) > 0)
    assert rec.metrics["edge1"][1][-1] == s["metrics"]["final_edge"]
