"""The bowl feeder's MuJoCo side: the straight track segment (conveying and V-trap tests).

The only module of :mod:`feedsim.bowl` that imports MuJoCo.  ``models/bowl/straight.xml`` holds the
track skeleton (a track body on a slide joint along the vibration line, the wall); this module sets
the slope, tilt and vibration axis from a :class:`~feedsim.bowl.track.BowlTrack`, adds the floor
(one box, or the two convex pieces either side of a V-trap), the parts and their sensors, and
drives the track with the force M a(t) + k s(t) - M g.axis that makes it follow
s(t) = -(A / omega^2) sin(omega t) along the vibration line (acceleration A sin(omega t)).

Frames: world z up; the body ``track_frame`` is the design tools' track frame (x along the track,
parts travel +x; the wall face at y = 0; floor surface z = 0), rotated by the slope (about y) and
the tilt towards the wall (about x).  Metres, seconds, radians; quaternions wxyz.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from feedsim.bowl.conveying import G  # m/s^2, the one definition
from feedsim.bowl.poses import TrackPose
from feedsim.bowl.track import TRACK, BowlTrack
from feedsim.bowl.track import TRAP_DRIVE as _TRAP_DRIVE
from feedsim.parts3d.part import Part3D
from feedsim.paths import MODELS_DIR
from feedsim.sim.plant import Plant
from feedsim.sim.scene import add_part

TRACK_MASS_KG = 20.0  # models/bowl/straight.xml
DRIVE_STIFFNESS_N_M = 2000.0  # models/bowl/straight.xml, class "drive"


@dataclass(frozen=True)
class Drive:
    """Track vibration: acceleration amplitude (g) along the line at ``angle_rad`` above the floor."""

    accel_g: float
    freq_hz: float
    angle_rad: float

    @property
    def omega(self) -> float:
        return 2 * np.pi * self.freq_hz

    def s(self, t: np.ndarray) -> np.ndarray:
        """Displacement along the vibration line (m)."""
        return -(self.accel_g * G / self.omega**2) * np.sin(self.omega * t)

    def sdot(self, t: np.ndarray) -> np.ndarray:
        return -(self.accel_g * G / self.omega) * np.cos(self.omega * t)

    def sddot(self, t: np.ndarray) -> np.ndarray:
        return self.accel_g * G * np.sin(self.omega * t)


@dataclass(frozen=True)
class Trap:
    """A V-trap cut into the straight floor: apex at track-frame (x_apex_m, 0)."""

    alpha: float
    beta: float
    x_apex_m: float


def frame_rotation(slope_rad: float, tilt_rad: float) -> np.ndarray:
    """Track frame -> world: R_y(-slope) R_x(tilt) (x climbs by the slope, +y side raised by the tilt)."""
    cs, ss = np.cos(slope_rad), np.sin(slope_rad)
    ct, st = np.cos(tilt_rad), np.sin(tilt_rad)
    ry = np.array([[cs, 0, -ss], [0, 1, 0], [ss, 0, cs]])
    rx = np.array([[1, 0, 0], [0, ct, -st], [0, st, ct]])
    return ry @ rx


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).reshape(-1))
    return q


def floor_pieces(track: BowlTrack, length_m: float, trap: Trap | None) -> list[np.ndarray]:
    """Floor outlines in the track frame (x, y), each a convex polygon (k, 2); x from -L/2 to L/2."""
    x0, x1, w = -length_m / 2, length_m / 2, track.width_m
    if trap is None:
        return [np.array([[x0, 0], [x1, 0], [x1, w], [x0, w]], float)]
    xa = trap.x_apex_m
    xl = xa - w / np.tan(trap.alpha)  # left edge at y = w
    xr = xa - w / np.tan(trap.beta)  # right edge at y = w
    if not (x0 < xl and xr < x1 and x0 < xa < x1):
        raise ValueError("trap does not fit on the straight segment")
    up = np.array([[x0, 0], [xa, 0], [xl, w], [x0, w]], float)
    down = np.array([[xa, 0], [x1, 0], [x1, w], [xr, w]], float)
    return [up, down]


def build_straight(
    *,
    track: BowlTrack = TRACK,
    drive: Drive,
    slope_rad: float | None = None,
    length_m: float = 0.6,
    trap: Trap | None = None,
    timestep_s: float | None = None,
    regime=None,
) -> mjcf.RootElement:
    """The straight-segment scene (no parts yet): slope, tilt, vibration axis and floor set."""
    root = mjcf.from_path(str(MODELS_DIR / "bowl" / "straight_scene.xml"))
    slope = track.slope_rad if slope_rad is None else slope_rad
    R = frame_rotation(slope, track.tilt_rad)
    root.find("body", "track_frame").quat = _quat(R)
    psi = drive.angle_rad
    root.find("joint", "vibration").axis = [np.cos(psi), 0.0, np.sin(psi)]
    tb = root.find("body", "track")
    h = track.floor_thickness_m
    for i, poly in enumerate(floor_pieces(track, length_m, trap)):
        verts = np.vstack([np.c_[poly, np.zeros(len(poly))], np.c_[poly, np.full(len(poly), -h)]])
        for kind, cls in (("collision", "collision"), ("visual", "visual")):
            name = f"floor{i}_{kind}"
            mesh = root.asset.add("mesh", name=name, vertex=verts.ravel())
            tb.add("geom", name=name, type="mesh", mesh=mesh, dclass=cls)
    wall_len = length_m / 2
    for g in ("wall_collision", "wall_visual"):
        geom = root.find("geom", g)
        geom.size = [wall_len, 0.005, track.wall_height_m / 2]
        geom.pos = [0.0, -0.005, track.wall_height_m / 2 - h]
    if regime is not None:
        regime.apply(root)
    if timestep_s is not None:
        root.option.timestep = timestep_s
    root.find("geom", "wall_collision").friction = [track.mu, 0.005, 0.0001]
    root.default.find("default", "bowl").geom.friction = [track.mu, 0.005, 0.0001]
    root.default.find("default", "part").geom.friction = [track.mu, 0.005, 0.0001]
    return root


def _add_sensors(root: mjcf.RootElement, name: str) -> None:
    root.sensor.add("framepos", name=f"{name}_pos", objtype="body", objname=name, reftype="xbody", refname="track")
    root.sensor.add(
        "framequat", name=f"{name}_quat", objtype="xbody", objname=name, reftype="xbody", refname="track_frame"
    )


def add_coupon(
    root: mjcf.RootElement,
    name: str,
    *,
    track: BowlTrack,
    slope_rad: float,
    size_m=(0.01, 0.01, 0.0025),
    x_m: float = 0.0,
) -> None:
    """A flat box part (the conveying theory's point part) resting on the floor, with a touch sensor.

    ``size_m``: half sizes; it starts 0.1 mm above the floor, 1 mm from the wall, at track x ``x_m``.
    """
    R_f = frame_rotation(slope_rad, track.tilt_rad)
    pos = R_f @ np.array([x_m, size_m[1] + 0.001, size_m[2] + 1e-4])
    body = root.worldbody.add("body", name=name, pos=pos, quat=_quat(R_f))
    body.add("freejoint", name=f"{name}_free")
    pc, pv = root.find("default", "part_collision"), root.find("default", "part_visual")
    body.add("geom", name=f"{name}_collision", type="box", size=list(size_m), dclass=pc, density=1200)
    body.add("geom", name=f"{name}_visual", type="box", size=list(size_m), dclass=pv, density=0)
    s = [size_m[0] * 1.02, size_m[1] * 1.02, size_m[2] * 1.5]
    body.add("site", name=f"{name}_touch_zone", type="box", size=s, group=5)
    root.sensor.add("touch", name=f"{name}_touch", site=f"{name}_touch_zone")
    _add_sensors(root, name)


def pose_world(
    track: BowlTrack, slope_rad: float, pose: TrackPose, x_m: float, y_gap_m: float = 5e-4, z_gap_m: float = 2e-4
) -> tuple[np.ndarray, np.ndarray]:
    """World (origin pos (3,), quat wxyz) of a part frame placed in ``pose`` with C at track x ``x_m``."""
    R_f = frame_rotation(slope_rad, track.tilt_rad)
    T = pose.transform
    p_track = T[:3, 3] + np.array([x_m, y_gap_m, z_gap_m])
    return R_f @ p_track, _quat(R_f @ T[:3, :3])


def add_posed_part(
    root: mjcf.RootElement,
    part: Part3D,
    pose: TrackPose,
    name: str,
    *,
    track: BowlTrack,
    slope_rad: float,
    x_m: float,
    yaw_jitter_rad: float = 0.0,
) -> None:
    """Add a mesh part resting in ``pose`` (C at track x ``x_m``), with its sensors."""
    pos, quat = pose_world(track, slope_rad, pose, x_m)
    if yaw_jitter_rad:
        # turn about the track-frame normal through C
        R_f = frame_rotation(slope_rad, track.tilt_rad)
        c_world = R_f @ (pose.com + np.array([x_m, 5e-4, 2e-4]))
        n = R_f[:, 2]
        qj = np.zeros(4)
        mujoco.mju_axisAngle2Quat(qj, n, yaw_jitter_rad)
        Rj = np.zeros(9)
        mujoco.mju_quat2Mat(Rj, qj)
        Rj = Rj.reshape(3, 3)
        pos = c_world + Rj @ (pos - c_world)
        q2 = np.zeros(4)
        mujoco.mju_mulQuat(q2, qj, quat)
        quat = q2
    add_part(root, part, name=name, pos=pos, quat_wxyz=quat)
    _add_sensors(root, name)


class BowlPlant(Plant):
    """Named access to the straight-track scene (see the module docstring).

    Args:
        sim: the simulation (``ctx.simulate(root)`` or :meth:`Plant.from_root`).
        drive: the track vibration the controls realise.
    """

    def __init__(self, sim, drive: Drive) -> None:
        super().__init__(sim)
        self.drive = drive
        self._ctrl_id = self.model.actuator("vibration_drive").id
        axis_world = self.data.joint("vibration")
        del axis_world
        jid = self.model.joint("vibration").id
        body = self.model.jnt_bodyid[jid]
        mujoco.mj_kinematics(self.model, self.data)
        axis_local = self.model.jnt_axis[jid]
        R = self.data.xmat[body].reshape(3, 3)
        self.axis_world = R @ axis_local
        self.track_mass_kg = float(self.model.body_subtreemass[body])

    def start_drive(self) -> None:
        """Put the track at s = 0 with the sinusoid's initial velocity (phase 0) and forward."""
        d = self.data
        adr_q = self.model.jnt_qposadr[self.model.joint("vibration").id]
        adr_v = self.model.jnt_dofadr[self.model.joint("vibration").id]
        d.qpos[adr_q] = float(self.drive.s(np.array(d.time)))
        d.qvel[adr_v] = float(self.drive.sdot(np.array(d.time)))
        mujoco.mj_forward(self.model, d)

    def controls(self, nstep: int) -> np.ndarray:
        """``(nstep, nu)`` motor forces realising the drive over the next ``nstep`` steps."""
        dt = self.model.opt.timestep
        t = self.data.time + dt * np.arange(nstep)  # force applied during step k acts over [t_k, t_k+1]
        tm = t + 0.5 * dt
        g_axis = float(np.dot(self.model.opt.gravity, self.axis_world))
        stiff = float(self.model.jnt_stiffness[self.model.joint("vibration").id])
        f = self.track_mass_kg * self.drive.sddot(tm) + stiff * self.drive.s(tm) - self.track_mass_kg * g_axis
        ctrl = np.zeros((nstep, self.model.nu))
        ctrl[:, self._ctrl_id] = f
        return ctrl

    def track_s(self) -> float:
        """Track displacement along the vibration line (m)."""
        return float(self.data.joint("vibration").qpos[0])

    def part_in_track(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(COM position (3,) in the vibrating track's frame, m; orientation wxyz relative to the track frame)."""
        return self.data.sensor(f"{name}_pos").data.copy(), self.data.sensor(f"{name}_quat").data.copy()


# --- measurements (conveying: feedsim.bowl.convey_sim, which imports the two helpers below) ------------
def realised_accel_g(s: np.ndarray, dt: float, freq_hz: float) -> float:
    """Acceleration amplitude (g) of the track's displacement record ``s`` (whole periods, step ``dt``):
    the least-squares sinusoid at the drive frequency (a slow drift of the spring mode drops out)."""
    t = dt * np.arange(len(s))
    w = 2 * np.pi * freq_hz
    basis = np.c_[np.sin(w * t), np.cos(w * t), np.ones_like(t), t]
    coef, *_ = np.linalg.lstsq(basis, s, rcond=None)
    return float(np.hypot(coef[0], coef[1]) * w * w / G)


MOTION_SHARE = 0.01  # a motion form counts when it takes more than 1 % of the measured steps


def motion_form(fly: np.ndarray, moving: np.ndarray) -> str:
    """The measured motion form, from per-step masks over the measured window: ``hop`` where the part
    is in flight (``fly``) more than :data:`MOTION_SHARE` of the steps, else ``slide`` where it moves
    relative to the track (``moving``, the caller's rule) more than that, else ``stick``."""
    if fly.mean() > MOTION_SHARE:
        return "hop"
    return "slide" if moving.mean() > MOTION_SHARE else "stick"


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index runs where ``mask`` is True."""
    m = np.concatenate([[False], mask, [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0], strict=True))


def measure_creep(
    *, track: BowlTrack = TRACK, slope_rad: float | None = None, duration_s: float = 2.0, settle_s: float = 0.3
) -> dict:
    """A resting box part on the tilted, sloped, still track: its creep speed (m/s) along and across."""
    from feedsim.contact.bowl import BOWL_TRACK

    slope = track.slope_rad if slope_rad is None else slope_rad
    drive = Drive(0.0, 30.0, track.vib_angle_rad)
    root = build_straight(track=track, drive=drive, slope_rad=slope, regime=BOWL_TRACK)
    add_coupon(root, "coupon", track=track, slope_rad=slope)
    plant = BowlPlant.from_root(root, drive=drive)
    plant.start_drive()
    dt = plant.model.opt.timestep
    n0, n1 = int(settle_s / dt), int(duration_s / dt)
    plant.rollout(plant.controls(n0))
    p0, _ = plant.part_in_track("coupon")
    plant.rollout(plant.controls(n1))
    p1, _ = plant.part_in_track("coupon")
    v = (p1 - p0) / (n1 * dt)
    return {"along_m_s": float(v[0]), "across_m_s": float(v[1]), "slope_rad": slope, "tilt_rad": track.tilt_rad}


TRAP_DRIVE = Drive(*_TRAP_DRIVE)  # the straight track's trap drive (feedsim.bowl.track.TRAP_DRIVE)


def measure_pose_motion(
    part: Part3D,
    pose: TrackPose,
    *,
    track: BowlTrack = TRACK,
    drive: Drive = TRAP_DRIVE,
    settle_cycles: int = 4,
    measure_cycles: int = 8,
) -> dict:
    """MuJoCo: ``part`` in ``pose`` on the flat (untrapped) straight track under ``drive``.

    Measured over ``measure_cycles`` periods after ``settle_cycles``, C_i relative to the track:
    ``advance_m`` (mean advance per cycle, m), ``speed_m_s``, ``flight_fraction`` (share of steps with
    C_i more than ``FLIGHT_THRESHOLD_M`` above its rest height), ``jump_m`` (mean advance per flight,
    0 without flights), ``slide_m`` (forward advance in contact per cycle), ``max_rise_m``,
    ``slide_fraction`` (share of steps moving forward faster than 1 mm/s), ``forward_m`` (forward
    excursion per cycle: every forward displacement, in flight or sliding, summed, per cycle; the part
    slides back the difference to ``advance_m``), ``tilt_rad`` (largest turn of the part), ``motion``
    (stick/slide/hop, as :func:`feedsim.bowl.convey_sim.measure_conveying`).
    """
    from feedsim.contact.bowl import BOWL_TRACK, FLIGHT_THRESHOLD_M

    root = build_straight(track=track, drive=drive, slope_rad=track.slope_rad, regime=BOWL_TRACK)
    add_posed_part(root, part, pose, "part", track=track, slope_rad=track.slope_rad, x_m=-0.15)
    plant = BowlPlant.from_root(root, drive=drive)
    plant.start_drive()
    dt = plant.model.opt.timestep
    per = int(round(1.0 / (drive.freq_hz * dt)))
    plant.rollout(plant.controls(per * settle_cycles))
    sens = plant.rollout(plant.controls(per * measure_cycles))
    pos = sens[:, plant.sensor_slice("part_pos")]
    quat = sens[:, plant.sensor_slice("part_quat")]
    x, z = pos[:, 0], pos[:, 2]
    rest = float(np.percentile(z, 5))
    fly = (z - rest) > FLIGHT_THRESHOLD_M
    dx = np.diff(x, prepend=x[0])
    jumps = [x[min(b, len(x) - 1)] - x[max(a - 1, 0)] for a, b in _segments(fly)]
    hop = fly.mean() > MOTION_SHARE
    # floor normal's turn: z axis of the part-vs-track-frame rotation relative to the first sample
    q0 = quat[0].copy()
    q0[1:] *= -1
    tilt = 0.0
    for q in quat[:: max(1, per // 8)]:
        dq = np.zeros(4)
        mujoco.mju_mulQuat(dq, q, q0)
        tilt = max(tilt, 2 * float(np.arccos(np.clip(abs(dq[0]), 0.0, 1.0))))
    adv = float(x[-1] - x[0]) / measure_cycles
    moving = dx / dt > 1e-3
    return {
        "advance_m": adv,
        "speed_m_s": adv * drive.freq_hz,
        "flight_fraction": float(fly.mean()),
        "jump_m": float(np.mean(jumps)) if (hop and jumps) else 0.0,
        "slide_m": float(np.sum(np.where(~fly & (dx > 0), dx, 0.0))) / measure_cycles,
        "max_rise_m": float((z - rest).max()),
        "slide_fraction": float(moving.mean()),
        "forward_m": float(np.sum(np.clip(dx, 0.0, None))) / measure_cycles,
        "tilt_rad": tilt,
        "motion": motion_form(fly, moving),
    }


def measure_hop_distances(
    part: Part3D, poses: list[TrackPose], *, track: BowlTrack = TRACK, drive: Drive = TRAP_DRIVE
) -> dict[int, dict]:
    """Section 4's d_j, d_s per pose, measured in MuJoCo (:func:`measure_pose_motion`) under ``drive``.

    Per pose id: the raw measurement plus ``jump_eff_m`` and ``slide_eff_m``, the distances fed to
    :func:`feedsim.bowl.hopping.check_solution`.  At the trap drive (2.5 g, 20 Hz, psi 20 degrees) every
    pose moves in forward-backward slides (a few micro-hops under 0.1 mm high): per cycle it slides
    forward ~3.8 mm while the track accelerates backward and down (normal load 1 - A sin(psi) = 0.15 g
    at its lowest) and back ~1.9 mm under the high load (up to 1.85 g).  Section 4's worst case is a part
    that leaves its last safe placement and is next loaded d_j further on; the longest stretch one
    low-load phase can carry a part across is its forward excursion per cycle, so
    ``jump_eff_m = forward_m`` (the flights, if any, are inside it) and ``slide_eff_m = 0`` (the
    slide after landing is part of the same excursion).  Conservative as a jump: the part slides back
    into the stretch under load.
    """
    out: dict[int, dict] = {}
    for pose in poses:
        m = measure_pose_motion(part, pose, track=track, drive=drive)
        out[pose.id] = {**m, "jump_eff_m": m["forward_m"], "slide_eff_m": 0.0}
    return out


def trap_run_extent(pose: TrackPose, trap: Trap, width_m: float, margin_m: float = 0.004) -> tuple[float, float]:
    """(start, finish) track x of C_i: at the start no floor feature is over the trap's left edge,
    at the finish every floor feature lies past its right edge."""
    from feedsim.bowl.traps import prepare

    prep = prepare(pose, width_m)
    v = prep.verts - prep.c
    start = trap.x_apex_m - float(np.max(v[:, 0] + v[:, 1] / np.tan(trap.alpha))) - margin_m
    finish = trap.x_apex_m - float(np.min(v[:, 0] + v[:, 1] / np.tan(trap.beta))) + margin_m
    return start, finish


@dataclass(frozen=True)
class Crossing:
    """One seeded trap crossing, set up (see :func:`trap_scene`).

    Attributes:
        root: the MJCF scene (part named ``part`` in its start pose).
        drive: the track drive.
        trap: the trap.
        x_start_m, x_finish_m: C_i's track x at the start and where it counts as across.
        phase_s: the drive's start time (the seed's phase).
        x_clear_m: where C must be for a part in any pose to be clear of the trap: the trap's most
            downstream point plus the part's largest distance from C, plus 4 mm (a part that crossed
            x_finish_m with another face down is only counted ``reoriented`` there: turned over, its
            new footprint can still lie over the gap).
    """

    root: mjcf.RootElement
    drive: Drive
    trap: Trap
    x_start_m: float
    x_finish_m: float
    phase_s: float
    x_clear_m: float = float("nan")


def trap_scene(
    part: Part3D,
    pose: TrackPose,
    trap: Trap,
    *,
    seed: int,
    track: BowlTrack = TRACK,
    drive: Drive = TRAP_DRIVE,
    start_jitter_m: float = 0.004,
    yaw_jitter_rad: float = float(np.deg2rad(1.0)),
) -> Crossing:
    """The straight track with ``trap`` and the part resting in ``pose`` upstream of it.

    The seed draws the start offset (0..``start_jitter_m`` further upstream), a yaw jitter and the
    drive's phase.
    """
    from feedsim.contact.bowl import BOWL_TRACK

    rng = np.random.default_rng(seed)
    start, finish = trap_run_extent(pose, trap, track.width_m)
    x0 = start - rng.uniform(0.0, start_jitter_m)
    yaw = rng.uniform(-yaw_jitter_rad, yaw_jitter_rad)
    phase_t = rng.uniform(0.0, 1.0 / drive.freq_hz)
    w = track.width_m
    length = (
        2
        * max(
            abs(x0),
            abs(finish),
            abs(trap.x_apex_m - w / np.tan(trap.alpha)),
            abs(trap.x_apex_m - w / np.tan(trap.beta)),
        )
        + 0.1
    )
    root = build_straight(
        track=track, drive=drive, slope_rad=track.slope_rad, length_m=length, trap=trap, regime=BOWL_TRACK
    )
    add_posed_part(root, part, pose, "part", track=track, slope_rad=track.slope_rad, x_m=x0, yaw_jitter_rad=yaw)
    x_far = max(trap.x_apex_m, trap.x_apex_m - w / np.tan(trap.beta))  # the right edge's end at y = w
    reach = float(np.max(np.linalg.norm(np.asarray(part.mesh.vertices) - np.asarray(part.com), axis=1)))
    return Crossing(root, drive, trap, float(x0), float(finish), float(phase_t), float(x_far + reach + 0.004))


def _footprint(R: np.ndarray, verts_c: np.ndarray, tol_m: float) -> tuple[np.ndarray, float]:
    """(floor-contact vertices' (x, y) relative to C, (k, 2); C's height) of the part turned by ``R``."""
    w = verts_c @ np.asarray(R).T
    zmin = float(w[:, 2].min())
    return w[w[:, 2] <= zmin + tol_m, :2], -zmin


def classify_pose(
    part: Part3D,
    poses: list[TrackPose],
    R_track_part: np.ndarray,
    *,
    max_yaw_rad: float = float(np.deg2rad(60.0)),
    tol_m: float = 0.001,
) -> int | None:
    """The track pose a part resting with orientation ``R_track_part`` ((3, 3), part frame -> track frame) is in.

    Matched by its footprint: the vertices within ``tol_m`` of its lowest point, relative to C, and C's
    height, against each pose's, turned about the vertical by at most ``max_yaw_rad`` (the part keeps its
    rough heading along the track: the chamfered peg lying chamfer first and chamfer last are the same
    footprint turned by pi, poses 1 and 3).  The best pose whose footprint matches to ``tol_m``
    (Hausdorff distance of the vertex sets, metres) and whose C height matches to ``tol_m``; None if none
    does (the part is not resting on a face, or the poses' list lacks it).
    """
    verts = np.asarray(part.mesh.vertices, float) - np.asarray(part.com, float)
    fp, h = _footprint(R_track_part, verts, tol_m)
    yaws = np.linspace(-max_yaw_rad, max_yaw_rad, 2 * int(np.ceil(np.rad2deg(max_yaw_rad))) + 1)
    best: tuple[float, int] | None = None
    for pose in poses:
        fq, hq = _footprint(pose.transform[:3, :3], verts, tol_m)
        if abs(hq - h) > tol_m:
            continue
        for yaw in yaws:
            c, sn = np.cos(yaw), np.sin(yaw)
            rot = fq @ np.array([[c, sn], [-sn, c]])
            d = np.linalg.norm(rot[:, None, :] - fp[None, :, :], axis=2)
            dist = float(max(d.min(axis=0).max(), d.min(axis=1).max()))
            if dist <= tol_m and (best is None or dist < best[0]):
                best = (dist, int(pose.id))
    return None if best is None else best[1]


def run_crossing(plant: BowlPlant, crossing: Crossing, *, max_time_s: float = 12.0) -> dict:
    """Drive ``plant`` (built from ``crossing.root``) until the part passes, falls or time runs out.

    Fates: ``passed`` (C_i past ``x_finish_m``, on the track, floor face still down), ``reoriented``
    (another face down and clear of the whole trap, ``x_clear_m``: not rejected although the trap
    unsettled it), ``rejected`` (fell through the trap, C_i 10 mm below the floor), ``stuck`` (none of
    these within ``max_time_s``).  A part past ``x_finish_m`` with another face down is followed on:
    turned over, its footprint can still lie over the gap (the chamfered peg standing on its chamfer
    tips forwards past ``x_finish_m`` and falls through 0.5 s later; ``docs/bowl.md``).

    Returns:
        ``{"fate", "time_s" (drive time), "x_m" (C_i's track x at the fate), "tilt_rad" (turn of
        the floor normal from the start pose), "R_track_part" ((3, 3) the part's final orientation, part
        frame -> track frame: :func:`classify_pose` names the pose a reoriented part rides on in),
        "wall_s", "steps"}``.
    """
    import time

    plant.data.time = crossing.phase_s
    plant.start_drive()
    _, q_start = plant.part_in_track("part")
    qi = q_start.copy()
    qi[1:] *= -1
    dt = plant.model.opt.timestep
    chunk = int(round(0.25 / dt))
    t0 = time.perf_counter()
    steps = 0
    fate, x_fate, tilt = "stuck", float("nan"), 0.0
    while steps * dt < max_time_s:
        plant.rollout(plant.controls(chunk))
        steps += chunk
        p, q = plant.part_in_track("part")
        dq = np.zeros(4)
        mujoco.mju_mulQuat(dq, q, qi)
        Rq = np.zeros(9)
        mujoco.mju_quat2Mat(Rq, dq)
        tilt = float(np.arccos(np.clip(Rq.reshape(3, 3)[2, 2], -1.0, 1.0)))  # the floor normal's turn
        x_fate = float(p[0])
        if p[2] < -0.01:
            fate = "rejected"
            break
        if p[0] > crossing.x_finish_m and tilt < 0.2:
            fate = "passed"
            break
        if tilt >= 0.2 and p[0] > (crossing.x_clear_m if np.isfinite(crossing.x_clear_m) else crossing.x_finish_m):
            fate = "reoriented"
            break
    Rq = np.zeros(9)
    mujoco.mju_quat2Mat(Rq, plant.part_in_track("part")[1])
    return {
        "fate": fate,
        "time_s": steps * dt,
        "x_m": x_fate,
        "tilt_rad": tilt,
        "R_track_part": Rq.reshape(3, 3),
        "wall_s": time.perf_counter() - t0,
        "steps": steps,
        "x_start_m": crossing.x_start_m,
        "x_finish_m": crossing.x_finish_m,
    }


def cross_trap(
    part: Part3D,
    pose: TrackPose,
    trap: Trap,
    *,
    seed: int,
    track: BowlTrack = TRACK,
    drive: Drive = TRAP_DRIVE,
    max_time_s: float = 12.0,
) -> dict:
    """One unrecorded seeded crossing (:func:`trap_scene` then :func:`run_crossing`)."""
    crossing = trap_scene(part, pose, trap, seed=seed, track=track, drive=drive)
    plant = BowlPlant.from_root(crossing.root, drive=drive)
    return run_crossing(plant, crossing, max_time_s=max_time_s)


# --- the helical bowl ------------------------------------------------------------------------------------
BOTTOM_CONE_RAD = float(np.deg2rad(6.0))  # the bowl bottom's cone (raised centre): parts drift out to the wall
# The middle of the bottom barely vibrates sideways (the twist's tangential acceleration falls as r / R) and a
# vertical vibration scales weight and friction alike, so on the 6-degree cone parts near the axis never move
# (measured: 3 of 20 l-blocks circled the axis for 40 s).  A steeper centre cone, beyond the friction angle
# atan(mu) = 21.8 degrees, sheds them by gravity alone.
CENTRE_CONE_RAD = float(np.deg2rad(30.0))
CENTRE_CONE_RADIUS_M = 0.05


def helix_drive_amplitudes(track: BowlTrack, drive: Drive) -> tuple[float, float]:
    """(angular accel amplitude rad/s^2, vertical accel amplitude m/s^2) that vibrate the wall-side track
    along a line at ``drive.angle_rad`` above its surface (the helix angle added) with ``drive.accel_g``."""
    phi = drive.angle_rad + track.slope_rad
    a = drive.accel_g * G
    return a * np.cos(phi) / track.radius_m, a * np.sin(phi)


def build_bowl(*, track: BowlTrack = TRACK, trap=None, regime=None) -> mjcf.RootElement:
    """The helical bowl scene (no parts): ramp and wall collision pieces, the visual ramp (trap cut)."""
    from feedsim.bowl import helix

    root = mjcf.from_path(str(MODELS_DIR / "bowl" / "scene.xml"))
    body = root.find("body", "bowl")
    for g in ("bottom_collision", "bottom_visual"):
        root.find("geom", g).size = [track.radius_m, 0.005]
    col = root.find("default", "collision")
    vis = root.find("default", "visual")
    # a shallow cone in the middle (raised centre, BOTTOM_CONE_RAD) sends parts out to the track's foot
    rc = track.radius_m - 1e-4  # out to the wall: in the exit gap parts slide to the ramp's foot
    ang = np.linspace(0, 2 * np.pi, 97)[:-1]
    ring = np.c_[rc * np.cos(ang), rc * np.sin(ang)]
    cone = np.vstack(
        [
            np.c_[ring, np.zeros(len(ring))],
            np.c_[ring, np.full(len(ring), -0.004)],
            [[0.0, 0.0, rc * np.tan(BOTTOM_CONE_RAD)]],
        ]
    )
    # the centre cone: its rim 1 mm under the outer cone's surface (no ledge), its apex CENTRE_CONE_RAD above
    ri = CENTRE_CONE_RADIUS_M
    z_rim = (rc - ri) * np.tan(BOTTOM_CONE_RAD) - 0.001
    centre = np.vstack(
        [np.c_[ri * ring / rc, np.full(len(ring), z_rim)], [[0.0, 0.0, z_rim + ri * np.tan(CENTRE_CONE_RAD)]]]
    )
    for kind, cls in (("collision", col), ("visual", vis)):
        m = root.asset.add("mesh", name=f"cone_{kind}", vertex=cone.ravel())
        body.add("geom", name=f"cone_{kind}", type="mesh", mesh=m, dclass=cls)
        m = root.asset.add("mesh", name=f"centre_cone_{kind}", vertex=centre.ravel())
        body.add("geom", name=f"centre_cone_{kind}", type="mesh", mesh=m, dclass=cls)
    for kind, pieces in (("ramp", helix.ramp_pieces(track, trap)), ("wall", helix.wall_pieces(track, trap))):
        for i, v in enumerate(pieces):
            name = f"{kind}{i}_collision"
            mesh = root.asset.add("mesh", name=name, vertex=np.asarray(v, float).ravel())
            body.add("geom", name=name, type="mesh", mesh=mesh, dclass=col)
    ramp = helix.ramp_visual(track, trap)
    mesh = root.asset.add("mesh", name="ramp_visual", vertex=ramp.vertices.ravel(), face=ramp.faces.ravel())
    body.add("geom", name="ramp_visual", type="mesh", mesh=mesh, dclass=vis)
    for i, v in enumerate(helix.wall_pieces(track, trap, seg_rad=np.deg2rad(12.0))):
        m = root.asset.add("mesh", name=f"wall{i}_visual", vertex=np.asarray(v, float).ravel())
        body.add("geom", name=f"wall{i}_visual", type="mesh", mesh=m, dclass=vis, rgba=[0.62, 0.64, 0.68, 0.35])
    if regime is not None:
        regime.apply(root)
    root.default.find("default", "bowl").geom.friction = [track.mu, 0.005, 0.0001]
    root.default.find("default", "part").geom.friction = [track.mu, 0.005, 0.0001]
    return root


class HelixBowlPlant(Plant):
    """Named access to the helical bowl (twist hinge and lift slide driven in phase).

    Args:
        sim: the simulation.
        drive: the vibration of the wall-side track (amplitude along a line ``angle_rad`` above it).
        track: the bowl's geometry (for the helix angle and radius).
    """

    def __init__(self, sim, drive: Drive, track: BowlTrack = TRACK) -> None:
        super().__init__(sim)
        self.drive = drive
        self.track = track
        self.ang_amp, self.z_amp = helix_drive_amplitudes(track, drive)
        bid = self.model.body("bowl").id
        self.mass_kg = float(self.model.body_subtreemass[bid])
        self.izz = float(self.model.body_inertia[bid][2])
        self._ids = (self.model.actuator("twist_drive").id, self.model.actuator("lift_drive").id)

    def start_drive(self) -> None:
        """Bowl at the phase-0 state of the sinusoids (displacement 0, velocity -amplitude / omega)."""
        w = self.drive.omega
        t = self.data.time
        for j, amp in (("twist", self.ang_amp), ("lift", self.z_amp)):
            jid = self.model.joint(j).id
            self.data.qpos[self.model.jnt_qposadr[jid]] = -(amp / w**2) * np.sin(w * t)
            self.data.qvel[self.model.jnt_dofadr[jid]] = -(amp / w) * np.cos(w * t)
        mujoco.mj_forward(self.model, self.data)

    def controls(self, nstep: int) -> np.ndarray:
        """``(nstep, nu)`` torque and force realising the helical vibration over the next steps."""
        dt = self.model.opt.timestep
        tm = self.data.time + dt * (np.arange(nstep) + 0.5)
        w = self.drive.omega
        s = np.sin(w * tm)
        k_t = float(self.model.jnt_stiffness[self.model.joint("twist").id])
        k_z = float(self.model.jnt_stiffness[self.model.joint("lift").id])
        ctrl = np.zeros((nstep, self.model.nu))
        ctrl[:, self._ids[0]] = self.izz * self.ang_amp * s + k_t * (-(self.ang_amp / w**2) * s)
        ctrl[:, self._ids[1]] = (
            self.mass_kg * self.z_amp * s
            + k_z * (-(self.z_amp / w**2) * s)
            - self.mass_kg * float(self.model.opt.gravity[2])
        )
        return ctrl

    def free_qpos_adr(self, name: str) -> int:
        return int(self.model.jnt_qposadr[self.model.joint(f"{name}_free").id])

    def place(self, name: str, pos: np.ndarray, quat: np.ndarray) -> None:
        """Teleport part ``name`` (free joint) to a world pose at rest (between rollouts)."""
        a = self.free_qpos_adr(name)
        self.data.qpos[a : a + 3] = pos
        self.data.qpos[a + 3 : a + 7] = quat
        v = int(self.model.jnt_dofadr[self.model.joint(f"{name}_free").id])
        self.data.qvel[v : v + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)
