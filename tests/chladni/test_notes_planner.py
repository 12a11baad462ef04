"""Note library and greedy multi-part note planner (first-order model); ``feedsim chladni notes``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.chladni.notes import (
    NotePlanner,
    PathState,
    PathTracker,
    cost,
    distance_to_polyline,
    note_library,
    path_points,
    plan_notes,
    track_paths,
)
from feedsim.cli import main
from feedsim.planar import builtin_part

STARTS = [(0.12, 0.08), (0.25, 0.30), (0.40, 0.12)]
TARGETS = [(0.16, 0.12), (0.22, 0.26), (0.37, 0.16)]


@pytest.fixture(scope="module")
def small_library():
    return note_library(count=16)


@pytest.fixture(scope="module")
def parts():
    return [builtin_part(n) for n in ("square", "triangle", "R20")]


def test_library_notes_have_unit_peak_and_distinct_shapes(small_library):
    assert len(small_library) == 16
    peaks = [f.peak_density() for f in small_library.fields]
    assert peaks == pytest.approx([1.0] * 16, rel=1e-9)
    # the frame is models/chladni's: the plate centre is the origin (plate-frame (0.25, 0.2))
    f = small_library.fields[5]
    plate_frame = type(f)(f.response, f.kappa, table_spacing_m=f.table_spacing_m)
    assert np.allclose(f.force_density(np.array([[0.0, 0.0]])), plate_frame.force_density(np.array([[0.25, 0.2]])))


def test_greedy_plan_lowers_the_cost_every_note(small_library, parts):
    plan = plan_notes(small_library, parts, STARTS, TARGETS, max_notes=6)
    assert len(plan.notes) >= 1
    assert np.all(np.diff(plan.costs) < 0)  # each accepted note was verified to lower the cost
    assert plan.cost_final < 0.8 * plan.cost_initial
    assert all(small_library.freqs_hz.min() <= n.freq_hz <= small_library.freqs_hz.max() for n in plan.notes)
    # the predicted poses are the first-order model's: replay note by note
    planner = NotePlanner(small_library, parts)
    q = plan.poses[0].copy()
    q[:, :2] -= (0.25, 0.2)
    for k, note in zip(plan.note_index, plan.notes, strict=True):
        q = planner.predict(k, q, note.duration_s)
    assert np.allclose(q[:, :2] + (0.25, 0.2), plan.final_positions, atol=1e-6)


def test_cost_and_paths():
    assert cost(np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[0.0, 1.0], [1.0, 1.0]])) == pytest.approx(1.0)
    pts = path_points(np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.04]]), 0.01)
    assert len(pts) == 8 and np.allclose(pts[-1], [0.03, 0.04])
    d = distance_to_polyline(np.array([[0.01, 0.005], [0.05, 0.02]]), np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.04]]))
    assert d == pytest.approx([0.005, 0.02])


def test_notes_cli_follows_the_contract(capsys):
    rc = main(
        [
            "chladni",
            "notes",
            "--parts",
            "square,triangle",
            "--starts",
            "0.12,0.08;0.25,0.30",
            "--targets",
            "0.16,0.12;0.22,0.26",
            "--max-notes",
            "2",
            "--json",
        ]
    )
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    data = json.loads(out)
    assert {"notes", "predicted_final"} <= set(data)
    assert 1 <= len(data["notes"]) <= 2
    assert all(set(n) == {"freq_hz", "duration_s"} and n["duration_s"] > 0 for n in data["notes"])
    assert np.array(data["predicted_final"]).shape == (2, 2)
    assert data["cost_final"] < data["cost_initial"]


def test_two_note_look_ahead_returns_a_verified_pair(small_library, parts):
    # with single notes disabled (tries=0) the planner must fall back to a pair whose simulated cost is lower
    planner = NotePlanner(small_library, parts, tries=0, pairs=4)
    q = np.column_stack([np.array(STARTS) - (0.25, 0.2), np.zeros(3)])
    t = np.array(TARGETS) - (0.25, 0.2)
    move = planner.step(q, t)
    assert move is not None and len(move) == 2
    (k1, t1, q1), (k2, t2, q2) = move
    assert np.allclose(planner.predict(k1, q, t1), q1) and np.allclose(planner.predict(k2, q1, t2), q2)
    assert cost(q2, t) < cost(q, t)


# -- closed-loop path tracking ----------------------------------------------------------------------

# 15-18 mm paths from the scenario's starts (models/chladni frame, m)
SHORT_PATHS = [
    np.array([[-0.13, -0.12], [-0.12, -0.105]]),
    np.array([[0.0, 0.10], [-0.015, 0.09]]),
    np.array([[0.15, -0.08], [0.14, -0.065]]),
]


@pytest.fixture(scope="module")
def track_library():
    return note_library(count=64, band_hz=(8.0, 800.0))


def test_stacked_rates_match_the_adaptive_quadrature(track_library, parts):
    # all notes at once (fixed 1.5 mm cells, stacked tables) vs the planner's adaptive quadrature per note
    tracker, ref = PathTracker(track_library, parts), NotePlanner(track_library, parts)
    q = np.array([[-0.1, -0.1, 0.3], [0.0, 0.08, -1.0], [0.14, -0.05, 2.0]])
    fast, slow = tracker.rates(q), ref.rates(q)
    assert fast.shape == slow.shape == (64, 3, 3)
    # 1 % of the largest speed: the cells cut the outline to 1.5 mm (measured 0.34 %)
    assert np.abs(fast[..., :2] - slow[..., :2]).max() <= 0.01 * np.abs(slow[..., :2]).max()


def test_durations_reproduce_a_reachable_move(track_library, parts):
    tracker = PathTracker(track_library, parts, ridge_m=0.0)
    q = np.column_stack([[p[0] for p in SHORT_PATHS], np.zeros(3)])
    v = tracker.rates(q)[:, :, :2]
    wanted = 0.02 * v[5] + 0.03 * v[40] + 0.015 * v[60]  # a move some notes make: reachable
    tau = tracker.durations(q, wanted)
    assert np.all(tau >= 0) and 1 <= np.count_nonzero(tau) <= tracker.max_group
    got = np.einsum("k,knc->nc", tau, v)
    assert np.abs(got - wanted).max() <= 0.02 * np.abs(wanted).max()  # NNLS exact up to the 1 ms rounding


def test_carrots_advance_together():
    state = PathState.start([np.array([[0.0, 0.0], [0.02, 0.0]]), np.array([[0.0, 0.1], [0.0, 0.14]])])
    xy = np.array([[0.01, 0.001], [0.0, 0.11]])  # part 1 half-way, part 2 a quarter of the way
    t = state.carrots(xy, 0.004)
    assert state.s_m == pytest.approx([0.01, 0.01], abs=1e-3)
    # the least fraction (0.25) plus 4 mm over the longest path (0.1): both targets at 35 % of their paths
    assert t == pytest.approx(np.array([[0.007, 0.0], [0.0, 0.114]]), abs=1e-9)


def test_closed_loop_tracks_three_paths_in_the_first_order_model(track_library, parts):
    tracker, predictor = PathTracker(track_library, parts), NotePlanner(track_library, parts)
    run = track_paths(tracker, predictor, SHORT_PATHS, max_notes=200)
    ends = np.array([p[-1] for p in SHORT_PATHS])
    assert run.stop_reason == "all paths done"  # measured: 74 notes
    assert np.hypot(*(run.poses[-1, :, :2] - ends).T).max() <= 5e-4  # the stop criterion
    # the goal (RMS <= 3 mm); measured RMS 0.83 mm, max 2.5 mm
    assert run.rms_m <= 3e-3 and run.max_m <= 4e-3
    # every note's poses are the first-order model's from the previous ones
    k, note = run.note_index[0], run.notes[0]
    assert np.allclose(predictor.predict(k, run.poses[0], note.duration_s), run.poses[1])
