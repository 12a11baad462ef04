"""bowl-feed: parts dropped into the vibrating helical bowl climb the track through a V-trap.

Prediction (pure, ``feedsim.bowl.traps``): when a part on the track comes within 6 degrees of the trap's
zone, its pose is identified (the stable track pose whose placed vertex set is nearest the simulated
one) and its fate predicted: the trap passes it iff it is the fed pose (checked).  10 mm before the pit
the prediction is also made for the part's measured placement (the identified pose with its wall
contact as far off the insert as measured: ``traps.critical_beta`` of ``hopping.perturbed_pose``;
reported, not checked).  The trap is by default the part's designed one (``alpha = beta = 0``:
:func:`designed_trap`, ``vtrap design``'s ``dynamic_trap`` at the run's drive and tilt).  The conveying
theory (``feedsim.bowl.conveying``, the helix's wall-side drive and slope) predicts the climbing speed.
Simulation: MuJoCo's bowl (``models/bowl``: one-turn helical track with the trap, driven by an in-phase
twist and lift; the track's tilt ``tilt_rad``, default 1 degree; the trap's straight wall insert and
lead-in polished to ``insert_mu``, the apex ``trap_apex_m`` along it from its middle) with ``n_parts``
parts fed by a hopper at seeded random positions and orientations. A part falling through the trap (8 mm
under the track over its span; also a part on the bottom below the span) is put back into the bowl by
the return chute: dropped at a seeded random spot of the bottom cone, seeded random orientation
(``return_chute=0`` lets it fall to the bottom under the shelf instead and find its own way round to the
foot: measured, 40 mm parts on end do not pass under the shelf, pile up under the trap and jam it); a
part reaching the top of the track is delivered (counted with its pose) and put back the same way (the
bowl stays full).

Every 0.25 s each part's zone is logged (:func:`feedsim.bowl.helix.zone_of`: centre, wall_bottom, helix,
trap, past_trap, pit), so the summary says where every part is at the end, which parts are stuck (on the
track, moved < 3 mm in the last 5 s), how many fell off the track's inner edge, the measured climbing
speed on the helix beside the theory's, and the oriented rate factored: arrivals at the trap per minute x
the fed pose's share of them x the share of those that passed.

Checks: each resolved trap passage's simulated fate equals the predicted one (``trap_fates``; and with a
part lost off the track in the trap's zone counted as not passed, ``trap_fates_with_losses``); every
delivered part is in the fed pose. Metric: oriented parts delivered per minute.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from feedsim.parts3d.library import check_part_spec
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Scenario, ScenarioResult

if TYPE_CHECKING:
    from feedsim.bowl.hopping import DynamicTrap
    from feedsim.bowl.poses import TrackPose
    from feedsim.bowl.track import BowlTrack
    from feedsim.parts3d.part import Part3D

STUCK_WINDOW_S = 5.0  # a part on the track that moved less than STUCK_MOVE_M in this long is stuck
STUCK_MOVE_M = 0.003
SAMPLE_S = 0.25  # bookkeeping interval (simulated time)
DROP_R_MIN_M = 0.06  # drop spots start beyond the 30-degree centre cone (50 mm)
DROP_HEIGHT_M = 0.075  # C over the cone at a drop: the lowest point of a 30 mm-radius part clears 40 mm tall parts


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


_DESIGNS: dict[tuple, DynamicTrap | None] = {}


def designed_trap(
    part: Part3D, poses: list[TrackPose], track: BowlTrack, drive: tuple[float, float, float]
) -> DynamicTrap | None:
    """The part's designed trap on this track: ``vtrap design PART``'s ``dynamic_trap``, computed here
    by the same code (:func:`feedsim.bowl.traps.design` over Sigma, 0.25-degree alpha grid, then
    :func:`feedsim.bowl.hopping.robust_dynamic` at the conveying theory's speed under ``drive``
    (accel g, Hz, rad) on the track's slope and tilt).  A :class:`feedsim.bowl.hopping.DynamicTrap`
    (alpha, beta rad; fed pose), or None when Sigma is empty.  Cached per part, track and drive."""
    from feedsim.bowl import conveying, hopping, traps

    key = (part.digest, track.width_m, track.slope_rad, track.tilt_rad, track.mu, tuple(drive))
    if key not in _DESIGNS:
        d = traps.design(poses, track.width_m, traps.DESIGN_ALPHA_RANGE_RAD, traps.DESIGN_BETA_RANGE_RAD)
        v = float(np.asarray(conveying.steady_state(*drive, track.slope_rad, track.mu).speed_m_s))
        _DESIGNS[key] = hopping.robust_dynamic(
            d, part, speed_m_s=v, drive=tuple(drive), slope_rad=track.slope_rad, tilt_rad=track.tilt_rad
        )
    return _DESIGNS[key]


def _wall_gap(track: BowlTrack, trap, X: np.ndarray, x_from: float) -> float | None:
    """Distance (m) of a part's wall contact from the trap's straight insert: the smallest distance of its
    vertices ``X`` (n, 3, bowl frame) from the insert's face (it leans back by the track's tilt, square
    to the floor), over the vertices beside the straight part of it (trap-frame x >= ``x_from``, m);
    None when none is."""
    from feedsim.bowl import helix

    xy = helix.plan_to_trap(track, trap, X[:, :2])
    on = xy[:, 0] >= x_from
    if not np.any(on):
        return None
    z_f = float(helix.surface_z(track, np.array(track.radius_m), np.array(trap.theta_rad)))
    d = xy[on, 1] * np.cos(track.tilt_rad) + (X[on, 2] - z_f) * np.sin(track.tilt_rad)
    return float(max(np.min(d), 0.0))


def _helix_speed_theory(p, track) -> float:
    """Point-mass conveying speed (m/s) on the helix at the wall: the bowl's drive there is
    ``accel_g`` along a line ``angle_rad`` above the track, whose slope is the helix angle."""
    from feedsim.bowl.conveying import steady_state

    res = steady_state(p.accel_g, p.freq_hz, p.angle_rad, track.slope_rad, track.mu)
    return float(np.asarray(res.speed_m_s))


def run(ctx: RunContext) -> ScenarioResult:
    import mujoco

    from feedsim.bowl import helix
    from feedsim.bowl.bowl_plant import polish_trap_wall
    from feedsim.bowl.hopping import dynamic_check, perturbed_pose
    from feedsim.bowl.plant import BOTTOM_CONE_RAD, Drive, HelixBowlPlant, build_bowl
    from feedsim.bowl.poses import track_poses
    from feedsim.bowl.track import TRACK
    from feedsim.bowl.traps import MIN_ALPHA_RAD, check, critical_beta, prepare
    from feedsim.contact.bowl import BOWL_TRACK
    from feedsim.errors import InputError
    from feedsim.parts3d import load_part3d
    from feedsim.sim.scene import add_part, compile_scene

    p = ctx.params
    track = replace(TRACK, tilt_rad=p.tilt_rad)
    part = load_part3d(p.part)
    poses = track_poses(part)
    if (p.alpha == 0.0) != (p.beta == 0.0):
        raise InputError("alpha and beta: set both (a trap) or neither (0, 0: the part's designed trap)")
    if p.alpha == 0.0:
        dt = designed_trap(part, poses, track, (p.accel_g, p.freq_hz, p.angle_rad))
        if dt is None:
            raise InputError(f"part {p.part!r}: no V-trap on this track feeds exactly one pose (Sigma is empty)")
        alpha, beta = float(dt.alpha), float(dt.beta)
        trap_source = (
            f"designed (vtrap design's dynamic_trap at this drive and tilt: fed pose {dt.pose},"
            f" rejections {'all' if dt.reliable else 'not all'} reliable)"
        )
    else:
        alpha, beta = float(p.alpha), float(p.beta)
        trap_source = "set by the caller"
    if not MIN_ALPHA_RAD <= alpha < beta:
        raise InputError(f"alpha ({alpha:g}) must be >= {MIN_ALPHA_RAD:g} and smaller than beta ({beta:g})")
    rows = check(poses, track.width_m, alpha, beta)
    passes = {r["id"]: r["passes"] for r in rows}
    fed = [i for i, ok in passes.items() if ok]
    # the dynamic topple criterion at this drive and tilt (docs/bowl.md): which rejections it calls reliable
    dyn = dynamic_check(
        part, poses, track.width_m, alpha, beta, drive=(p.accel_g, p.freq_hz, p.angle_rad), tilt_rad=track.tilt_rad
    )
    unreliable = sorted(i for i, d in dyn.items() if not passes[i] and d.get("rejection_reliable") is False)
    trap = helix.HelixTrap(p.trap_theta, alpha, beta, apex_x_m=p.trap_apex_m)
    root = build_bowl(track=track, trap=trap, regime=BOWL_TRACK)
    polish_trap_wall(root, track, p.insert_mu)
    rng = ctx.rng
    names = [f"part{i}" for i in range(p.n_parts)]
    R = track.radius_m

    def random_quat() -> np.ndarray:
        q = rng.normal(size=4)
        return q / np.linalg.norm(q)

    # the hopper: parts wait outside the bowl, weightless (gravcomp), until their feed time
    for i, n in enumerate(names):
        body = add_part(root, part, name=n, pos=[2.0 + 0.1 * i, 2.0, 0.5])
        body.gravcomp = 1.0
    sim = ctx.simulate(compile_scene(root))
    drive = Drive(p.accel_g, p.freq_hz, p.angle_rad)
    plant = HelixBowlPlant(sim, drive=drive, track=track)
    plant.start_drive()
    v_theory = _helix_speed_theory(p, track)
    # drop spots: on the cone clear of the track's inner edge by the part's plan radius and 5 mm (a part
    # dropped further out can land across the shelf past the trap), C DROP_HEIGHT_M over the cone (its
    # lowest point above any resting part)
    verts = np.asarray(part.mesh.vertices) - part.com
    r_out = R - track.width_m - float(np.max(np.linalg.norm(verts, axis=1))) - 0.005
    if r_out <= DROP_R_MIN_M:
        raise InputError(
            f"part {p.part!r} is too large for the bowl's drop zone"
            f" (radius about C > {R - track.width_m - DROP_R_MIN_M - 0.005:.3f} m)"
        )

    def return_pose() -> np.ndarray:
        """Bowl-frame drop point of the hopper and the return chute: a seeded spot of the cone."""
        r, a = rng.uniform(DROP_R_MIN_M, r_out), rng.uniform(0, 2 * np.pi)
        return np.array([r * np.cos(a), r * np.sin(a), (R - r) * np.tan(BOTTOM_CONE_RAD) + DROP_HEIGHT_M])

    hopper = list(names)  # parts not yet fed, in feed order

    def feed(t: float) -> None:
        """Drop the hopper's parts whose feed time (index x feed_interval_s) has come."""
        bowl_R = plant.data.body("bowl").xmat.reshape(3, 3)
        bowl_o = plant.data.body("bowl").xpos
        while hopper and names.index(hopper[0]) * p.feed_interval_s <= t + 1e-9:
            name = hopper.pop(0)
            plant.model.body_gravcomp[plant.model.body(name).id] = 0.0
            plant.place(name, bowl_o + bowl_R @ return_pose(), random_quat())

    feed(0.0)

    lo, hi = helix.trap_span(track, trap)
    th_top = helix.ramp_end(track) - np.deg2rad(4)
    pending: dict[str, tuple[int, str, float]] = {}
    near_apex: dict[str, list[float]] = {}
    placed: dict[str, tuple[str, float | None]] = {}  # fate predicted at the placement before the pit, gap m
    part_v = np.asarray(part.mesh.vertices)  # body frame: the part's mesh frame (MuJoCo body = mesh frame)
    # the prediction point: C 10 mm before the trap's left edge reaches it (trap frame x, m, per pose)
    x_place = {q.id: min(-float(q.com[1]) / np.tan(alpha), 0.0) - 0.010 for q in poses}
    x_chord = helix.LEADIN_TO_M - trap.apex_x_m  # the straight insert begins here (trap frame x, m)
    placed_cache: dict[tuple[int, int], str] = {}

    def _placed_fate(pid: int, gap: float) -> str:
        """Quasi-static fate of pose ``pid`` with its wall contact ``gap`` m off the wall (0.1 mm steps)."""
        key = (pid, int(round(max(gap, 0.0) / 1e-4)))
        if key not in placed_cache:
            q = perturbed_pose(poses[pid], wall_gap_m=key[1] * 1e-4, yaw_rad=0.0)
            ok = critical_beta(prepare(q, track.width_m), alpha, np.pi - 1e-6) > beta
            placed_cache[key] = "passed" if ok else "rejected"
        return placed_cache[key]

    passages: list[dict] = []
    delivered: list[dict] = []
    crossed: set[str] = set()  # parts on the track past the trap after a recorded passage
    returned: Counter = Counter()
    fell_off: list[float] = []  # theta (rad) where a part left the track sideways (not into the pit)
    climbs: list[tuple[float, float]] = []  # (advance along the wall m, time s) of on-helix samples
    history: dict[str, list[tuple[float, np.ndarray]]] = {n: [] for n in names}
    last: dict[str, tuple[str, np.ndarray]] = {}
    dt = plant.model.opt.timestep
    chunk = int(round(SAMPLE_S / dt))
    steps = int(round(p.duration_s / dt))
    done = 0
    while done < steps:
        n = min(chunk, steps - done)
        plant.rollout(plant.controls(n))
        done += n
        t = plant.data.time
        bowl_R = plant.data.body("bowl").xmat.reshape(3, 3)
        bowl_o = plant.data.body("bowl").xpos
        for name in names:
            if name in hopper:
                continue
            x = bowl_R.T @ (plant.data.body(name).xipos - bowl_o)
            r, th = float(np.hypot(x[0], x[1])), float(np.arctan2(x[1], x[0]) % (2 * np.pi))
            zone = helix.zone_of(track, trap, r, th, float(x[2]))
            prev_zone, prev_x = last.get(name, ("drop", x))
            if zone == "helix" and prev_zone == "helix":
                dth = (th - float(np.arctan2(prev_x[1], prev_x[0]))) % (2 * np.pi)
                if dth < 1.0:
                    climbs.append((R * dth, n * dt))
            if prev_zone in ("helix", "trap", "past_trap") and zone in ("centre", "wall_bottom"):
                fell_off.append(th)
            history[name].append((t, x.copy()))
            last[name] = (zone, x.copy())
            if zone == "helix" and lo - np.deg2rad(6) < th and name not in pending:
                _, Rf = helix.track_frame(track, th)
                pid, _ = _pose_of(part, poses, Rf.T @ bowl_R.T @ plant.data.body(name).xmat.reshape(3, 3))
                fate = "passed" if passes.get(pid, False) else "rejected"
                pending[name] = (pid, fate, t)
                o, _ = helix.track_frame(track, p.trap_theta)
                ctx.predict_fate(
                    name,
                    t + (p.trap_theta - th) * R / max(v_theory, 1e-3),
                    fate,
                    pos_m=bowl_o + bowl_R @ o,
                    label=f"pose {pid}: {fate}",
                )
            if name in pending:  # C's distance from the insert within 15 mm of the apex (trap frame y, m)
                tx, ty = helix.plan_to_trap(track, trap, x[:2])
                if abs(tx) < 0.015:
                    near_apex.setdefault(name, []).append(float(ty))
                pid = pending[name][0]
                if name not in placed and tx >= x_place[pid]:
                    # the placement just before the pit: the quasi-static check of the identified pose at
                    # the measured distance of its wall contact from the insert
                    b = plant.data.body(name)
                    Xb = (bowl_R.T @ (b.xmat.reshape(3, 3) @ part_v.T + (b.xpos - bowl_o)[:, None])).T
                    gap = _wall_gap(track, trap, Xb, x_chord)
                    fate2 = pending[name][1] if gap is None else _placed_fate(pid, gap)
                    placed[name] = (fate2, gap)
                    label = "" if gap is None else f", {gap * 1e3:.1f} mm off the insert"
                    ctx.predict_fate(
                        name, t + max(-tx, 0.0) / max(v_theory, 1e-3), fate2, label=f"pose {pid}{label}: {fate2}"
                    )
            resolved = None
            if name in pending:
                if zone == "pit":
                    resolved = "rejected"
                elif zone == "past_trap":
                    resolved = "passed"
                elif zone in ("centre", "wall_bottom"):
                    resolved = "fell_off"
            if resolved is not None:
                pid, fate, t_in = pending.pop(name)
                ys = near_apex.pop(name, [])
                fate_at, gap = placed.pop(name, (fate, None))
                passages.append(
                    {
                        "part": name,
                        "pose": pid,
                        "predicted": fate,
                        "predicted_at_placement": fate_at,
                        "wall_gap_m": gap,
                        "simulated": resolved,
                        "t_s": t,
                        "dt_s": t - t_in,
                        "apex_y_m": (min(ys), max(ys)) if ys else None,
                    }
                )
                sim.event("trap", f"{name} pose {pid}: predicted {fate}, simulated {resolved}")
                if resolved == "passed":
                    crossed.add(name)
            put_back = None
            if zone == "pit" and p.return_chute:
                put_back = "pit"
            elif zone == "past_trap" and th > th_top:
                _, Rf = helix.track_frame(track, th)
                pid, _ = _pose_of(part, poses, Rf.T @ bowl_R.T @ plant.data.body(name).xmat.reshape(3, 3))
                delivered.append({"part": name, "pose": pid, "t_s": t, "via_trap": name in crossed})
                sim.event("delivered", f"{name} delivered in pose {pid}")
                put_back = "top"
            if put_back is not None:
                returned[put_back] += 1
                pending.pop(name, None)
                near_apex.pop(name, None)
                crossed.discard(name)
                plant.place(name, bowl_o + bowl_R @ return_pose(), random_quat())
                last[name] = ("drop", np.zeros(3))
                history[name].clear()
        feed(t)
        mujoco.mj_forward(plant.model, plant.data)

    # where every part is at the end, and which are stuck on the track
    t_end = plant.data.time
    final = Counter()
    stuck: list[str] = []
    for name in names:
        zone, x = last.get(name, ("hopper" if name in hopper else "drop", np.zeros(3)))
        final[zone] += 1
        recent = [xx for tt, xx in history[name] if tt >= t_end - STUCK_WINDOW_S - 1e-9]
        if zone in ("helix", "trap", "past_trap") and history[name] and history[name][0][0] <= t_end - STUCK_WINDOW_S:
            if max(np.linalg.norm(xx - x) for xx in recent) < STUCK_MOVE_M:
                th_r = float(np.arctan2(x[1], x[0]) % (2 * np.pi))
                r_p = float(np.hypot(x[0], x[1]))
                dz = float(x[2] - helix.surface_z(track, np.array(min(r_p, R)), np.array(th_r)))
                stuck.append(
                    f"{name} ({zone}, {np.rad2deg(th_r):.0f} deg, {(R - r_p) * 1e3:.0f} mm in from the wall,"
                    f" C {dz * 1e3:+.0f} mm over the surface)"
                )
    oriented = sum(1 for d in delivered if d["pose"] in fed)
    resolved = [e for e in passages if e["simulated"] in ("passed", "rejected")]
    # the rate, factored: parts reaching the trap x the fed pose's share of them x the share of those passing
    minutes = p.duration_s / 60.0
    arrivals = [e["pose"] for e in passages] + [v[0] for v in pending.values()]  # identified at the trap
    fed_arr = [e for e in passages if e["pose"] in fed]
    fed_passed = sum(e["simulated"] == "passed" for e in fed_arr)
    fed_pending = sum(v[0] in fed for v in pending.values())
    in_transit = len(crossed)  # passed the trap, not yet at the top
    v_sim = sum(a for a, _ in climbs) / max(sum(b for _, b in climbs), 1e-9)
    checks = []
    notes = [
        f"fed pose(s) {fed}; trap T({alpha:.4f}, {beta:.4f}) {trap_source} at {np.rad2deg(p.trap_theta):.0f} deg,"
        f" track tilt {np.rad2deg(track.tilt_rad):.2f} deg",
        "rejections the dynamic topple criterion calls unreliable at this drive and tilt: "
        + (", ".join(f"pose {i} (tip ratio {dyn[i]['tip_ratio']:.2f})" for i in unreliable) or "none"),
        "parts at the end: " + ", ".join(f"{k} {final[k]}" for k in (*helix.ZONES, "drop", "hopper") if final[k]),
        f"stuck on the track (moved < {STUCK_MOVE_M * 1e3:g} mm in {STUCK_WINDOW_S:g} s): "
        + (", ".join(stuck) or "none"),
        f"climbing speed on the helix: {v_sim * 1e3:.1f} mm/s measured, {v_theory * 1e3:.1f} mm/s point-mass theory",
        "trap passages by pose (simulated fate): "
        + (
            ", ".join(
                f"pose {k}: {dict(Counter(e['simulated'] for e in passages if e['pose'] == k))}"
                for k in sorted({e["pose"] for e in passages})
            )
            or "none"
        ),
    ]
    if arrivals:
        n_fed = len(fed_arr) + fed_pending
        notes.append(
            f"rate: {len(arrivals)} parts reached the trap ({len(arrivals) / minutes:.1f}/min)"
            f" x fed-pose share {n_fed}/{len(arrivals)}"
            + (f" x passed {fed_passed}/{len(fed_arr)}" if fed_arr else "")
            + (f" ({fed_pending} fed still at the trap)" if fed_pending else "")
            + f" = {fed_passed / minutes:.2f} oriented/min through the trap; delivered at the top {oriented}"
            f" ({oriented / minutes:.2f}/min), {in_transit} past the trap still on the track at the end"
        )
        share = Counter(arrivals)
        notes.append(
            "arrivals at the trap by pose (share): "
            + ", ".join(
                f"pose {k}{'*' if k in fed else ''} {v} ({v / len(arrivals):.0%})" for k, v in sorted(share.items())
            )
            + " (* fed)"
        )
    if fed_arr:
        c_y = {k: float(poses[k].com[1]) for k in fed}  # the fed pose's C off the wall, resting against it

        def at_apex(e: dict) -> str:
            if e["apex_y_m"] is None:
                return "never within 15 mm of the apex"
            lo_y, hi_y = e["apex_y_m"]
            return f"C {lo_y * 1e3:.0f}-{hi_y * 1e3:.0f} mm off the insert within 15 mm of the apex"

        def gap_s(e: dict) -> str:
            g = e["wall_gap_m"]
            return (
                ""
                if g is None
                else f", {g * 1e3:.1f} mm off the insert 10 mm before the pit (there: {e['predicted_at_placement']})"
            )

        notes.append(
            "fed-pose passages (C "
            + ", ".join(f"{c_y[k] * 1e3:.0f}" for k in fed)
            + " mm off the wall when against it): "
            + "; ".join(f"{e['part']} {e['simulated']} at {e['t_s']:.1f} s{gap_s(e)}, {at_apex(e)}" for e in fed_arr)
        )
    if fell_off:
        notes.append(
            f"{len(fell_off)} parts fell off the track's inner edge (not into the pit) at "
            + ", ".join(f"{np.rad2deg(a):.0f}" for a in sorted(fell_off))
            + " deg"
        )
    if resolved:
        checks.append(
            Check(
                "trap_fates",
                [e["predicted"] for e in resolved],
                [e["simulated"] for e in resolved],
                "equal for every passage that reached the pit or left the trap on the track",
                all(e["predicted"] == e["simulated"] for e in resolved),
            )
        )
    else:
        notes.append(f"no part crossed the trap within {p.duration_s:g} s")
    # stricter: a part that left the track's inner edge at the trap (not into the pit) did not pass
    # either, so a fed pose lost that way disagrees and a wrong pose leaving that way agrees
    left = [e for e in passages if e["simulated"] == "fell_off"]
    if left:
        checks.append(
            Check(
                "trap_fates_with_losses",
                [e["predicted"] for e in passages],
                ["passed" if e["simulated"] == "passed" else "rejected" for e in passages],
                "equal for every passage, a part that fell off the track in the trap's zone counted as not passed",
                all((e["predicted"] == "passed") == (e["simulated"] == "passed") for e in passages),
            )
        )
    for e in passages:
        if e["simulated"] in ("passed", "rejected") and e["predicted"] != e["simulated"]:
            notes.append(f"disagreement: {e['part']} pose {e['pose']} predicted {e['predicted']}, {e['simulated']}")
    if delivered:
        checks.append(
            Check(
                "delivered_in_fed_pose",
                fed,
                [d["pose"] for d in delivered],
                "every delivered pose is fed",
                oriented == len(delivered),
            )
        )
        bypass = [d for d in delivered if not d["via_trap"]]
        if bypass:
            notes.append(
                f"{len(bypass)} delivered without a recorded trap passage (never seen on the helix just before"
                " the trap: came onto the track at or past it): "
                + ", ".join(f"{d['part']} pose {d['pose']} at {d['t_s']:.1f} s" for d in bypass)
            )
    else:
        notes.append(f"no part reached the top of the track within {p.duration_s:g} s")
    return ScenarioResult(
        metrics={
            "delivered": len(delivered),
            "delivered_oriented": oriented,
            "delivered_wrong_pose": len(delivered) - oriented,
            "delivered_bypassing_trap": sum(not d["via_trap"] for d in delivered),
            "oriented_per_min": oriented * 60.0 / p.duration_s,
            "trap_alpha_rad": alpha,
            "trap_beta_rad": beta,
            "fed_pose": fed[0] if len(fed) == 1 else -1,
            "arrivals_at_trap": len(arrivals),
            "arrivals_per_min": len(arrivals) / minutes,
            "fed_pose_arrivals": len(fed_arr) + fed_pending,
            "fed_pose_share": (len(fed_arr) + fed_pending) / max(len(arrivals), 1),
            "fed_pose_passed": fed_passed,
            "fed_pose_lost": sum(e["simulated"] != "passed" for e in fed_arr),
            "fed_pose_off_wall": sum(e["predicted_at_placement"] != "passed" for e in fed_arr),
            "trap_disagreements_at_placement": sum(e["predicted_at_placement"] != e["simulated"] for e in resolved),
            "oriented_through_trap_per_min": fed_passed / minutes,
            "passed_in_transit_at_end": in_transit,
            "first_delivery_s": min((d["t_s"] for d in delivered), default=float("nan")),
            "trap_passages": len(passages),
            "trap_passed": sum(e["simulated"] == "passed" for e in passages),
            "trap_rejections": sum(e["simulated"] == "rejected" for e in passages),
            "trap_fell_off": sum(e["simulated"] == "fell_off" for e in passages),
            "trap_disagreements": sum(e["predicted"] != e["simulated"] for e in resolved),
            "fell_off_track": len(fell_off),
            "unreliable_rejections": len(unreliable),
            "stuck_on_track": len(stuck),
            **{f"final_{k}": final[k] for k in (*helix.ZONES, "drop", "hopper")},
            "helix_speed_m_s": v_sim,
            "helix_speed_theory_m_s": v_theory,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="bowl-feed",
    device="bowl",
    description="parts dropped into the vibrating helical bowl climb through a V-trap; oriented parts per minute",
    params=(
        Param("part", str, "hex-prism", help="built-in 3-D part name or a mesh file", check=check_part_spec),
        Param("n_parts", int, 20, help="parts dropped into the bowl", minimum=1, maximum=40),
        Param(
            "feed_interval_s",
            float,
            0.5,
            unit="s",
            help="the hopper drops one part every this long onto the cone (at least the 0.25 s bookkeeping"
            " step: one drop per step, so two parts are never dropped at once)",
            minimum=SAMPLE_S,
            maximum=10.0,
        ),
        Param(
            "return_chute",
            int,
            1,
            help="1: parts rejected by the trap are put back on the bottom cone",
            minimum=0,
            maximum=1,
        ),
        Param(
            "insert_mu",
            float,
            0.2,
            help="friction of the polished straight wall insert and lead-in at the trap (0.4: as the track;"
            " on a 1-degree track the fed pose then spins on it into the pit)",
            minimum=0.05,
            maximum=0.4,
        ),
        Param("duration_s", float, 60.0, unit="s", help="simulated drive time", minimum=0.5, maximum=600.0),
        Param(
            "tilt_rad",
            float,
            float(np.deg2rad(1.0)),
            unit="rad",
            help="track tilt towards the wall (1 deg: every designed rejection reliable; docs/bowl.md)",
            minimum=0.0,
            maximum=float(np.deg2rad(5.0)),
        ),
        # 0, 0: the part's designed trap, computed at the start of the run (designed_trap: vtrap design's
        # dynamic_trap; l-block on the 1-degree track T(0.6370, 2.7979), 160/160 rejections and 20/20 fed
        # on the straight track; docs/bowl.md)
        Param(
            "alpha",
            float,
            0.0,
            unit="rad",
            help="left trap edge angle (0, with beta 0: the part's designed trap, vtrap design's dynamic_trap)",
            minimum=0.0,
            maximum=3.09,
        ),
        Param(
            "beta",
            float,
            0.0,
            unit="rad",
            help="right trap edge angle (> alpha; 0, with alpha 0: the part's designed trap)",
            minimum=0.0,
            maximum=3.09,
        ),
        Param(
            "trap_theta",
            float,
            float(np.deg2rad(270.0)),
            unit="rad",
            help="trap apex angle along the helix (270 deg: where the track is a shelf, rejects drop clear)",
            minimum=1.0,
            maximum=5.5,
        ),
        Param(
            "trap_apex_m",
            float,
            -0.020,
            unit="m",
            help="the apex's position along the trap's straight wall insert from its middle (negative: upstream,"
            " where the bowl's twist presses parts onto the insert; at 0 the drive turns them off it past the apex)",
            minimum=-0.025,
            maximum=0.025,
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
