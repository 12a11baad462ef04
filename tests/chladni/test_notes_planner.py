"""Note library, the closed-loop path tracker (first-order model) and ``feedsim chladni notes``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.chladni.notes import (
    TRACK_STALL_M,
    TRACK_STALL_NOTES,
    FieldStack,
    NotePredictor,
    PathState,
    PathTracker,
    default_library,
    distance_to_polyline,
    note_library,
    path_points,
    track_paths,
)
from feedsim.cli import main
from feedsim.planar import builtin_part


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


def test_library_built_at_once_equals_the_fields_built_one_by_one(small_library):
    # the vectorised build (all responses and tables at once) vs the per-note construction it replaced
    from feedsim.chladni.modal_field import ModalField, forced_response
    from feedsim.chladni.notes import LIBRARY_SPACING_M, _library_drive

    pts = np.random.default_rng(1).uniform([-0.24, -0.19], [0.24, 0.19], (500, 2))
    for k in (0, 7, 15):
        f = small_library.fields[k]
        resp = forced_response(2, float(small_library.freqs_hz[k]), drive=_library_drive(2))
        base = ModalField(resp, 1.0, rtol=1e-3, table_spacing_m=LIBRARY_SPACING_M)
        ref = base.scaled(1.0 / base.peak_density()).centred()
        assert f.kappa == pytest.approx(ref.kappa, rel=1e-12)
        # the same arithmetic up to summation order: rounding only (1e-12 of the peak)
        assert np.abs(f.force_density(pts) - ref.force_density(pts)).max() <= 1e-12
        assert f.name == f"note {small_library.freqs_hz[k]:.2f} Hz"


def test_paths_and_distances():
    pts = path_points(np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.04]]), 0.01)
    assert len(pts) == 8 and np.allclose(pts[-1], [0.03, 0.04])
    d = distance_to_polyline(np.array([[0.01, 0.005], [0.05, 0.02]]), np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.04]]))
    assert d == pytest.approx([0.005, 0.02])


def _notes_cli(capsys, *args):
    rc = main(["chladni", "notes", *args, "--json"])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    return json.loads(out)


def test_notes_cli_follows_the_contract_with_the_path_tracker(capsys):
    # 4 mm moves (the CLI's straight paths from start to target): the tracker finishes them
    data = _notes_cli(
        capsys, "--parts", "square,triangle", "--starts", "0.12,0.08;0.25,0.30", "--targets", "0.12,0.084;0.247,0.30"
    )
    assert {"notes", "predicted_final"} <= set(data)
    assert all(set(n) == {"freq_hz", "duration_s"} and n["duration_s"] > 0 for n in data["notes"])
    assert data["library_notes"] == 256
    assert all(8.0 - 1e-9 <= n["freq_hz"] <= 800.0 + 1e-9 for n in data["notes"])
    final = np.array(data["predicted_final"])
    assert final.shape == (2, 2)
    assert data["stop_reason"] == "all paths done"
    # the tracker's stop criterion: every part within 0.5 mm of its target (the reported distances are those)
    d = np.hypot(*(final - np.array([[0.12, 0.084], [0.247, 0.30]])).T)
    assert d.max() <= 5e-4 + 1e-6
    assert d == pytest.approx(data["predicted_distance_to_target_m"], abs=2e-6)  # 1e-6 m rounding of the output


def test_notes_cli_replays_in_the_first_order_model(capsys):
    # the CLI's notes, replayed with the library's first-order predictor from the starts, give its predicted_final
    data = _notes_cli(
        capsys,
        "--parts",
        "square,R20",
        "--starts",
        "0.12,0.08;0.40,0.12",
        "--targets",
        "0.123,0.08;0.40,0.123",
        "--max-notes",
        "12",
    )
    lib = default_library()
    pred = NotePredictor(lib, [builtin_part("square"), builtin_part("R20")])
    q = np.array([[0.12 - 0.25, 0.08 - 0.2, 0.0], [0.40 - 0.25, 0.12 - 0.2, 0.0]])
    index = {round(float(f), 9): k for k, f in enumerate(lib.freqs_hz)}
    assert 1 <= len(data["notes"]) <= 12
    for n in data["notes"]:
        q = pred.predict(index[round(n["freq_hz"], 9)], q, n["duration_s"])
    assert np.allclose(q[:, :2] + (0.25, 0.2), data["predicted_final"], atol=2e-6)  # 1e-6 m output rounding


def test_a_part_already_at_its_target_is_done(capsys):
    # a zero-length path (start == target) next to a real one: no division by zero, the other part still moves
    data = _notes_cli(
        capsys, "--parts", "square,triangle", "--starts", "0.12,0.08;0.25,0.30", "--targets", "0.12,0.08;0.25,0.303"
    )
    assert data["stop_reason"] == "all paths done"
    assert max(data["predicted_distance_to_target_m"]) <= 5e-4 + 1e-6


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
    tracker, ref = PathTracker(track_library, parts), NotePredictor(track_library, parts)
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
    tracker, predictor = PathTracker(track_library, parts), NotePredictor(track_library, parts)
    run = track_paths(tracker, predictor, SHORT_PATHS, max_notes=200)
    ends = np.array([p[-1] for p in SHORT_PATHS])
    assert run.stop_reason == "all paths done"  # measured: 74 notes
    assert np.hypot(*(run.poses[-1, :, :2] - ends).T).max() <= 5e-4  # the stop criterion
    # the goal (RMS <= 3 mm); measured RMS 0.83 mm, max 2.5 mm
    assert run.rms_m <= 3e-3 and run.max_m <= 4e-3
    # every note's poses are the first-order model's from the previous ones
    k, note = run.note_index[0], run.notes[0]
    assert np.allclose(predictor.predict(k, run.poses[0], note.duration_s), run.poses[1])


def test_notes_cli_plan_played_open_loop_in_mujoco_lands_where_predicted(capsys):
    # the CLI's notes played in MuJoCo (no re-planning) end where the CLI predicts: measured 0.14 mm after
    # 27 notes; 1 mm (MuJoCo's per-note lag behind the first-order model is <= 0.35 mm, docs) flags a disagreement
    from feedsim.chladni.plant import ChladniPlant, build_scene
    from feedsim.sim.simulation import Simulation

    starts, targets = [(0.12, 0.08), (0.40, 0.12)], [(0.13, 0.09), (0.39, 0.13)]
    data = _notes_cli(
        capsys,
        "--parts",
        "square,R20",
        "--starts",
        ";".join(f"{x},{y}" for x, y in starts),
        "--targets",
        ";".join(f"{x},{y}" for x, y in targets),
        "--max-notes",
        "30",
    )
    assert data["stop_reason"] == "all paths done"
    lib = default_library()
    index = {round(float(f), 9): k for k, f in enumerate(lib.freqs_hz)}
    parts = {"a": builtin_part("square"), "b": builtin_part("R20")}
    plant = ChladniPlant(
        Simulation(build_scene(parts, {n: (x - 0.25, y - 0.2, 0.0) for n, (x, y) in zip(parts, starts, strict=True)})),
        parts,
    )
    for n in data["notes"]:
        plant.run_field(lib.fields[index[round(n["freq_hz"], 9)]], max_time_s=n["duration_s"], settle=False)
    final = plant.poses()[:, :2] + (0.25, 0.2)
    assert np.hypot(*(final - np.array(data["predicted_final"])).T).max() <= 1e-3
    assert np.hypot(*(final - np.array(targets)).T).max() <= 1.5e-3  # and so near the targets (0.5 mm + 1 mm)


# -- set-up 2's hinge and stall detection ----------------------------------------------------------


def test_hinge_is_a_node_of_every_library_note(track_library):
    # set-up 2 is hinged about y = b/2 (y = 0 in the library's frame): W = 0 there for every mode, so every
    # averaged field -grad|W|^2 vanishes on the line (measured 1e-16 of the unit peak: rounding) and beside it
    # pulls towards it (W ~ (y - b/2) g(x)); measured: toward the hinge at >= 98 % of points 1-10 mm off it
    stack = FieldStack.of(track_library)
    xs = np.linspace(-0.24, 0.24, 97)
    on = stack.density(np.column_stack([xs, np.zeros_like(xs)]))
    assert np.abs(on).max() <= 1e-12  # unit-peak fields: 1e-12 of the peak is rounding
    for d in (1e-3, 5e-3, 1e-2):
        up = stack.density(np.column_stack([xs, np.full_like(xs, d)]))[:, :, 1]
        down = stack.density(np.column_stack([xs, np.full_like(xs, -d)]))[:, :, 1]
        # the exceptions are where the slope g(x) across the hinge vanishes and the next order wins
        assert np.mean(up <= 0.0) >= 0.95 and np.mean(down >= 0.0) >= 0.95, d


def test_a_path_across_the_hinge_stalls_instead_of_playing_every_note(track_library):
    # R20 from 50 mm below the hinge to 50 mm above it: it reaches the hinge and stays (no note pushes it
    # across), and the stall window stops the run long before max_notes (before the window: all 400 played)
    part = [builtin_part("R20")]
    tracker, predictor = PathTracker(track_library, part), NotePredictor(track_library, part)
    path = [np.array([[0.05, -0.05], [0.05, 0.05]])]
    run = track_paths(tracker, predictor, path, max_notes=400)
    assert run.stop_reason == "stalled"
    assert len(run.notes) < 400
    y = run.poses[:, 0, 1]
    assert y.max() < 0.01  # never beyond half the part's side (10 mm) above the hinge: it never crossed
    assert abs(y[-1]) < 0.01 and np.hypot(*(run.poses[-1, 0, :2] - path[0][-1])) > 0.04
    # the window: the last 50 notes gained less than 0.5 mm towards the end
    left = np.hypot(*(run.poses[:, 0, :2] - path[0][-1]).T)
    assert left[-51] - left[-1] < TRACK_STALL_M + 1e-12 and TRACK_STALL_NOTES == 50
