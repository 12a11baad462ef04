"""bowl-convey: a flat part conveyed by the vibrating straight track, against the conveying theory.

Prediction (pure, ``feedsim.bowl.conveying``): the point-mass Coulomb model's motion form, mean
speed, jump and slide distances for the track's *realised* vibration amplitude (measured from the
track joint over the measured cycles).  Simulation: MuJoCo's straight segment drives a 20 x 20 x 5
mm box part; the speed is measured over the last ``measure_cycles`` periods.

Checks: the part stays on the track (else the run is no measurement; the note says where it left);
the motion form matches; the speed is within 15 % (the issue's goal) where the theory's
assumptions hold (sliding, no flight).  In the hopping regime the theory's landing model decides the
speed (a Coulomb-bounded landing impulse against none); the check there compares with the
Coulomb-impact model and the notes give both.
"""

from __future__ import annotations

import numpy as np

from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Scenario, ScenarioResult

SPEED_TOLERANCE_REL = 0.15  # the goal where the theory's assumptions hold


def run(ctx: RunContext) -> ScenarioResult:
    from dataclasses import replace

    from feedsim.bowl import convey_sim as cs
    from feedsim.bowl import conveying
    from feedsim.bowl.plant import BowlPlant, Drive, frame_rotation, motion_form, realised_accel_g
    from feedsim.bowl.track import TRACK
    from feedsim.contact.bowl import FLIGHT_THRESHOLD_M
    from feedsim.sim.scene import compile_scene

    p = ctx.params
    track = replace(TRACK, mu=p.mu)
    drive = Drive(p.accel_g, p.freq_hz, p.angle_rad)
    # planned (raises feedsim.bowl.convey_sim.ConveyRefused, an InputError, for drives the segment cannot
    # measure): track length, start, timestep and contact time constant from the drive
    plan = cs.plan_conveying(
        p.accel_g, p.freq_hz, p.angle_rad, p.slope_rad, p.mu, cycles=p.cycles, measure_cycles=p.measure_cycles
    )
    offset = ctx.rng.uniform(0.0, 0.005)
    x0 = plan.start_x_m + offset
    half = cs.COUPON_HALF_M
    root = cs.conveying_scene(plan, track, drive, p.slope_rad, offset_m=offset)
    sim = ctx.simulate(compile_scene(root))
    plant = BowlPlant(sim, drive=drive)
    cs.start_at_rest_on_track(plant)
    dt = plant.model.opt.timestep
    per = plan.steps_per_period
    n_total = plan.steps
    n_meas = per * plan.measure_cycles

    theory_nominal = conveying.steady_state(p.accel_g, p.freq_hz, p.angle_rad, p.slope_rad, p.mu)
    v_pred = float(theory_nominal.speed_m_s)
    R_f = frame_rotation(p.slope_rad, track.tilt_rad)
    t_end = n_total * dt
    x_end = x0 + v_pred * t_end
    ctx.predict_fate(
        "coupon",
        t_end,
        str(theory_nominal.motion),
        pos_m=R_f @ np.array([x_end, 0.011, half[2]]),
        label=f"{theory_nominal.motion} at {v_pred * 1e3:.1f} mm/s",
    )
    ts = np.linspace(0.0, t_end, 21)
    ctx.predict_trajectory(
        "coupon",
        0.0,
        np.array([R_f @ np.array([x0 + v_pred * t, 0.011, half[2]]) for t in ts]),
        label="theory mean speed",
    )
    sens = plant.rollout(plant.controls(n_total))
    pos = sens[:, plant.sensor_slice("coupon_pos")]
    quat = sens[:, plant.sensor_slice("coupon_quat")]
    s = sens[:, plant.sensor_slice("track_s")][:, 0]
    off = cs.off_track_reason(pos, quat, dt, track, plan.track_length_m)
    x = pos[:, 0]
    speed = float((x[-1] - x[-n_meas - 1]) / (n_meas * dt))
    z = pos[-n_meas:, 2] - half[2]
    fly = z > FLIGHT_THRESHOLD_M
    moving = np.abs(np.diff(x[-n_meas - 1 :]) / dt) > 1e-3
    motion = motion_form(fly, moving)
    a_meas = realised_accel_g(s[-n_meas:], dt, p.freq_hz)
    th = conveying.steady_state(a_meas, p.freq_hz, p.angle_rad, p.slope_rad, p.mu)
    th_smooth = conveying.steady_state(a_meas, p.freq_hz, p.angle_rad, p.slope_rad, p.mu, impact="smooth")
    v_th = float(th.speed_m_s)
    checks = [Check("on_track", "stays on the track", off or "stays on the track", "equal", off is None)]
    checks.append(Check("motion", str(th.motion), motion, "equal", motion == str(th.motion)))
    notes = [f"measurement invalid: {off}"] if off else []
    if str(th.motion) == "stick":
        checks.append(Check.close("speed_m_s", 0.0, speed, 2e-4))
    else:
        tol = SPEED_TOLERANCE_REL * abs(v_th)
        checks.append(Check.close("speed_m_s", v_th, speed, tol))
        if str(th.motion) == "hop":
            notes.append(
                f"hopping: theory {v_th * 1e3:.1f} mm/s with Coulomb-bounded landings, "
                f"{float(th_smooth.speed_m_s) * 1e3:.1f} mm/s with frictionless landings; MuJoCo {speed * 1e3:.1f} mm/s"
            )
    if abs(a_meas - p.accel_g) > 0.02 * p.accel_g:
        notes.append(
            f"the track realised {a_meas:.3f} g for the requested {p.accel_g:.3f} g; theory uses the realised value"
        )
    return ScenarioResult(
        metrics={
            "speed_m_s": speed,
            "theory_speed_m_s": v_th,
            "theory_speed_smooth_landing_m_s": float(th_smooth.speed_m_s),
            "accel_g_measured": a_meas,
            "flight_fraction": float(fly.mean()),
            "theory_flight_fraction": float(th.flight_fraction),
            "max_rise_m": float(z.max()),
            "theory_jump_m": float(th.jump_m),
            "theory_slide_m": float(th.slide_m),
            "track_length_m": plan.track_length_m,
            "timestep_s": float(dt),
            "steps_per_period": per,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="bowl-convey",
    device="bowl",
    description="a flat part conveyed by the vibrating straight track against the point-mass conveying theory",
    params=(
        Param(
            "accel_g",
            float,
            2.0,
            unit="g",
            help="track acceleration amplitude along the vibration line",
            minimum=0.0,
            maximum=10.0,
        ),
        Param("freq_hz", float, 30.0, unit="Hz", help="vibration frequency", minimum=5.0, maximum=200.0),
        Param(
            "angle_rad",
            float,
            float(np.deg2rad(20.0)),
            unit="rad",
            help="vibration line above the track",
            minimum=0.0,
            maximum=1.4,
        ),
        Param(
            "slope_rad", float, 0.0, unit="rad", help="track incline (positive: climbing)", minimum=-0.3, maximum=0.3
        ),
        Param("mu", float, 0.4, help="Coulomb friction part-track", minimum=0.05, maximum=1.5),
        Param("cycles", int, 40, help="vibration periods simulated", minimum=15, maximum=400),
        Param("measure_cycles", int, 10, help="last periods the speed is measured over", minimum=2, maximum=100),
    ),
    run=run,
)
