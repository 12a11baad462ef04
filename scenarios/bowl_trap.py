"""bowl-trap: a part started in one stable track pose crosses a V-trap on the vibrating straight track.

Prediction (pure, ``feedsim.bowl.traps``): T(alpha, beta) passes the pose iff every placement is safe
(Lemma 4 and the fall tests on the pose's floor features); a rejected pose falls at its first unsafe
placement.  The time of either fate is predicted from the conveying theory's mean speed
(``feedsim.bowl.conveying``) for the track's drive.  Simulation: MuJoCo conveys the part, in that
pose, from just upstream of the trap (the seed picks the pose as seed mod k unless ``pose`` is set,
and draws a start offset, a 1-degree yaw jitter and the drive's phase).  The drive is the straight
track's trap drive (2.5 g, 20 Hz, 20 degrees) unless ``accel_g``/``freq_hz`` are set; ``width_m`` the
track width (default the bowl model's 45 mm).

Checks: the simulated fate equals the predicted one.  A part that stays on the track in another pose
(``reoriented``) breaks the paper's idealisation that rejected parts always leave the track; the
notes say so.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from feedsim.bowl.hopping import TIP_SAFETY
from feedsim.bowl.track import TRACK
from feedsim.errors import InputError
from feedsim.parts3d.library import check_part_spec
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult


@dataclass(frozen=True)
class TrapSetup:
    """Per (part, alpha, beta): the part, its poses and each pose's predicted fate and unsafe placements."""

    part: object
    poses: list
    passes: list[bool]
    unsafe: list[list]
    speed_m_s: float
    overhang_m: list = ()
    dynamic: list = ()


def _drive(p: Params):
    """The track drive of a run: the trap drive with ``accel_g``/``freq_hz`` (g, Hz) as set."""
    from feedsim.bowl.plant import TRAP_DRIVE, Drive

    return Drive(float(p.accel_g), float(p.freq_hz), TRAP_DRIVE.angle_rad)


def setup(p: Params) -> TrapSetup:
    from feedsim.bowl import conveying
    from feedsim.bowl.hopping import dynamic_check
    from feedsim.bowl.poses import track_poses
    from feedsim.bowl.track import TRACK
    from feedsim.bowl.traps import check
    from feedsim.parts3d import load_part3d

    if not p.alpha < p.beta:
        raise InputError(f"bowl-trap: need alpha < beta, got alpha {p.alpha:g}, beta {p.beta:g}")
    part = load_part3d(p.part)
    poses = track_poses(part)
    rows = check(poses, p.width_m, p.alpha, p.beta)
    d = _drive(p)
    speed = float(conveying.steady_state(d.accel_g, d.freq_hz, d.angle_rad, TRACK.slope_rad, TRACK.mu).speed_m_s)
    drive = (d.accel_g, d.freq_hz, d.angle_rad)
    dyn = dynamic_check(part, poses, p.width_m, p.alpha, p.beta, speed_m_s=speed, drive=drive, tilt_rad=p.tilt_rad)
    return TrapSetup(
        part,
        poses,
        [r["passes"] for r in rows],
        [r["unsafe"] for r in rows],
        speed,
        [r["overhang_depth_m"] for r in rows],
        [dyn[r["id"]] for r in rows],
    )


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.bowl.plant import BowlPlant, Trap, classify_pose, frame_rotation, run_crossing, trap_scene
    from feedsim.bowl.track import TRACK
    from feedsim.sim.scene import compile_scene

    p = ctx.params
    prep: TrapSetup = ctx.prepared
    k = len(prep.poses)
    if p.pose >= k:
        raise InputError(f"bowl-trap: pose {p.pose} out of range (part {p.part} has {k} track poses)")
    idx = ctx.seed % k if p.pose < 0 else p.pose
    pose = prep.poses[idx]
    trap = Trap(p.alpha, p.beta, 0.0)
    track = replace(TRACK, tilt_rad=p.tilt_rad, width_m=p.width_m)
    crossing = trap_scene(prep.part, pose, trap, seed=int(ctx.rng.integers(2**31)), track=track, drive=_drive(p))
    sim = ctx.simulate(compile_scene(crossing.root))
    plant = BowlPlant(sim, drive=crossing.drive)

    R_f = frame_rotation(TRACK.slope_rad, p.tilt_rad)
    predicted = "passed" if prep.passes[idx] else "rejected"
    if predicted == "passed":
        x_pred = crossing.x_finish_m
    else:
        # the first unsafe placement met as the part moves +x: the largest apex offset of its unsafe set
        ends = [u["x0_to"] for u in prep.unsafe[idx] if np.isfinite(u["x0_to"])]
        x_pred = -max(ends) if ends else crossing.x_start_m  # no finite end: not stable on the track at all
    t_pred = crossing.phase_s + max(0.0, x_pred - crossing.x_start_m) / max(prep.speed_m_s, 1e-9)
    pos_pred = R_f @ np.array([x_pred, pose.com[1], pose.com[2] if predicted == "passed" else -0.02])
    ctx.predict_fate("part", t_pred, predicted, pos_m=pos_pred, label=f"pose {idx}: {predicted}")
    sim.event("start", f"{prep.part.name} pose {idx} at x = {crossing.x_start_m * 1e3:.1f} mm", pose=idx)
    res = run_crossing(plant, crossing, max_time_s=p.max_time_s)
    sim.event("fate", f"{res['fate']} at x = {res['x_m'] * 1e3:.1f} mm", fate=res["fate"])
    # the pose it rides on where it stayed on the track (-1: none of the poses, or it fell)
    final = classify_pose(prep.part, prep.poses, res["R_track_part"]) if res["fate"] != "rejected" else None
    final_id = -1 if final is None else int(final)

    notes = []
    if res["fate"] == "reoriented":
        into = f"pose {final_id}" if final_id >= 0 else "no stable track pose"
        fed = "" if final_id < 0 or not prep.passes[final_id] else ", the pose this trap feeds"
        notes.append(
            f"pose {idx} was unsettled by the trap but stayed on the track in another pose ({into}{fed}; floor "
            f"normal turned {res['tilt_rad']:.2f} rad): the paper's idealisation that rejected parts always "
            "leave the track fails here"
        )
    if res["fate"] == "stuck":
        where = (
            f"hung in the trap, floor normal turned {res['tilt_rad']:.2f} rad"
            if res["tilt_rad"] > 0.2
            else "caught at the trap edge?"
        )
        notes.append(f"pose {idx} neither crossed nor fell within {p.max_time_s:g} s ({where})")
    if res["fate"] != predicted and res["fate"] != "reoriented":
        notes.append(
            f"pose {idx}: predicted {predicted}, simulated {res['fate']} (quasi-static design vs vibrating track)"
        )
    dyn = prep.dynamic[idx] if len(prep.dynamic) > idx else {}
    ratio = dyn.get("tip_ratio")
    if predicted == "rejected" and ratio is not None and not dyn.get("rejection_reliable"):
        notes.append(
            f"pose {idx}: the quasi-static design rejects it, but its dynamic tip ratio is {ratio:.2f} (< "
            f"{TIP_SAFETY:g}: it may cross the unsafe stretch before it tips at the conveying speed, or it is "
            "stable with C projected along gravity on the tilted track; docs/bowl.md)"
        )
    checks = [Check("fate", predicted, res["fate"], "equal", res["fate"] == predicted)]
    return ScenarioResult(
        metrics={
            "pose": idx,
            "predicted_passes": bool(prep.passes[idx]),
            "fate_x_m": res["x_m"],
            "predicted_fate_x_m": x_pred,
            "fate_time_s": res["time_s"],
            "predicted_fate_time_s": t_pred - crossing.phase_s,
            "floor_normal_turn_rad": res["tilt_rad"],
            "stable_pose_count": k,
            "tip_ratio": ratio,
            "rejection_reliable": dyn.get("rejection_reliable"),
            "final_pose": final_id,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="bowl-trap",
    device="bowl",
    description="a part in one stable track pose crosses a designed V-trap on the vibrating straight track",
    params=(
        Param("part", str, "l-block", help="built-in 3-D part name or a mesh file", check=check_part_spec),
        # defaults: the l-block's most robust designed trap (``vtrap design l-block``'s robust_trap)
        Param("alpha", float, 0.6283, unit="rad", help="left trap edge angle", minimum=0.05, maximum=3.09),
        Param("beta", float, 2.7705, unit="rad", help="right trap edge angle (> alpha)", minimum=0.05, maximum=3.09),
        Param("pose", int, -1, help="track pose index (-1: seed mod number of poses)", minimum=-1, maximum=10000),
        # the bowl model's tilt (feedsim/bowl/track.py, 1 degree); docs/bowl.md: at 3 degrees shallow wrong poses
        # of the wedge and the tetrahedron ride across on the tilt, at 0 the tetrahedron's fed pose falls
        Param(
            "tilt_rad",
            float,
            TRACK.tilt_rad,
            unit="rad",
            help="track tilt towards the wall",
            minimum=0.0,
            maximum=0.2,
        ),
        # the straight track's trap drive (feedsim.bowl.plant.TRAP_DRIVE: 2.5 g, 20 Hz, sliding); a slower
        # drive gives a shallow topple more time (docs/bowl.md, the chamfered peg)
        Param("accel_g", float, 2.5, unit="g", help="drive acceleration amplitude", minimum=0.1, maximum=10.0),
        Param("freq_hz", float, 20.0, unit="Hz", help="drive frequency", minimum=5.0, maximum=200.0),
        Param("width_m", float, TRACK.width_m, unit="m", help="track width", minimum=0.005, maximum=0.2),
        Param(
            "max_time_s", float, 12.0, unit="s", help="give up after this much drive time", minimum=1.0, maximum=120.0
        ),
    ),
    run=run,
    setup=setup,
    setup_params=("part", "alpha", "beta", "tilt_rad", "accel_g", "freq_hz", "width_m"),
)
