"""upm-bowtie: three pennies follow one bowtie curve on the UPM while staying equidistant (§4).

Curve (world xy, m): ``x = a sin(s)``, ``y = b sin(2 s)``, arc-length parametrised.  Penny k's
goal is the curve point at arc length ``sigma + k L / 3`` (L = curve length), so the goals stay
equidistant along the curve.  Each round applies one jet per penny towards its goal (round
robin, positions re-tracked before each jet); ``sigma`` advances by ``advance_m`` after every
round in which all three pennies are within ``advance_gate_m`` of their goals.

Prediction: the Coulomb free-part model (:func:`feedsim.upm.manipulation.
predict_free_part_displacement`) of each jet's displacement of the focused penny and of the
others.  Simulation: the MuJoCo rollout of the same jets through the voice-coil model.
"""

from __future__ import annotations

import numpy as np

from feedsim.scenario import Check, Param, Scenario, ScenarioResult
from feedsim.upm import manipulation as mp
from feedsim.upm import parts

GOAL_RMS_M = 0.005  # the goal for the RMS tracking error
MU = 0.3  # part friction in models/upm/upm.xml (part_collision class)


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

    settings = mp.JetSettings(amplitude_m_s=p.amplitude_m_s, rho_m=p.rho_m, max_pairs=p.max_pairs)
    run_ = mp.prepare_run(
        ctx, add, settings=settings, coil_spread=p.coil_spread, tracking_noise_m=p.tracking_noise_m
    )
    sim, plant, man = run_.sim, run_.plant, run_.manipulator
    sim.event("calibrated", gain=run_.calibration.calib.gain.tolist(), tau_s=run_.calibration.calib.tau_s.tolist())
    sigma, t0 = 0.0, sim.time_s
    errors, spacing_err = [], []
    loop_times: list[float] = []
    target_total = p.loops * length
    fell = np.zeros(3, bool)
    while sigma < target_total and sim.time_s - t0 < p.max_time_s:
        goals = point_at(xy_tab, arc, sigma + offsets)
        man.push_towards(goals, active=~fell, deadband_m=0.0)
        on = plant.parts_on_plate()
        fell |= ~on
        if fell.any():
            sim.event("fell_off", parts=[plant.part_names[i] for i in np.flatnonzero(fell)])
            break
        xy = plant.part_xy()
        e = np.hypot(*(xy - goals).T)
        errors.append(e)
        chord = np.hypot(*(xy - np.roll(xy, -1, axis=0)).T)
        goal_chord = np.hypot(*(goals - np.roll(goals, -1, axis=0)).T)
        spacing_err.append(chord - goal_chord)
        sim.metric("tracking_error_max_m", float(e.max()))
        if e.max() <= p.advance_gate_m:
            before = int(sigma // length)
            sigma += p.advance_m
            if int(sigma // length) > before or sigma >= target_total:
                loop_times.append(sim.time_s - t0 - sum(loop_times))
    elapsed = sim.time_s - t0
    err = np.array(errors) if errors else np.full((1, 3), np.nan)
    rms = float(np.sqrt(np.nanmean(err**2)))
    progress = sigma / length
    loop_time = float(elapsed / progress) if progress > 0 else float("inf")
    pa, sa, pc, sc = mp.prediction_checks(
        man.history[: p.n_predict], p.rho_m, MU, plant.params.timestep_s, settings.freq_hz
    )
    metrics = {
        "loops_completed": float(progress),
        "loop_time_s": loop_time,
        "elapsed_sim_s": float(elapsed),
        "rms_tracking_error_m": rms,
        "max_tracking_error_m": float(np.nanmax(err)),
        "rms_spacing_error_m": float(np.sqrt(np.mean(np.square(spacing_err)))) if spacing_err else float("nan"),
        "jets": float(len(man.history)),
        "fell_off": float(fell.sum()),
        "focused_along_pred_m": pa,
        "focused_along_sim_m": sa,
        "crosstalk_pred": pc,
        "crosstalk_sim": sc,
        "calib_gain_error_max": float(np.max(np.abs(run_.calibration.calib.gain / run_.true_gain - 1))),
        "mean_jet_amplitude_m_s": float(np.mean([r.amplitude_m_s for r in man.history])) if man.history else 0.0,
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
        # Point-part Coulomb vs MuJoCo penny (spin under the plate's rotation, contact compliance):
        # measured within ~30 % in tests/upm/test_manipulation_jets.py; 40 % leaves seed margin.
        Check.close("focused_displacement_along_jet_m", pa, sa, 0.4 * abs(pa)),
        # The free-part model gives ~0.1; MuJoCo pennies measure ~0.3 (docs/upm.md): 0.3 absolute.
        Check.close("crosstalk_ratio", pc, sc, 0.3),
    ]
    notes = [
        f"{len(man.history)} jets over {elapsed:.1f} s simulated; one bowtie loop takes {loop_time:.1f} s "
        f"(paper: about a minute).",
        f"calibration: coil gains within {metrics['calib_gain_error_max']:.2%} of the simulated hardware.",
        f"cross-talk (others' displacement / focused part's): Coulomb free-part model {pc:.2f}, MuJoCo {sc:.2f}; "
        "the at-rest force map (eq. 2) alone predicts less, since it ignores the parts' own velocity.",
    ]
    if fell.any():
        notes.append(f"pennies fell off: {[plant.part_names[i] for i in np.flatnonzero(fell)]}")
    return ScenarioResult(metrics=metrics, checks=checks, notes=notes)


SCENARIO = Scenario(
    name="upm-bowtie",
    device="upm",
    description="three pennies follow a bowtie curve, equidistant, by round-robin jets (Reznik & Canny §4)",
    params=(
        Param("loops", float, 1.0, unit=None, help="bowtie loops to complete", minimum=0.0),
        Param("a_m", float, 0.09, unit="m", help="bowtie half-width along x", minimum=0.02, maximum=0.17),
        Param("b_m", float, 0.07, unit="m", help="bowtie lobe half-height along y", minimum=0.01, maximum=0.17),
        Param("advance_m", float, 0.007, unit="m", help="goal advance along the curve per round", minimum=0.0),
        Param("advance_gate_m", float, 0.006, unit="m", help="advance only when all errors are below", minimum=0.0),
        Param("amplitude_m_s", float, 0.15, unit="m/s", help="jet |d| (eq. 4)", minimum=0.0),
        Param("rho_m", float, 0.05, unit="m", help="jet focus scale rho (eq. 4)", minimum=1e-3),
        Param("max_pairs", int, 2, unit=None, help="largest pulse, in pairs of jet periods", minimum=1),
        Param("coil_spread", float, 0.15, unit=None, help="coil gain/lag unit variation (+-)", minimum=0.0),
        Param("tracking_noise_m", float, 0.0005, unit="m", help="tracking noise std", minimum=0.0),
        Param("max_time_s", float, 240.0, unit="s", help="simulated time limit", minimum=0.0),
        Param("n_predict", int, 40, unit=None, help="jets compared with the Coulomb prediction", minimum=1),
    ),
    run=run,
)
