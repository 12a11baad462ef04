"""drop-test: a rigid part dropped from a random orientation comes to rest in a predicted stable pose.

Prediction (trimesh, no MuJoCo): the stable poses of the part on a plane, i.e.
the convex-hull facets onto which the centre of mass projects inside, and the
centre-of-mass height for each.  Simulation: MuJoCo drops the part from a
seeded random orientation onto the testbed plate and steps until it is at rest.
Checks: the rest pose is one of the predicted stable poses (its down direction
matches a stable facet normal), and the centre of mass rests at that facet's height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.errors import InputError
from feedsim.parts3d import load_part3d
from feedsim.parts3d.library import check_part_spec
from feedsim.parts3d.part import Part3D
from feedsim.parts3d.stable import match_rest_pose, stable_poses
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult
from feedsim.sim.scene import CompiledScene, add_part, compile_scene, load_scene

# A part at rest on a facet tilts only by contact penetration differences across
# the facet (< 0.1 mm over >= 10 mm): well under 0.02 rad.
ANGLE_TOLERANCE_RAD = 0.02
# Rest penetration of the contact (solref 4 ms, solimp 0.95-0.99) measures < 5 um for the
# built-ins; 0.1 mm leaves margin yet separates the closest facet heights (0.4 mm, tetrahedron).
HEIGHT_TOLERANCE_M = 1e-4


def _com(text: str) -> np.ndarray | None:
    if not text:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"expected x,y,z in metres, got {text!r}") from None
    if len(values) != 3 or not np.all(np.isfinite(values)):
        raise InputError(f"expected three finite numbers x,y,z, got {text!r}")
    return np.array(values)


def _check_com(text: str) -> str:
    _com(text)
    return text


def random_quaternion_wxyz(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation (normalised 4-D Gaussian), MuJoCo order."""
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def predicted_rest_pose(match, com: np.ndarray, R: np.ndarray, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The predicted rest pose (origin (3,) m, quat wxyz) of the part frame, for the viewer's ghost.

    The matched stable facet exactly down (the simulated orientation turned by the least rotation
    that takes the facet normal to world -z) with the centre of mass at the facet's predicted
    height above the plate top (z = 0).  The stable-pose model does not predict x, y or yaw: those
    are the simulated rest pose's.
    """
    import mujoco

    a = R @ match.normal  # the facet normal in the world, at the simulated rest
    axis = np.cross(a, [0.0, 0.0, -1.0])
    tilt = np.array([1.0, 0.0, 0.0, 0.0])
    if np.linalg.norm(axis) > 1e-12:
        angle = float(np.arccos(np.clip(-a[2], -1.0, 1.0)))
        mujoco.mju_axisAngle2Quat(tilt, axis / np.linalg.norm(axis), angle)
    q_sim, q = np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(q_sim, R.reshape(-1))
    mujoco.mju_mulQuat(q, tilt, q_sim)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, q)
    com_world = R @ com + pos
    com_pred = np.array([com_world[0], com_world[1], match.height_m])
    return com_pred - rot.reshape(3, 3) @ com, q


@dataclass(frozen=True)
class DropSetup:
    """What every drop of one part shares (built once per sweep worker, read-only).

    Attributes:
        part: the rigid part.
        poses: its predicted stable poses (trimesh).
        scene: the testbed with the part compiled in, parked at :data:`PARKED_POS_M`; each
            run sets its own release pose as the model's ``qpos0``.
        qpos0: (nq,) the compiled model's own ``qpos0`` (each run starts from a copy of it).
        qpos_adr: index of the part's free joint in ``qpos`` (position (3,), quaternion wxyz (4,)).
        body_id: the part body's index (rows of ``cvel``, ``xpos``...).
        radius_m: largest distance of a mesh vertex from the centre of mass, m.
    """

    part: Part3D
    poses: list
    scene: CompiledScene
    qpos0: np.ndarray
    qpos_adr: int
    body_id: int
    radius_m: float


# Where the compiled model holds the part before a run sets its release pose (world frame, m).
PARKED_POS_M = (0.0, 0.0, 1.0)


def setup(p: Params) -> DropSetup:
    """Load the part, predict its stable poses and compile the testbed with it (no randomness)."""
    part = load_part3d(p.part, com=_com(p.com))
    poses = stable_poses(part)
    root = load_scene("testbed")
    root.option.timestep = p.timestep_s
    for geom in ("plate_collision",):
        root.find("geom", geom).friction = [p.friction, 0.005, 0.0001]
    root.find("default", "part").geom.friction = [p.friction, 0.005, 0.0001]
    add_part(root, part, name="part", pos=PARKED_POS_M)
    scene = compile_scene(root)
    adr = int(scene.model.jnt_qposadr[scene.model.joint("part_free").id])
    radius = float(np.max(np.linalg.norm(part.mesh.vertices - part.com, axis=1)))
    qpos0 = scene.model.qpos0.copy()
    qpos0.flags.writeable = False
    body_id = int(scene.model.body("part").id)
    return DropSetup(part=part, poses=poses, scene=scene, qpos0=qpos0, qpos_adr=adr, body_id=body_id, radius_m=radius)


def run(ctx: RunContext) -> ScenarioResult:
    import mujoco

    p = ctx.params
    prep: DropSetup = ctx.prepared
    part, poses = prep.part, prep.poses

    quat = random_quaternion_wxyz(ctx.rng)
    # Part frame origin placed so the centre of mass starts drop_height_m above the
    # highest point any orientation could reach down to: the lowest point clears the plate.
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    com_world = np.array([0.0, 0.0, p.drop_height_m + prep.radius_m])
    origin = com_world - rot.reshape(3, 3) @ part.com
    qpos0 = prep.qpos0.copy()
    qpos0[prep.qpos_adr : prep.qpos_adr + 3] = origin
    qpos0[prep.qpos_adr + 3 : prep.qpos_adr + 7] = quat
    sim = ctx.simulate(prep.scene, qpos0=qpos0)
    recording = sim.recorder is not None  # events and per-frame metrics only go to a recording
    if recording:
        sim.event("released", f"{part.name} released", quat_wxyz=quat.tolist(), com_height_m=float(com_world[2]))

    cvel = sim.data.cvel[prep.body_id]  # view, updated in place: (angular (3,), linear (3,))
    window = max(1, int(round(p.settle_window_s * ctx.tf_rate_hz)))
    max_v, max_w = p.settle_speed_m_s, p.settle_angular_speed_rad_s
    calm = 0

    def at_rest(s) -> bool:
        # Called at every recorded frame: plain floats, no numpy call per component.
        nonlocal calm
        wx, wy, wz, vx, vy, vz = cvel.tolist()
        v = math.sqrt(vx * vx + vy * vy + vz * vz)
        w = math.sqrt(wx * wx + wy * wy + wz * wz)
        if recording:
            s.metrics(part_speed_m_s=v, part_angular_speed_rad_s=w)
        calm = calm + 1 if (v < max_v and w < max_w) else 0
        return calm >= window

    settled = sim.run(p.max_time_s, until=at_rest)
    pos, q = sim.body_pose("part")
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q)
    R = R.reshape(3, 3)
    down_in_part = R.T @ np.array([0.0, 0.0, -1.0])
    com_height = float((R @ part.com + pos)[2])  # plate top is z = 0
    idx, angle = match_rest_pose(poses, down_in_part)
    match = poses[idx]
    if recording:  # the ghost is for the viewer: skip its maths when nothing is recorded
        ctx.predict_pose("part", sim.time_s, *predicted_rest_pose(match, part.com, R, pos), label="rest_pose")
        sim.event(
            "settled" if settled else "not_settled",
            f"rest pose {idx} (angle {angle:.4f} rad to its facet normal)",
            pose_index=idx,
            probability=match.probability,
        )

    off_plate = abs(pos[0]) > 0.25 or abs(pos[1]) > 0.25 or com_height < -0.05
    checks = [
        Check("settled", True, bool(settled), f"speed < {p.settle_speed_m_s} m/s for {p.settle_window_s} s", settled),
        Check("on_plate", True, not off_plate, "|x|, |y| <= 0.25 m", not off_plate),
        Check.close("rest_pose_angle_rad", 0.0, angle, ANGLE_TOLERANCE_RAD),
        Check.close("rest_com_height_m", match.height_m, com_height, HEIGHT_TOLERANCE_M),
    ]
    notes = []
    if not settled:
        notes.append(f"the part was still moving after {p.max_time_s} s; raise max_time_s")
    return ScenarioResult(
        metrics={
            "settle_time_s": sim.time_s,
            "rest_pose_index": idx,
            "rest_pose_probability": match.probability,
            "rest_pose_angle_rad": angle,
            "com_height_error_m": com_height - match.height_m,
            "stable_pose_count": len(poses),
            "part_mass_kg": part.mass_kg,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="drop-test",
    device="testbed",
    description="a part dropped from a random orientation comes to rest in a predicted stable pose",
    params=(
        Param("part", str, "box", help="built-in 3-D part name or a mesh file (.stl/.obj/.ply)", check=check_part_spec),
        Param(
            "com",
            str,
            "",
            unit="m",
            help="centre of mass x,y,z in the part frame (default: uniform density)",
            check=_check_com,
        ),
        Param(
            "drop_height_m",
            float,
            0.03,
            unit="m",
            help="clearance of the part's lowest possible point at release",
            minimum=0.0,
            maximum=1.0,
        ),
        Param("friction", float, 0.5, help="sliding friction coefficient part-plate", minimum=0.0, maximum=5.0),
        Param("timestep_s", float, 0.001, unit="s", help="MuJoCo timestep", minimum=1e-6, maximum=0.01),
        Param("max_time_s", float, 5.0, unit="s", help="give up settling after this long", minimum=0.0, maximum=600.0),
        Param(
            "settle_speed_m_s", float, 2e-3, unit="m/s", help="at rest below this COM speed", minimum=0.0, maximum=1.0
        ),
        Param(
            "settle_angular_speed_rad_s",
            float,
            0.05,
            unit="rad/s",
            help="at rest below this spin",
            minimum=0.0,
            maximum=10.0,
        ),
        Param(
            "settle_window_s", float, 0.2, unit="s", help="speeds must stay low this long", minimum=0.0, maximum=10.0
        ),
    ),
    run=run,
    setup=setup,
    setup_params=("part", "com", "friction", "timestep_s"),
    body_speeds=False,  # logs part_speed_m_s and part_angular_speed_rad_s itself, every frame
)
