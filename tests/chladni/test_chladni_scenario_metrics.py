"""The Chladni scenarios log their own metrics over time (issue 8): at 10 Hz, and per field or note.

Each test records a short run (the scenario's smallest settings the other tests use), reads
``/feedsim/metrics`` back and ties the series to the run's summary: the per-field errors against the
first-order prediction are the values the checks take the maximum of, the 10 Hz series end where
the final metrics are, and every series sits in a view of its unit group.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.plant import SETTLE_SPEED_M_S, SETTLE_SPIN_RAD_S
from feedsim.playback.blueprints import MAX_METRIC_VIEWS
from feedsim.playback.summary import metric_groups, split_metrics
from feedsim.recording.reader import read_recording
from feedsim.runner import run_scenario

RATE_HZ = 10.0  # every 10th recorded frame at the default 100 Hz /tf rate
STEP = ("step_position_error_vs_first_order_m", "step_orientation_error_vs_first_order_rad")
# The last 10 Hz sample is at most 0.1 s before a field's end, inside the settle test's 0.2 s at rest
# (speed and spin checked every 20 ms): within 0.1 s x the settle speed (spin) of the final pose,
# doubled for the motion between two checks.
LAST_POS_TOL_M = 2 * SETTLE_SPEED_M_S / RATE_HZ
LAST_THETA_TOL_RAD = 2 * SETTLE_SPIN_RAD_S / RATE_HZ


def _record(tmp_path, name, seed=0, *, must_pass=True, **overrides):
    path = tmp_path / f"{name}.mcap"
    s = run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, out=path)
    assert s["passed"] or not must_pass, s["checks"]
    return s, read_recording(path)


def _checked(s, name):
    return next(c["simulated"] for c in s["checks"] if c["name"] == name)


def _series(rec, names, *, at_rate=(), min_samples=2):
    """Every name a plotted series (>= min_samples samples, increasing times); those in ``at_rate``
    sampled at 10 Hz; the unit groups few enough for a view each."""
    series, once = split_metrics(rec.metrics)
    assert set(names) <= set(series), sorted(set(names) - set(series))
    assert not once  # the runner writes no end-of-run sample for a scenario with time series
    assert len(metric_groups(series)) <= MAX_METRIC_VIEWS
    for n in names:
        t = rec.metrics[n][0]
        assert len(t) >= min_samples and np.all(np.diff(t) > 0), n
    for n in at_rate:
        dt = np.diff(rec.metrics[n][0])
        assert np.allclose(dt, 1.0 / RATE_HZ, rtol=0, atol=1e-6), n  # ns stamps of 10 frames at 0.01 s
    return {n: rec.metrics[n][1] for n in names}


def _field_steps(v, fields):
    assert np.all(np.diff(v) >= 0) and v[0] == 1 and v[-1] == fields
    assert np.array_equal(np.unique(v), np.arange(1, fields + 1))  # every field sampled


def test_orient(tmp_path):
    s, rec = _record(tmp_path, "chladni-orient")
    m = s["metrics"]
    v = _series(rec, ("orientation_error_to_plan_rad", "field_step"), at_rate=("field_step",), min_samples=50)
    _field_steps(v["field_step"], m["squeezes"])
    assert v["orientation_error_to_plan_rad"][0] > 10 * v["orientation_error_to_plan_rad"][-1]  # it gets oriented
    assert abs(v["orientation_error_to_plan_rad"][-1] - m["final_orientation_error_rad"]) <= LAST_THETA_TOL_RAD
    step = _series(rec, STEP)
    assert len(step[STEP[0]]) == m["squeezes"]
    assert step[STEP[0]].max() == m["max_step_position_error_m"]
    assert step[STEP[1]].max() == m["max_step_orientation_error_rad"]


def test_grammar(tmp_path):
    s, rec = _record(tmp_path, "chladni-grammar", 3, part="R30", samples=11)
    m = s["metrics"]
    names = ("position_error_to_target_m", "orientation_error_to_target_rad", "field_step")
    v = _series(rec, names, at_rate=names, min_samples=50)
    _field_steps(v["field_step"], m["fields_run"])
    assert abs(v["position_error_to_target_m"][-1] - m["final_position_error_m"]) <= LAST_POS_TOL_M
    assert abs(v["orientation_error_to_target_rad"][-1] - m["final_orientation_error_rad"]) <= LAST_THETA_TOL_RAD
    step = _series(rec, STEP, min_samples=m["fields_run"])
    assert step[STEP[0]].max() == m["max_step_position_error_m"]
    assert step[STEP[1]].max() == m["max_step_orientation_error_rad"]


def test_rectangles(tmp_path):
    s, rec = _record(tmp_path, "chladni-rectangles", 0, part="R10", samples=11)
    m = s["metrics"]
    table = ("position_error_to_table2_m", "orientation_error_to_table2_rad")
    v = _series(rec, ("orientation_error_to_stable_rad", "field_step", *table), at_rate=table, min_samples=20)
    _field_steps(v["field_step"], 9)  # S, then two fields per operator AB, BA, CD, DC
    t_s = rec.metrics["orientation_error_to_stable_rad"][0]
    assert np.all(t_s < rec.metrics[table[0]][0][0])  # Table 1's during S, Table 2's after it
    assert v["orientation_error_to_stable_rad"][-1] <= m["table1_stable_orientation_error_rad"] + LAST_THETA_TOL_RAD
    # at the end of the last operator the part is at the equilibrium Table 3 predicted for it
    assert v[table[0]][-1] <= m["table2_max_position_error_m"] + LAST_POS_TOL_M
    step = _series(rec, STEP, min_samples=9)
    assert step[STEP[0]].max() == m["max_step_position_error_m"]
    assert step[STEP[1]].max() == m["max_step_orientation_error_rad"]


def test_sort(tmp_path):
    s, rec = _record(tmp_path, "chladni-sort")
    m = s["metrics"]
    v = _series(rec, ("small_x_m", "large_x_m", "field_step"), at_rate=("small_x_m",), min_samples=30)
    _field_steps(v["field_step"], 2)
    assert abs(v["small_x_m"][-1] - m["small_final_x_m"]) <= LAST_POS_TOL_M
    assert abs(v["large_x_m"][-1] - m["large_final_x_m"]) <= LAST_POS_TOL_M
    step = _series(rec, STEP)
    assert step[STEP[0]].max() == m["max_position_error_m"]
    assert step[STEP[1]].max() == m["max_orientation_error_rad"]


def test_sort_recording_is_byte_identical_for_the_same_seed(tmp_path):
    run_scenario("chladni-sort", seed=4, out=tmp_path / "a.mcap")
    run_scenario("chladni-sort", seed=4, out=tmp_path / "b.mcap")
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


def test_pipeline(tmp_path):
    s, rec = _record(tmp_path, "chladni-pipeline", 0, n_parts=2)
    m = s["metrics"]
    err = [
        (f"part{k}_position_error_to_unique_pose_m", f"part{k}_orientation_error_to_unique_pose_rad") for k in (0, 1)
    ]
    flat = [n for pair in err for n in pair]
    v = _series(rec, (*flat, "field_step"), at_rate=flat, min_samples=50)
    _field_steps(v["field_step"], m["fields_run"])
    on = [~np.isnan(v[p]) for p, _ in err]  # null while a part is off the plate
    for (_, th), o in zip(err, on, strict=True):
        assert np.array_equal(o, ~np.isnan(v[th]))
    assert on[0][0] and not on[0][-1]  # part0 from the first G, fed out after its second
    assert not on[1][0] and on[1][-1]  # part1 waits for the second cycle
    last = max(float(v[p][o][-1]) for (p, _), o in zip(err, on, strict=True))
    assert abs(last - m["max_final_position_error_m"]) <= LAST_POS_TOL_M
    per_field = _series(rec, (*STEP, "parts_posed"), min_samples=m["fields_run"])
    assert per_field["parts_posed"][-1] == m["parts_posed"]
    assert per_field[STEP[0]].max() == _checked(s, "max_step_position_error_vs_first_order_m")
    assert per_field[STEP[1]].max() == _checked(s, "max_step_orientation_error_vs_first_order_rad")


def test_notes(tmp_path):
    # six notes: the parts are far from their path ends (the end checks fail); the note checks hold
    s, rec = _record(tmp_path, "chladni-notes", must_pass=False, library_notes=24, max_notes=6)
    m = s["metrics"]
    dist = tuple(f"part{i}_path_distance_m" for i in (1, 2, 3))
    names = (*dist, "note_position_error_vs_first_order_m", "note_orientation_error_vs_first_order_rad", "note_freq_hz")
    v = _series(rec, names, min_samples=m["notes_played"])
    assert len(v["note_freq_hz"]) == m["notes_played"]
    d = np.column_stack([v[n] for n in dist])  # (notes, parts): the tracking error after each note
    assert d.max() == m["tracking_error_max_m"]
    assert math.isclose(float(np.sqrt(np.mean(d**2))), m["tracking_error_rms_m"], rel_tol=1e-12)  # summation order
    assert v["note_position_error_vs_first_order_m"].max() == m["max_note_position_error_m"]


def test_modes(tmp_path):
    s, rec = _record(tmp_path, "chladni-modes", setup=2, parts="square")
    m = s["metrics"]
    names = ("part1_node_line_distance_m", "max_speed_across_node_line_m_s")
    v = _series(rec, names, at_rate=names, min_samples=50)
    assert v[names[0]][0] > 10 * v[names[0]][-1]  # it drifts onto the line
    assert abs(v[names[0]][-1] - m["max_node_distance_m"]) <= LAST_POS_TOL_M  # one part: the max is its own
    assert v[names[1]][-1] <= 2 * SETTLE_SPEED_M_S  # at rest across the line (2x: between two checks)
