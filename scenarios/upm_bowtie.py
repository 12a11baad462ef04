"""upm-bowtie: three pennies follow one bowtie curve on the UPM while staying equidistant (§4).

Curve (world xy, m): ``x = a sin(s)``, ``y = b sin(2 s)``, arc-length parametrised.  Penny k's
goal is the curve point at arc length ``sigma(t) + k L / 3`` (L = curve length), so the goals
stay equidistant along the curve.  ``sigma`` advances in time at ``goal_speed_m_s``, except
while some penny is farther than ``hold_gate_m`` from its goal (then the goals wait).  The
controller applies one jet per penny in turn (round robin), aimed from the tracked pose (with
``pipelined``, the camera frame taken while the previous jet ran, as in the paper: "a jet is
executed in parallel with part tracking and motion computation for the next part") at the
penny's goal ``lead_s`` ahead.  The tracking error is sampled for all three pennies after
every jet: true position against the goal at that instant.

Prediction: the flat-disc Coulomb model (:func:`feedsim.contact.coulomb.
predict_flat_disc_displacement`) of each jet's displacement of the focused penny and of the
others.  Simulation: the MuJoCo rollout of the same jets through the voice-coil model.
"""

from __future__ import annotations

import numpy as np

from feedsim.contact.upm import MU_PART
from feedsim.scenario import Check, Param, Scenario, ScenarioResult
from feedsim.upm import parts, runs
from feedsim.upm.discs import PENNY

GOAL_RMS_M = 0.005  # the goal for the RMS tracking error
ON_GOAL_REST_S = 0.02  # a penny on its aim gets no jet; the plate rests 20 ms while the goals move on


def bowtie_table(a_m: float, b_m: float, n: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """Dense samples ``(n+1, 2)`` of the curve and their cumulative arc length ``(n+1,)``, m."""
    s = np.linspace(0.0, 2 * np.pi, n + 1)
    xy = np.column_stack([a_m * np.sin(s), b_m * np.sin(2 * s)])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    return xy, arc


def point_at(xy: np.ndarray, arc: np.ndarray, length_m: np.ndarray) -> np.ndarray:
    """Curve points ``(K, 2)`` at arc lengths ``length_m`` ``(K,)`` (wrapped to one loop)."""
    u = np.mod(length_m, arc[-1])
    return np.column_stack([np.interp(u, arc, xy[:, 0]), np.interp(u, arc, xy[:, 1])])


def run(ctx) -> ScenarioResult:
    p = ctx.params
    xy_tab, arc = bowtie_table(p.a_m, p.b_m)
    length = float(arc[-1])
    offsets = np.arange(3) * length / 3

    def add(root):
        starts = point_at(xy_tab, arc, offsets)
        for k in range(3):
            parts.add_penny(root, name=f"penny{k}", xy_m=starts[k])
        return [f"penny{k}" for k in range(3)]

    settings = runs.jet_settings(p)
    run_ = runs.prepare_run(ctx, add, settings=settings, coil_spread=p.coil_spread, tracking_noise_m=p.tracking_noise_m)
    sim, plant, man = run_.sim, run_.plant, run_.manipulator
    sim.event("calibrated", gain=run_.calibration.calib.gain.tolist(), tau_s=run_.calibration.calib.tau_s.tolist())
    curve_z = float(plant.part_positions()[0, 2])
    ctx.predict_trajectory(
        "penny0", sim.time_s, np.column_stack([xy_tab[::40], np.full(len(xy_tab[::40]), curve_z)]), label="bowtie_curve"
    )  # the path all three pennies' goals follow
    sigma, t0 = 0.0, sim.time_s
    t_last = t0
    hold = False
    held_s = 0.0
    errors, spacing_err = [], []
    loop_times: list[float] = []
    target_total = p.loops * length
    fell = np.zeros(3, bool)
    k = 0
    while sigma < target_total and sim.time_s - t0 < p.max_time_s:
        now = sim.time_s
        if hold:
            held_s += now - t_last
        else:
            before = int(sigma // length)
            sigma = min(sigma + p.goal_speed_m_s * (now - t_last), target_total)
            if int(sigma // length) > before or sigma >= target_total:
                loop_times.append(now - t0 - sum(loop_times))
        t_last = now
        xy = plant.part_xy()
        goals = point_at(xy_tab, arc, sigma + offsets)
        e = np.hypot(*(xy - goals).T)
        if now > t0:  # the start is on the curve by construction
            errors.append(e)
            chord = np.hypot(*(xy - np.roll(xy, -1, axis=0)).T)
            goal_chord = np.hypot(*(goals - np.roll(goals, -1, axis=0)).T)
            spacing_err.append(chord - goal_chord)
            sim.metric("tracking_error_max_m", float(e.max()))
        hold = bool(e.max() > p.hold_gate_m)
        if sigma >= target_total:
            break
        aim_sigma = sigma + (0.0 if hold else p.goal_speed_m_s * p.lead_s)
        aim = point_at(xy_tab, arc, aim_sigma + offsets[k : k + 1])[0]
        seen = man.frame()[k]
        err = aim - seen
        dist = float(np.hypot(*err))
        if dist > p.deadband_m:
            pairs = man.pairs_for(dist)
            runs.predict_jet(ctx, plant, k, aim, seen, err / dist, pairs, p.metres_per_pair)
            man.jet(k, seen, err / dist, pairs)
        else:
            man.settle(ON_GOAL_REST_S)  # this penny is on its goal: let the goals move on
        on = plant.parts_on_plate()
        fell |= ~on
        if fell.any():
            sim.event("fell_off", parts=[plant.part_names[i] for i in np.flatnonzero(fell)])
            break
        k = (k + 1) % 3
    elapsed = sim.time_s - t0
    err = np.array(errors) if errors else np.full((1, 3), np.nan)
    rms = float(np.sqrt(np.nanmean(err**2)))
    progress = sigma / length
    loop_time = float(elapsed / progress) if progress > 0 else float("inf")
    pred_metrics, pred_checks, pred_note = runs.prediction_report(
        man.history,
        p.n_predict,
        p.rho_m,
        MU_PART,
        plant.params.timestep_s,
        settings.freq_hz,
        radius_m=PENNY.radius_m,
        coast_s=settings.gap_s,
        gravity_m_s2=plant.gravity_m_s2(),
        part="penny",
        # Flat-disc Coulomb vs MuJoCo, focused penny: 1-2 % isolated (docs/upm.md), 1.6 % measured in
        # the short test run (pipelined, coasting starts, tracking noise); 5 % is 2.5x that.
        along_rel_tol=0.05,
        # Cross-talk ratio: measured within 0.017 on seeds 0-2 (docs/upm.md; its denominator, one
        # pair of ~5 mm, is small); 0.04 absolute.
        crosstalk_tol=0.04,
    )
    metrics = {
        "loops_completed": float(progress),
        "loop_time_s": loop_time,
        "elapsed_sim_s": float(elapsed),
        "goal_held_s": float(held_s),
        "rms_tracking_error_m": rms,
        "max_tracking_error_m": float(np.nanmax(err)),
        "p95_tracking_error_m": float(np.nanpercentile(err, 95)),
        "rms_spacing_error_m": float(np.sqrt(np.mean(np.square(spacing_err)))) if spacing_err else float("nan"),
        "jets": float(len(man.history)),
        "fell_off": float(fell.sum()),
        "calib_gain_error_max": float(np.max(np.abs(run_.calibration.calib.gain / run_.true_gain - 1))),
        **pred_metrics,
    }
    checks = [
        Check("rms_tracking_error_m", 0.0, rms, GOAL_RMS_M, bool(rms <= GOAL_RMS_M)),
        Check("no_penny_fell_off", 0, int(fell.sum()), 0, bool(not fell.any())),
        Check(
            "loops_completed",
            float(p.loops),
            float(progress),
            "all loops within max_time_s",
            bool(progress >= p.loops - 1e-9),
        ),
        *pred_checks,
    ]
    notes = [
        f"{len(man.history)} jets over {elapsed:.1f} s simulated; one bowtie loop takes {loop_time:.1f} s "
        f"(paper: about a minute); goals held {held_s:.1f} s waiting for a penny.",
        f"calibration: coil gains within {metrics['calib_gain_error_max']:.2%} of the simulated hardware.",
        pred_note,
    ]
    if fell.any():
        notes.append(f"pennies fell off: {[plant.part_names[i] for i in np.flatnonzero(fell)]}")
    return ScenarioResult(metrics=metrics, checks=checks, notes=notes)


SCENARIO = Scenario(
    name="upm-bowtie",
    device="upm",
    description="three pennies follow a bowtie curve, equidistant, by round-robin jets (Reznik & Canny §4)",
    params=(
        Param("loops", float, 1.0, unit=None, help="bowtie loops to complete", minimum=0.0, maximum=5.0),
        Param("a_m", float, 0.09, unit="m", help="bowtie half-width along x", minimum=0.02, maximum=0.17),
        Param("b_m", float, 0.07, unit="m", help="bowtie lobe half-height along y", minimum=0.01, maximum=0.17),
        Param(
            "goal_speed_m_s",
            float,
            0.011,
            unit="m/s",
            help="speed of the goals along the curve (L / 65 s)",
            minimum=0.0,
            maximum=0.1,  # 10 cm/s: ten times the paper's speed, beyond what jets deliver
        ),
        Param(
            "hold_gate_m",
            float,
            0.008,
            unit="m",
            help="goals wait while an error exceeds this",
            minimum=0.0,
            maximum=0.1,
        ),
        Param("lead_s", float, 0.3, unit="s", help="jets aim at the goal this far ahead", minimum=0.0, maximum=10.0),
        Param(
            "deadband_m",
            float,
            0.001,
            unit="m",
            help="no jet for a penny this close to its aim",
            minimum=0.0,
            maximum=0.02,
        ),
        *runs.jet_params(amplitude_m_s=0.3, rho_m=0.05, max_pairs=1, metres_per_pair=0.006, what="penny"),
        *runs.hardware_params(n_predict=12, max_time_s=240.0),
    ),
    run=run,
)
