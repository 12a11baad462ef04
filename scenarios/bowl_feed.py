"""bowl-feed: parts dropped into the vibrating helical bowl climb the track through a V-trap.

Prediction (pure, ``feedsim.bowl.traps``): when a part arrives at the trap on the track, its pose is
identified (the stable track pose whose placed vertex set is nearest the simulated one) and its fate
predicted: the trap passes it iff it is the fed pose.  Simulation: MuJoCo's bowl (``models/bowl``:
one-turn helical track with the trap, driven by an in-phase twist and lift) with ``n_parts`` parts
dropped at seeded random positions and orientations.  A part that falls into the trap's pit is put
back into the middle of the bowl (the pit stands for the trap's return chute); a part reaching the
top of the track is delivered (counted, with its pose) and put back (recirculated).

Checks: each trap passage's simulated fate equals the predicted one; every delivered part is in the
fed pose.  Metric: oriented parts delivered per minute.
"""

from __future__ import annotations

import numpy as np

from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Scenario, ScenarioResult


def _check_part(spec: str) -> str:
    from feedsim.parts3d import load_part3d

    load_part3d(spec)
    return spec


def _pose_of(part, poses, R_rel: np.ndarray) -> tuple[int, float]:
    """The track pose nearest an orientation relative to the local track frame: (id, RMS vertex distance m)."""
    v = np.asarray(part.mesh.vertices) - part.com
    meas = v @ R_rel.T
    best = (-1, np.inf)
    for p in poses:
        ref = v @ p.transform[:3, :3].T
        d = np.sqrt(np.mean(np.min(np.linalg.norm(meas[:, None, :] - ref[None, :, :], axis=2), axis=1) ** 2))
        if d < best[1]:
            best = (p.id, float(d))
    return best


def run(ctx: RunContext) -> ScenarioResult:
    import mujoco

    from feedsim.bowl import helix
    from feedsim.bowl.plant import Drive, HelixBowlPlant, build_bowl
    from feedsim.bowl.poses import track_poses
    from feedsim.bowl.track import TRACK
    from feedsim.bowl.traps import check
    from feedsim.contact.bowl import BOWL_TRACK
    from feedsim.parts3d import load_part3d
    from feedsim.sim.scene import add_part, compile_scene

    p = ctx.params
    part = load_part3d(p.part)
    poses = track_poses(part)
    rows = check(poses, TRACK.width_m, p.alpha, p.beta)
    passes = {r["id"]: r["passes"] for r in rows}
    fed = [i for i, ok in passes.items() if ok]
    trap = helix.HelixTrap(p.trap_theta, p.alpha, p.beta)
    root = build_bowl(trap=trap, regime=BOWL_TRACK)
    rng = ctx.rng
    names = [f"part{i}" for i in range(p.n_parts)]

    def drop_pose(k: int) -> tuple[np.ndarray, np.ndarray]:
        r = rng.uniform(0.02, 0.11)
        a = rng.uniform(0, 2 * np.pi)
        q = rng.normal(size=4)
        return np.array([r * np.cos(a), r * np.sin(a), 0.05 + 0.03 * k]), q / np.linalg.norm(q)

    for i, n in enumerate(names):
        pos, q = drop_pose(i)
        add_part(root, part, name=n, pos=pos, quat_wxyz=q)
    sim = ctx.simulate(compile_scene(root))
    drive = Drive(p.accel_g, p.freq_hz, p.angle_rad)
    plant = HelixBowlPlant(sim, drive=drive, track=TRACK)
    plant.start_drive()

    R, W = TRACK.radius_m, TRACK.width_m
    up = W / np.tan(p.alpha) / R  # the trap's extent upstream / downstream of its apex, radians of theta
    down = max(0.0, -W / np.tan(p.beta) / R)
    th_enter, th_leave = p.trap_theta - up - np.deg2rad(4), p.trap_theta + down + np.deg2rad(6)
    th_top = helix.ramp_end(TRACK) - np.deg2rad(4)
    pending: dict[str, tuple[int, str]] = {}
    events: list[dict] = []
    delivered: list[int] = []
    dt = plant.model.opt.timestep
    chunk = int(round(0.25 / dt))
    steps = int(round(p.duration_s / dt))
    done = 0
    while done < steps:
        n = min(chunk, steps - done)
        plant.rollout(plant.controls(n))
        done += n
        t = plant.data.time
        bowl_R = plant.data.body("bowl").xmat.reshape(3, 3)
        bowl_o = plant.data.body("bowl").xpos
        for k, name in enumerate(names):
            xw = plant.data.body(name).xipos.copy()
            x = bowl_R.T @ (xw - bowl_o)
            r, th = float(np.hypot(x[0], x[1])), float(np.arctan2(x[1], x[0]) % (2 * np.pi))
            on_track = (
                r > R - W - 0.005 and x[2] > float(helix.surface_z(TRACK, np.array(min(r, R)), np.array(th))) - 0.002
            )
            if on_track and th_enter - np.deg2rad(6) < th < th_enter and name not in pending:
                _, Rf = helix.track_frame(TRACK, th)
                Rp = plant.data.body(name).xmat.reshape(3, 3)
                pid, _ = _pose_of(part, poses, Rf.T @ bowl_R.T @ Rp)
                fate = "passed" if passes.get(pid, False) else "rejected"
                pending[name] = (pid, fate)
                o, Rf2 = helix.track_frame(TRACK, p.trap_theta)
                ctx.predict_fate(
                    name,
                    t + (p.trap_theta - th) * R / 0.05,
                    fate,
                    pos_m=bowl_o + bowl_R @ o,
                    label=f"pose {pid}: {fate}",
                )
            in_pit = (
                p.trap_theta - up - 0.02 < th < p.trap_theta + down + 0.02
                and r > R - W - 0.01
                and x[2] < float(helix.surface_z(TRACK, np.array(min(r, R)), np.array(th))) - 0.008
            )
            if name in pending and (in_pit or (on_track and th_leave < th < th_leave + np.deg2rad(10))):
                pid, fate = pending.pop(name)
                events.append(
                    {
                        "part": name,
                        "pose": pid,
                        "predicted": fate,
                        "simulated": "rejected" if in_pit else "passed",
                        "t_s": t,
                    }
                )
                sim.event("trap", f"{name} pose {pid}: predicted {fate}, simulated {events[-1]['simulated']}")
            if in_pit or (on_track and th > th_top):
                if not in_pit:
                    _, Rf = helix.track_frame(TRACK, th)
                    pid, _ = _pose_of(part, poses, Rf.T @ bowl_R.T @ plant.data.body(name).xmat.reshape(3, 3))
                    delivered.append(pid)
                    sim.event("delivered", f"{name} delivered in pose {pid}")
                pending.pop(name, None)
                pos, q = drop_pose(k % 4)
                plant.place(name, bowl_o + bowl_R @ pos, q)
        mujoco.mj_forward(plant.model, plant.data)

    oriented = sum(1 for d in delivered if d in fed)
    checks = []
    notes = []
    if events:
        checks.append(
            Check(
                "trap_fates",
                [e["predicted"] for e in events],
                [e["simulated"] for e in events],
                "equal for every passage",
                all(e["predicted"] == e["simulated"] for e in events),
            )
        )
    else:
        notes.append(f"no part reached the trap within {p.duration_s:g} s")
    if delivered:
        checks.append(
            Check("delivered_in_fed_pose", fed, delivered, "every delivered pose is fed", oriented == len(delivered))
        )
    else:
        notes.append(f"no part reached the top of the track within {p.duration_s:g} s")
    return ScenarioResult(
        metrics={
            "delivered": len(delivered),
            "delivered_oriented": oriented,
            "oriented_per_min": oriented * 60.0 / p.duration_s,
            "trap_passages": len(events),
            "trap_rejections": sum(e["simulated"] == "rejected" for e in events),
            "trap_disagreements": sum(e["predicted"] != e["simulated"] for e in events),
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="bowl-feed",
    device="bowl",
    description="parts dropped into the vibrating helical bowl climb through a V-trap; oriented parts per minute",
    params=(
        Param("part", str, "l-block", help="built-in 3-D part name or a mesh file", check=_check_part),
        Param("n_parts", int, 20, help="parts dropped into the bowl", minimum=1, maximum=40),
        Param("duration_s", float, 30.0, unit="s", help="simulated drive time", minimum=0.5, maximum=600.0),
        Param("alpha", float, 0.6283, unit="rad", help="left trap edge angle", minimum=0.05, maximum=3.09),
        Param("beta", float, 2.7705, unit="rad", help="right trap edge angle (> alpha)", minimum=0.05, maximum=3.09),
        Param(
            "trap_theta",
            float,
            float(np.deg2rad(200.0)),
            unit="rad",
            help="trap apex angle along the helix",
            minimum=1.0,
            maximum=5.5,
        ),
        Param(
            "accel_g", float, 2.5, unit="g", help="track acceleration amplitude at the wall", minimum=0.0, maximum=6.0
        ),
        Param("freq_hz", float, 20.0, unit="Hz", help="drive frequency", minimum=5.0, maximum=120.0),
        Param(
            "angle_rad",
            float,
            float(np.deg2rad(20.0)),
            unit="rad",
            help="vibration line above the track",
            minimum=0.0,
            maximum=1.2,
        ),
    ),
    run=run,
)
