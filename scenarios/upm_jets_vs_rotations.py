"""upm-jets-vs-rotations: the same parallel task by jets and by the earlier rotations method (§1).

Task: ``n_parts`` pennies at seeded random positions, each to be displaced by ``move_m`` in a
seeded random direction; done when every penny is within ``tol_m`` of its goal.  Both methods
run in the same simulation, one after the other, from the same settled start (the parts and the
plate are put back between them), through the same voice-coil model, calibration and
pose feedback (re-tracked after every primitive / update).

* Jets: round robin, one jet per penny not yet within ``tol_m``, aimed at its goal.
* Rotations (Reznik & Canny 1998, as recalled in §1): ``M = rotations_per_part * N`` rotation
  centres on a ring of radius ``ring_m`` about the plate centre; durations from the least-
  squares solve of :func:`feedsim.upm.rotations.solve_durations` for the remaining
  displacements, with the drift speed from the free-part Coulomb model; the durations are
  scaled so that one update lasts at most ``update_s`` (small displacements per update, as
  the method assumes), rounded to whole periods and run in sequence; then the pennies are
  re-tracked and the solve repeats.

Both use the same peak plate speed at the parts (``peak_speed_m_s``: the jet's ``2 |d|``, the
rotation's ``2 omega0 r_max``) within the coil limits.

Cross-talk, measured in MuJoCo per primitive: jets, the mean displacement of the other pennies
over the focused one's; rotations, the mean displacement of all pennies but the most-moved over
the most-moved one's.  Predicted: the Coulomb free-part models of the same primitives (flat
disc for jets, point part for rotations).
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.contact.coulomb import predict_free_part_displacement
from feedsim.contact.upm import MU_PART
from feedsim.scenario import Check, Param, Scenario, ScenarioResult
from feedsim.upm import parts, rotations, runs
from feedsim.upm import rotations_plant as rp
from feedsim.upm.discs import PENNY
from feedsim.upm.manipulator import JetManipulator, JetSettings
from feedsim.upm.predictions import crosstalk_ratio, prediction_checks

START_GAP_M = 0.03  # pennies start at least 3 cm apart (1.5 cm rim to rim)
GOAL_HALF_M = 0.15  # goals stay within +-15 cm, 5 cm inside the plate edge
METRES_PER_PAIR = 0.006  # pulse sizing per pair of jet periods, as in upm-sort and upm-bowtie


def _run_jets(man: JetManipulator, goals: np.ndarray, p, fell: np.ndarray) -> float:
    """Round-robin jets until all pennies are within ``tol_m``; returns the time taken (inf if not)."""
    plant = man.plant
    t0 = plant.data.time
    while plant.data.time - t0 < p.max_time_s:
        xy = man.track()
        dist = np.hypot(*(goals - xy).T)
        if np.all((dist <= p.tol_m) | fell):
            return float(plant.data.time - t0)
        man.push_towards(goals, active=(dist > p.tol_m) & ~fell, deadband_m=p.tol_m)
        fell |= ~plant.parts_on_plate()
    return math.inf


def _run_rotations(
    man: JetManipulator, goals: np.ndarray, centers: np.ndarray, omega0: np.ndarray, drift: float, p, fell, log
) -> float:
    """Rotation updates until all pennies are within ``tol_m``; returns the time taken (inf if not)."""
    plant = man.plant
    t0 = plant.data.time
    period = rp.rotation_period_s(man.settings.freq_hz)
    while plant.data.time - t0 < p.max_time_s:
        xy = man.track()
        rem = goals - xy
        if np.all((np.hypot(*rem.T) <= p.tol_m) | fell):
            return float(plant.data.time - t0)
        keep = ~fell
        k, cond, _ = rotations.solve_durations(xy[keep], rem[keep], centers, drift_speed_m_s=drift / period)
        log["cond"].append(cond)
        log["total_s"].append(float(np.abs(k).sum()))
        n_per = np.abs(k) / period * min(1.0, p.update_s / float(np.abs(k).sum()))
        n_per = np.round(n_per).astype(int)
        if n_per.max() == 0:  # remaining error below one period's resolution: one period of the largest
            n_per[int(np.argmax(np.abs(k)))] = 1
        for j in np.flatnonzero(n_per):
            rec = rp.run_rotation(man, centers[j], omega0[j], int(n_per[j]), float(np.sign(k[j])))
            log["records"].append(rec)
            fell |= ~plant.parts_on_plate()
            if plant.data.time - t0 >= p.max_time_s:
                break
    return math.inf


def _predict_goals(ctx, plant, goals: np.ndarray) -> None:
    """Each penny's goal (a ghost at its resting height and present orientation) and the straight move
    to it, at the start of a method."""
    t = plant.sim.time_s
    for i, name in enumerate(plant.part_names):
        pos, quat = plant.part_pose(name)
        goal = [*goals[i], float(pos[2])]
        ctx.predict_pose(name, t, goal, quat, label="goal")
        ctx.predict_trajectory(name, t, [pos.tolist(), goal], label="move")


def run(ctx) -> ScenarioResult:
    p = ctx.params
    n = p.n_parts
    start = runs.random_layout(ctx.rng, n, p.start_half_m, START_GAP_M, what="pennies")
    ang = ctx.rng.uniform(0.0, 2 * math.pi, n)
    goals = start + p.move_m * np.column_stack([np.cos(ang), np.sin(ang)])
    goals = np.clip(goals, -GOAL_HALF_M, GOAL_HALF_M)

    def add(root):
        for i in range(n):
            parts.add_penny(root, name=f"penny{i}", xy_m=start[i])
        return [f"penny{i}" for i in range(n)]

    amp = p.peak_speed_m_s / 2.0  # jet translation peaks at 2 |d|
    settings = JetSettings(
        amplitude_m_s=amp,
        rho_m=p.rho_m,
        max_pairs=p.max_pairs,
        metres_per_pair=METRES_PER_PAIR,
        gap_s=runs.SETTLED_GAP_S,
        coil_margin=p.coil_margin,
    )
    run_ = runs.prepare_run(ctx, add, settings=settings, coil_spread=p.coil_spread, tracking_noise_m=p.tracking_noise_m)
    sim, plant, man = run_.sim, run_.plant, run_.manipulator
    qpos0 = plant.data.qpos.copy()
    g = plant.gravity_m_s2()
    _predict_goals(ctx, plant, goals)

    # --- jets ---------------------------------------------------------------------------------
    sim.event("method", name="jets")
    fell_j = np.zeros(n, bool)
    t_jets = _run_jets(man, goals, p, fell_j)
    err_j = np.hypot(*(goals - plant.part_xy()).T)
    jet_records = list(man.history)
    xt_jets = crosstalk_ratio(jet_records)
    _, _, xt_jets_pred, _ = prediction_checks(
        jet_records[: p.n_predict],
        p.rho_m,
        MU_PART,
        plant.params.timestep_s,
        settings.freq_hz,
        radius_m=PENNY.radius_m,
        coast_s=settings.gap_s,
        gravity_m_s2=g,
    )

    # --- rotations, from the same start -------------------------------------------------------
    sim.reset_to(qpos0, np.zeros_like(plant.data.qvel), act=np.zeros_like(plant.data.act))
    man.settle(runs.SETTLE_S)
    sim.event("method", name="rotations")
    _predict_goals(ctx, plant, goals)  # both methods aim at the same goals, from the same start
    centers = rotations.ring_centers(start, p.rotations_per_part * n, radius_m=p.ring_m)
    r_max = np.array([np.hypot(*(start - c).T).max() + p.move_m for c in centers])
    omega0 = np.array(
        [
            rp.feasible_omega0(plant, man.calib, c, p.peak_speed_m_s / (2.0 * r), p.coil_margin)
            for c, r in zip(centers, r_max, strict=True)
        ]
    )
    r_mean = float(np.mean([np.hypot(*(start - c).T).mean() for c in centers]))
    drift = rp.drift_speed_per_period(
        float(np.mean(omega0)), r_mean, MU_PART, gravity_m_s2=g, n_periods=p.drift_periods
    )
    fell_r = np.zeros(n, bool)
    log = {"cond": [], "total_s": [], "records": []}
    t_rot = _run_rotations(man, goals, centers, omega0, drift, p, fell_r, log)
    err_r = np.hypot(*(goals - plant.part_xy()).T)
    xt_rot = rp.rotation_crosstalk_measured(log["records"])
    pred_ratios = []
    for rec in log["records"][: p.n_predict]:
        traj = rp.rotation_trajectory(
            center_xy=rec.center_xy,
            omega0_rad_s=rec.omega0_rad_s,
            n_periods=rec.n_periods,
            timestep_s=plant.params.timestep_s,
            sense=rec.sense,
        )
        d = np.hypot(
            *predict_free_part_displacement(traj, rec.xy_before, mu=MU_PART, gravity_m_s2=g, coast_s=settings.gap_s).T
        )
        j = int(np.argmax(d))
        pred_ratios.append(float(np.delete(d, j).mean() / d[j]))
    xt_rot_pred = float(np.mean(pred_ratios)) if pred_ratios else math.nan
    jet_cross = rotations.jet_crosstalk(start, rho_m=p.rho_m)
    jet_offdiag = float((jet_cross.sum() - np.trace(jet_cross)) / (n * (n - 1)))

    metrics = {
        "time_jets_s": t_jets,
        "time_rotations_s": t_rot,
        "final_error_max_jets_m": float(err_j[~fell_j].max()) if (~fell_j).any() else math.nan,
        "final_error_max_rotations_m": float(err_r[~fell_r].max()) if (~fell_r).any() else math.nan,
        "primitives_jets": float(len(jet_records)),
        "primitives_rotations": float(len(log["records"])),
        "updates_rotations": float(len(log["cond"])),
        "crosstalk_jets_sim": xt_jets,
        "crosstalk_jets_pred": xt_jets_pred,
        "crosstalk_rotations_sim": xt_rot,
        "crosstalk_rotations_pred": xt_rot_pred,
        "rotation_condition_number_first": float(log["cond"][0]) if log["cond"] else math.nan,
        "rotation_lsq_duration_first_s": float(log["total_s"][0]) if log["total_s"] else math.nan,
        "jet_force_offdiag_mean": jet_offdiag,
        "drift_per_period_m": drift,
        "fell_off_jets": float(fell_j.sum()),
        "fell_off_rotations": float(fell_r.sum()),
    }
    checks = [
        Check("jets_reach_the_goals", 0.0, t_jets, f"within {p.max_time_s} s", bool(math.isfinite(t_jets))),
        Check(
            "jets_faster_than_rotations",
            t_rot,
            t_jets,
            "time_jets < time_rotations",
            bool(t_jets < t_rot),
        ),
        Check(
            "jets_less_crosstalk_than_rotations",
            xt_rot,
            xt_jets,
            "crosstalk_jets < crosstalk_rotations",
            bool(xt_jets < xt_rot),
        ),
        Check("no_penny_fell_off", 0, int(fell_j.sum() + fell_r.sum()), 0, bool(not (fell_j.any() or fell_r.any()))),
        # Jets, flat-disc model vs MuJoCo: measured 0.003 (2 pennies, seed 0) to 0.027 (seed 1, 4
        # pennies; docs/upm.md); 0.03 absolute.
        Check.close("crosstalk_jets", xt_jets_pred, xt_jets, 0.03),
        # A rotation moves every penny by about the same amount (ratio near 1); point model vs
        # MuJoCo measured 0.005-0.058 on the ratio (seeds 0-1, 2 and 4 pennies): 0.1.
        Check.close("crosstalk_rotations", xt_rot_pred, xt_rot, 0.1),
    ]
    rot_done = f"done in {t_rot:.1f} s" if math.isfinite(t_rot) else "not done"
    cond0, dur0 = metrics["rotation_condition_number_first"], metrics["rotation_lsq_duration_first_s"]
    notes = [
        f"jets: {len(jet_records)} jets, done in {t_jets:.1f} s; rotations: {len(log['records'])} rotations "
        f"in {len(log['cond'])} updates, {rot_done} (max_time_s {p.max_time_s}).",
        f"cross-talk measured / Coulomb-predicted: jets {xt_jets:.3f} / {xt_jets_pred:.3f}, rotations "
        f"{xt_rot:.3f} / {xt_rot_pred:.3f}; first least-squares solve: condition number "
        f"{cond0:.1f}, total duration {dur0:.2f} s.",
        f"eq. 2 off-diagonal jet force (mean, relative to the focused part's): {jet_offdiag:.3f}.",
    ]
    return ScenarioResult(metrics=metrics, checks=checks, notes=notes)


SCENARIO = Scenario(
    name="upm-jets-vs-rotations",
    device="upm",
    description="the same parallel displacement task by round-robin jets and by least-squares rotations (§1)",
    params=(
        Param("n_parts", int, 4, unit=None, help="pennies on the plate", minimum=1, maximum=8),
        Param("start_half_m", float, 0.1, unit="m", help="pennies start in [-h, h]^2", minimum=0.03, maximum=0.14),
        Param("move_m", float, 0.03, unit="m", help="desired displacement of every penny", minimum=0.005, maximum=0.1),
        Param(
            "tol_m",
            float,
            0.004,
            unit="m",
            help="done when every penny is this close to its goal",
            minimum=5e-4,
            maximum=0.02,
        ),
        Param(
            "peak_speed_m_s",
            float,
            0.5,
            unit="m/s",
            help="peak plate speed at the parts, both methods",
            minimum=0.01,
            maximum=1.0,
        ),
        Param(
            "coil_margin",
            float,
            0.95,
            unit=None,
            help="fraction of the coil limit a primitive may use",
            minimum=0.1,
            maximum=1.0,
        ),
        Param("rho_m", float, 0.05, unit="m", help="jet focus scale rho (eq. 4)", minimum=5e-3, maximum=0.2),
        Param("max_pairs", int, 2, unit=None, help="largest jet, in pairs of periods", minimum=1, maximum=20),
        Param("rotations_per_part", int, 4, unit=None, help="M / N (the method needs M >= 2N)", minimum=2, maximum=16),
        Param(
            "ring_m", float, 0.15, unit="m", help="radius of the ring of rotation centres", minimum=0.05, maximum=0.5
        ),
        Param(
            "update_s", float, 1.5, unit="s", help="longest rotation sequence per update", minimum=0.05, maximum=30.0
        ),
        Param(
            "drift_periods",
            int,
            3,
            unit=None,
            help="pulse length at which the drift speed is modelled",
            minimum=1,
            maximum=50,
        ),
        *runs.hardware_params(n_predict=8, max_time_s=60.0),
    ),
    run=run,
)
