"""chladni-notes: three parts follow their own paths on one plate, steered by a sequence of notes.

After Zhou, Sariola, Latifi & Liimatainen (Nat. Commun. 7, 12764, 2016): one actuator, many parts, the
note (drive frequency) and its duration chosen again after every move from the measured positions.
Prediction (pure, :mod:`feedsim.chladni.notes`): a library of averaged fields of set-up 2 (rod at
(0.18, 0.07) m, off both mirror lines; ``library_notes`` notes log-spaced over 8..``band_max_hz`` Hz,
unit peak); at the measured poses the velocity of every part under every note (all notes at once), the
wanted move of each part to its carrot (the same fraction of every path, ``lookahead_m`` ahead on the
longest), and the note durations (non-negative least squares, a few notes) whose summed first-order
move matches it; the first-order model predicts the poses after each note.
Simulation: each note's field acts on the parts in MuJoCo (frictionless averaged support with viscous
drag, field through ``xfrc_applied``); the tracker then plans again from the simulated poses (closed
loop, as Zhou et al. tracked the parts with a camera).
Checks: after every note MuJoCo agrees with the first-order prediction from the same poses (1 mm,
1 deg) and so in its largest distance to the paths; MuJoCo's path-tracking RMS and end distances agree
with the planner's own first-order forecast of the whole closed loop; every part ends within 2 mm of
its path's end and the RMS tracking error is at most 3 mm (the goal).

Metrics over time (``/feedsim/metrics``, one sample at the end of every note):
``part<i>_path_distance_m`` (each part's distance from its path, m: the tracking error, whose RMS and
maximum are ``tracking_error_rms_m`` and ``tracking_error_max_m``),
``note_position_error_vs_first_order_m`` and ``note_orientation_error_vs_first_order_rad`` (MuJoCo
against the note's first-order prediction from the same poses, the largest over the parts: the values
whose maximum the checks take) and ``note_freq_hz`` (the note just played, Hz).
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.notes import (
    LIBRARY_BAND_HZ,
    LIBRARY_COUNT,
    TRACK_LOOKAHEAD_M,
    TRACK_RIDGE_M_S,
    NotePredictor,
    PathTracker,
    distance_to_polyline,
    note_library,
    planner_model,
    track_paths,
)
from feedsim.planar import builtin_names, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

STEP_POS_TOL_M = 1e-3  # MuJoCo vs first order over one note: the drag lag v * 5 ms <= 0.5 mm, twice that
STEP_THETA_TOL_RAD = math.radians(1.0)
# closed loop, MuJoCo vs the planner's own forecast of the loop: per-note differences (<= 0.35 mm measured)
# change later note choices, so the loops' RMS and end distances differ by up to ~0.3 mm (seeds 0-4); 1 mm
# flags a systematic disagreement.  (Their maxima, single samples, differed by up to 1.2 mm: not checked.)
LOOP_TOL_M = 1e-3
GOAL_END_M = 2e-3  # the goal: every part within 2 mm of its path's end
GOAL_RMS_M = 3e-3  # and RMS path-tracking error <= 3 mm

# default paths, models/chladni frame (origin at the plate centre, m): one per part, 5-6 cm long
PATHS = (
    np.array([[-0.13, -0.12], [-0.11, -0.09], [-0.09, -0.08]]),
    np.array([[0.0, 0.10], [-0.02, 0.08], [-0.03, 0.06]]),
    np.array([[0.15, -0.08], [0.13, -0.06], [0.12, -0.04]]),
)


def _parts(text: str) -> str:
    from feedsim.errors import InputError

    names = [s.strip() for s in text.split(",")]
    if len(names) != 3 or any(n not in builtin_names() for n in names):
        raise InputError(f"expected three built-in part names separated by commas, got {text!r}")
    return ",".join(names)


def setup(p: Params):
    """The note library (pure, deterministic; shared by a sweep worker's runs)."""
    return note_library(count=p.library_notes, band_hz=(8.0, p.band_max_hz))


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, build_scene, pose_error

    p = ctx.params
    library = ctx.prepared
    names = [f"part{i + 1}" for i in range(3)]
    parts = {n: builtin_part(s) for n, s in zip(names, p.parts.split(","), strict=True)}
    # the seed shifts every path by up to 5 mm
    jitter = ctx.rng.uniform(-0.005, 0.005, (3, 2))
    paths = [path + j for path, j in zip(PATHS, jitter, strict=True)]
    starts = {n: (float(w[0, 0]), float(w[0, 1]), 0.0) for n, w in zip(names, paths, strict=True)}
    sim = ctx.simulate(build_scene(parts, starts))
    plant = ChladniPlant(sim, parts, field_speed_m_s=p.field_speed_m_s)
    model = planner_model(plant.field_speed_m_s)
    predictor = NotePredictor(library, list(parts.values()), model=model)
    tracker = PathTracker(library, list(parts.values()), model=model, ridge_m=p.ridge_m_s)
    kw = dict(lookahead_m=p.lookahead_m, max_notes=p.max_notes, start_poses=plant.poses())

    # the planner's forecast of the whole closed loop (first-order model as the plant)
    forecast = track_paths(tracker, predictor, paths, **kw)
    for i, n in enumerate(names):
        ctx.predict_trajectory(n, 0.0, np.column_stack([paths[i], np.zeros(len(paths[i]))]), label="path")
        pts = forecast.poses[:, i, :2]
        ctx.predict_trajectory(n, 0.0, np.column_stack([pts, np.zeros(len(pts))]), label="first_order_loop")

    step_pos, step_th, pred_track = [], [], []

    def measure(k: int, tau: float, q: np.ndarray) -> np.ndarray:
        pred = predictor.predict(k, q, tau)
        f = library.fields[k]
        r = plant.run_field(f, max_time_s=tau, settle=False, name=f.name)
        dp, dt = pose_error(r.poses, pred, 2 * math.pi)
        step_pos.append(float(dp.max()))
        step_th.append(float(dt.max()))
        pred_track.extend(float(distance_to_polyline(pred[i : i + 1, :2], w)[0]) for i, w in enumerate(paths))
        for i, n in enumerate(names):
            ctx.predict_pose(n, r.t_end_s, *plant.body_pose_for(n, pred[i]), label="after_note")
        sim.event("note", f"{f.name} for {tau:.3f} s", freq_hz=float(library.freqs_hz[k]), duration_s=tau)
        if sim.recorder is not None:
            dist = {
                f"{n}_path_distance_m": float(distance_to_polyline(r.poses[i : i + 1, :2], w)[0])
                for i, (n, w) in enumerate(zip(names, paths, strict=True))
            }
            sim.metrics(
                **dist,
                note_position_error_vs_first_order_m=step_pos[-1],
                note_orientation_error_vs_first_order_rad=step_th[-1],
                note_freq_hz=float(library.freqs_hz[k]),
            )
        return r.poses

    run_ = track_paths(tracker, predictor, paths, measure=measure, **kw)
    ends = np.array([w[-1] for w in paths])
    end_mj = np.hypot(*(run_.poses[-1, :, :2] - ends).T)
    end_fo = np.hypot(*(forecast.poses[-1, :, :2] - ends).T)
    checks = [
        Check.close("max_note_position_error_vs_first_order_m", 0.0, max(step_pos, default=0.0), STEP_POS_TOL_M),
        Check.close(
            "max_note_orientation_error_vs_first_order_rad", 0.0, max(step_th, default=0.0), STEP_THETA_TOL_RAD
        ),
        Check.close("tracking_rms_vs_first_order_loop_m", forecast.rms_m, run_.rms_m, LOOP_TOL_M),
        # same loop, each note predicted from the measured poses: |d(p) - d(p')| <= |p - p'| bounds the difference
        Check.close("tracking_max_vs_first_order_m", max(pred_track, default=0.0), run_.max_m, STEP_POS_TOL_M),
        Check.close("end_distance_max_vs_first_order_loop_m", float(end_fo.max()), float(end_mj.max()), LOOP_TOL_M),
        Check("parts_end_within_2mm", GOAL_END_M, float(end_mj.max()), "at most", bool(end_mj.max() <= GOAL_END_M)),
        Check("tracking_rms_within_3mm", GOAL_RMS_M, run_.rms_m, "at most", bool(run_.rms_m <= GOAL_RMS_M)),
    ]
    notes = [
        f"MuJoCo: {len(run_.notes)} notes played ({run_.stop_reason}); path-tracking error RMS "
        f"{run_.rms_m * 1e3:.2f} mm, max {run_.max_m * 1e3:.2f} mm; distance to the path ends "
        + ", ".join(f"{d * 1e3:.2f}" for d in end_mj)
        + " mm",
        f"first-order forecast of the closed loop: {len(forecast.notes)} notes ({forecast.stop_reason}); RMS "
        f"{forecast.rms_m * 1e3:.2f} mm, max {forecast.max_m * 1e3:.2f} mm; ends "
        + ", ".join(f"{d * 1e3:.2f}" for d in end_fo)
        + " mm",
        f"library: {len(library)} notes of set-up 2, 8..{p.band_max_hz:.0f} Hz, rod at (0.18, 0.07) m (assumed, off "
        "the plate's mirror lines); every note also pulls the parts to its node lines and the hinge, so most moves "
        "are a few notes whose pulls partly cancel",
    ]
    return ScenarioResult(
        metrics={
            "notes_played": len(run_.notes),
            "tracking_error_rms_m": run_.rms_m,
            "tracking_error_max_m": run_.max_m,
            "end_distance_max_m": float(end_mj.max()),
            "predicted_notes": len(forecast.notes),
            "predicted_tracking_error_rms_m": forecast.rms_m,
            "predicted_tracking_error_max_m": forecast.max_m,
            "predicted_end_distance_max_m": float(end_fo.max()),
            "max_note_position_error_m": max(step_pos, default=0.0),
            "total_note_time_s": float(sum(n.duration_s for n in run_.notes)),
            "library_notes": len(library),
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-notes",
    device="chladni",
    description="three parts follow given paths on one plate, steered by notes re-planned after every move "
    "(closed loop on the measured poses)",
    params=(
        Param("parts", str, "square,triangle,R20", help="three built-in planar parts", check=_parts),
        Param("library_notes", int, LIBRARY_COUNT, help="notes in the library (log-spaced)", minimum=8, maximum=512),
        Param(
            "band_max_hz",
            float,
            LIBRARY_BAND_HZ[1],
            unit="Hz",
            help="top of the library's band",
            minimum=50.0,
            maximum=1500.0,
        ),
        Param(
            "lookahead_m",
            float,
            TRACK_LOOKAHEAD_M,
            unit="m",
            help="carrot ahead on the longest path",
            minimum=5e-4,
            maximum=0.02,
        ),
        Param(
            "ridge_m_s",
            float,
            TRACK_RIDGE_M_S,
            unit="m/s",
            help="penalty on note time in the duration fit (keeps moves short when unreachable)",
            minimum=0.0,
            maximum=0.05,
        ),
        Param("max_notes", int, 400, help="most notes to play", minimum=1, maximum=2000),
        Param(
            "field_speed_m_s",
            float,
            0.1,
            unit="m/s",
            help="part speed in a unit-peak field (sigma / gamma)",
            minimum=0.005,
            maximum=0.5,
        ),
    ),
    run=run,
    setup=setup,
    setup_params=("library_notes", "band_max_hz"),
)
