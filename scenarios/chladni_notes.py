"""chladni-notes: three parts follow their own paths on one plate, steered by a sequence of notes.

After Zhou, Sariola, Latifi & Liimatainen (Nat. Commun. 7, 12764, 2016): one actuator, many parts,
the note (drive frequency) chosen at every step to move every part toward its target.
Prediction (pure, :mod:`feedsim.chladni.notes`): the greedy planner picks, from the 64-note library of
averaged fields (set-up 2, 8..400 Hz, unit peak), the note and duration that lower the cost
sum_i |p_i - t_i|^2 most, the targets t_i being each part's next waypoint on its path (10 mm apart;
a waypoint counts as reached within 5 mm); the first-order model predicts the poses after the note.
When no single note lowers the cost the planner may play a pair of notes (two-note look-ahead).
Simulation: the note's field acts on the parts in MuJoCo (frictionless averaged support with viscous
drag, field through ``xfrc_applied``); the planner then starts again from the simulated poses
(closed loop, as Zhou et al. tracked the parts with a camera).
Checks: after every note MuJoCo agrees with the first-order prediction from the same poses
(1 mm, 1 deg); the cost to the final waypoints falls.  Reported: path-tracking error (distance of the
parts to their paths after every note: RMS and maximum), distance to the path ends, notes played.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.notes import NotePlanner, cost, distance_to_polyline, note_library, path_points, planner_model
from feedsim.planar import builtin_names, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

STEP_POS_TOL_M = 1e-3  # MuJoCo vs first order over one note: the drag lag v * 5 ms <= 0.5 mm, twice that
STEP_THETA_TOL_RAD = math.radians(1.0)
WAYPOINT_SPACING_M = 0.01
REACHED_M = 0.005

# default paths, models/chladni frame (origin at the plate centre, m): one per part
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
    return note_library(count=p.library_notes)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, build_scene, pose_error

    p = ctx.params
    library = ctx.prepared
    names = [f"part{i + 1}" for i in range(3)]
    parts = {n: builtin_part(s) for n, s in zip(names, p.parts.split(","), strict=True)}
    paths = list(PATHS)
    # the seed jitters the start of every path by up to 5 mm (the rest of the path moves with it)
    jitter = ctx.rng.uniform(-0.005, 0.005, (3, 2))
    paths = [path + j for path, j in zip(paths, jitter, strict=True)]
    waypoints = [path_points(path, WAYPOINT_SPACING_M) for path in paths]
    starts = {n: (float(w[0, 0]), float(w[0, 1]), 0.0) for n, w in zip(names, waypoints, strict=True)}
    sim = ctx.simulate(build_scene(parts, starts))
    plant = ChladniPlant(sim, parts, field_speed_m_s=p.field_speed_m_s)
    planner = NotePlanner(library, list(parts.values()), model=planner_model(plant.field_speed_m_s))
    for n, path in zip(names, paths, strict=True):
        ctx.predict_trajectory(n, 0.0, np.column_stack([path, np.zeros(len(path))]), label="path")

    ends = np.array([w[-1] for w in waypoints])
    idx = np.ones(3, dtype=int)  # next waypoint of each part
    q = plant.poses()
    cost0 = cost(q, ends)
    track, step_pos, step_th, played = [], [], [], []
    reason = "max_notes"
    while len(played) < p.max_notes:
        for i in range(3):
            while idx[i] < len(waypoints[i]) - 1 and np.hypot(*(q[i, :2] - waypoints[i][idx[i]])) < REACHED_M:
                idx[i] += 1
        if all(np.hypot(*(q[i, :2] - waypoints[i][-1])) < REACHED_M for i in range(3)):
            reason = "all paths done"
            break
        targets = np.array([waypoints[i][idx[i]] for i in range(3)])
        nxt = planner.step(q, targets)
        if nxt is None:
            reason = "no note or pair of notes lowers the cost"
            break
        if len(played) + len(nxt) > p.max_notes:
            break
        start = q
        for n_in_move, (k, tau, pred) in enumerate(nxt):
            if n_in_move:  # the pair's second note: re-predict from the simulated poses (closed loop)
                pred = planner.predict(k, start, tau)
            f = library.fields[k]
            r = plant.run_field(f, max_time_s=tau, settle=False, name=f.name)
            q = r.poses
            dp, dt = pose_error(q, pred, 2 * math.pi)
            step_pos.append(float(dp.max()))
            step_th.append(float(dt.max()))
            played.append((float(library.freqs_hz[k]), tau))
            for i, n in enumerate(names):
                ctx.predict_pose(n, r.t_end_s, *plant.body_pose_for(n, pred[i]), label="after_note")
                track.append(float(distance_to_polyline(q[i : i + 1, :2], paths[i])[0]))
            sim.event("note", f"{f.name} for {tau:.3f} s", freq_hz=float(library.freqs_hz[k]), duration_s=tau)
            start = q
    cost1 = cost(q, ends)
    end_dist = np.hypot(q[:, 0] - ends[:, 0], q[:, 1] - ends[:, 1])
    track_arr = np.array(track) if track else np.zeros(1)
    checks = [
        Check.close("max_note_position_error_vs_first_order_m", 0.0, max(step_pos, default=0.0), STEP_POS_TOL_M),
        Check.close(
            "max_note_orientation_error_vs_first_order_rad", 0.0, max(step_th, default=0.0), STEP_THETA_TOL_RAD
        ),
        Check("cost_to_path_ends_falls", True, cost1 < cost0, f"{cost0:.3g} -> {cost1:.3g} m^2", cost1 < cost0),
    ]
    notes = [
        f"{len(played)} notes played ({reason}); path-tracking error RMS {np.sqrt(np.mean(track_arr**2)) * 1e3:.1f} "
        f"mm, max {track_arr.max() * 1e3:.1f} mm; distance to the path ends "
        + ", ".join(f"{d * 1e3:.1f}" for d in end_dist)
        + " mm",
        "greedy one-note look-ahead on the summed squared distance to the next waypoints; set-up 2's fields all pull "
        "toward the hinge (y = 0 here) and toward their node lines, so paths across those lines are followed only "
        "as far as some note moves all three parts the right way at once",
    ]
    return ScenarioResult(
        metrics={
            "notes_played": len(played),
            "tracking_error_rms_m": float(np.sqrt(np.mean(track_arr**2))),
            "tracking_error_max_m": float(track_arr.max()),
            "end_distance_max_m": float(end_dist.max()),
            "cost_initial_m2": cost0,
            "cost_final_m2": cost1,
            "max_note_position_error_m": max(step_pos, default=0.0),
            "library_notes": len(library),
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-notes",
    device="chladni",
    description="three parts follow given paths on one plate, steered by a greedy sequence of notes (closed loop)",
    params=(
        Param("parts", str, "square,triangle,R20", help="three built-in planar parts", check=_parts),
        Param("library_notes", int, 64, help="notes in the library (log-spaced 8..400 Hz)", minimum=8, maximum=256),
        Param("max_notes", int, 40, help="most notes to play", minimum=1, maximum=400),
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
    setup_params=("library_notes",),
)
