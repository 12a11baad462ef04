"""The UPM scene: load it, add parts, compile it, and read its state by name.

Frames and units: world z up, metres, seconds, radians.  The plate's generalised
coordinates are the joints ``plate_x``, ``plate_y`` (slides, m) and ``plate_yaw`` (hinge about
z through the plate centre, rad), all zero at the ``home`` keyframe.  The plate's centre of
mass lies on the yaw axis, so its mass matrix is the constant ``diag(m, m, I_zz)``.
Coils (actuators ``X1 X2 Y1 Y2``) push along their site's x axis, which turns with the plate.

Use :class:`UpmPlant` for named access (``plate_velocity()``, ``part_positions()``) instead
of raw ``qpos``/``qvel`` indices, in the style of dm_control's ``Physics.named``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from feedsim.upm.parts import PLATE_HALF_SIZE_M

PLATE_JOINTS = ("plate_x", "plate_y", "plate_yaw")
COILS = ("X1", "X2", "Y1", "Y2")
ACCELEROMETERS = ("acc1", "acc2")


def load_scene() -> mjcf.RootElement:
    """``models/upm/scene.xml`` as an editable MJCF tree (no contact settings applied)."""
    from feedsim.sim.scene import load_scene as _load

    return _load("upm")


def apply_contact(root: mjcf.RootElement) -> bool:
    """Apply :func:`feedsim.upm.contact.apply_contact_settings` to ``root`` if that module exists.

    Returns True when the settings were applied.  Call it after adding the parts.
    """
    try:
        from feedsim.upm import contact
    except ImportError:
        return False
    contact.apply_contact_settings(root)
    return True


def compile_root(root: mjcf.RootElement) -> mujoco.MjModel:
    """Compile an MJCF tree with its assets into an ``MjModel``."""
    from feedsim.sim.scene import compile_scene

    return compile_scene(root).model


@dataclass(frozen=True)
class PlateParams:
    """Nominal rigid-body and actuator parameters of the plate, read from a compiled model.

    Attributes:
      mass_kg: moving mass (panel plus coil armatures), kg.
      inertia_zz: moment of inertia about the yaw axis, kg m^2.
      stiffness: ``(3,)`` flexure stiffness of (x, y, yaw): N/m, N/m, N m/rad.
      damping: ``(3,)`` flexure damping of (x, y, yaw): N s/m, N s/m, N m s/rad.
      coil_pos_m: ``(4, 2)`` coil attachment points in the plate frame, m.
      coil_dir: ``(4, 2)`` unit push directions in the plate frame.
      coil_limit_n: ``(4,)`` command limit of each coil, N.
      coil_tau_s: ``(4,)`` coil current time constant (L/R) in the model, s.
      coil_gain: ``(4,)`` coil force per unit command in the model.
      timestep_s: the model's integration step, s.
    """

    mass_kg: float
    inertia_zz: float
    stiffness: np.ndarray
    damping: np.ndarray
    coil_pos_m: np.ndarray
    coil_dir: np.ndarray
    coil_limit_n: np.ndarray
    coil_tau_s: np.ndarray
    coil_gain: np.ndarray
    timestep_s: float

    @property
    def mass_matrix(self) -> np.ndarray:
        """``diag(m, m, I_zz)``, (3, 3)."""
        return np.diag([self.mass_kg, self.mass_kg, self.inertia_zz])

    @property
    def allocation(self) -> np.ndarray:
        """``(3, 4)`` map from coil forces (N) to the plate-frame wrench (Fx, Fy, tau_z)."""
        p, d = self.coil_pos_m, self.coil_dir
        torque = p[:, 0] * d[:, 1] - p[:, 1] * d[:, 0]
        return np.vstack([d[:, 0], d[:, 1], torque])


def plate_params(model: mujoco.MjModel) -> PlateParams:
    """Read :class:`PlateParams` from a compiled UPM model (parts add no plate mass)."""
    body = model.body("plate")
    dofs = [model.joint(j).dofadr[0] for j in PLATE_JOINTS]
    pos, direction, limit, tau, gain = [], [], [], [], []
    for name in COILS:
        act = model.actuator(name)
        site = model.site(act.trnid[0])
        pos.append(site.pos[:2].copy())
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, site.quat)
        direction.append(rot.reshape(3, 3)[:2, 0].copy())  # site x axis, in the plate frame
        limit.append(float(act.ctrlrange[1]))
        tau.append(float(act.dynprm[0]))
        gain.append(float(act.gainprm[0]))
    return PlateParams(
        mass_kg=float(body.mass[0]),
        inertia_zz=float(body.inertia[2]),
        stiffness=np.array([model.jnt_stiffness[model.joint(j).id] for j in PLATE_JOINTS]),
        damping=np.array([model.dof_damping[i] for i in dofs]),
        coil_pos_m=np.array(pos),
        coil_dir=np.array(direction),
        coil_limit_n=np.array(limit),
        coil_tau_s=np.array(tau),
        coil_gain=np.array(gain),
        timestep_s=float(model.opt.timestep),
    )


class UpmPlant:
    """Named access to a compiled UPM model and its data.

    Args:
      model, data: the compiled scene and its state.
      part_names: bodies treated as parts; default every body with a free joint.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, part_names: list[str] | None = None):
        self.model = model
        self.data = data
        if part_names is None:
            part_names = [
                model.body(model.jnt_bodyid[j]).name
                for j in range(model.njnt)
                if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
            ]
        self.part_names = list(part_names)
        self._qadr = np.array([model.joint(j).qposadr[0] for j in PLATE_JOINTS])
        self._vadr = np.array([model.joint(j).dofadr[0] for j in PLATE_JOINTS])
        self._act = np.array([model.actuator(c).id for c in COILS])
        self._part_bodies = np.array([model.body(n).id for n in self.part_names], dtype=int)
        self._part_free_q = np.array(
            [model.jnt_qposadr[model.body_jntadr[b]] for b in self._part_bodies], dtype=int
        )
        self._part_free_v = np.array(
            [model.jnt_dofadr[model.body_jntadr[b]] for b in self._part_bodies], dtype=int
        )
        self._acc_adr = [model.sensor(a).adr[0] for a in ACCELEROMETERS]
        self.params = plate_params(model)

    @classmethod
    def from_root(cls, root: mjcf.RootElement, part_names: list[str] | None = None) -> UpmPlant:
        """Compile ``root`` and reset to the ``home`` keyframe."""
        model = compile_root(root)
        data = mujoco.MjData(model)
        plant = cls(model, data, part_names)
        plant.reset()
        return plant

    # --- state -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Plate to ``home`` (zero pose, at rest, coils off); parts keep their initial poses."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def plate_pose(self) -> np.ndarray:
        """``(3,)`` plate (x m, y m, yaw rad) relative to home."""
        return self.data.qpos[self._qadr].copy()

    def plate_velocity(self) -> np.ndarray:
        """``(3,)`` plate (vx m/s, vy m/s, omega_z rad/s): velocity of the plate centre and spin."""
        return self.data.qvel[self._vadr].copy()

    def plate_acceleration(self) -> np.ndarray:
        """``(3,)`` plate generalised acceleration from the last step (m/s^2, m/s^2, rad/s^2)."""
        return self.data.qacc[self._vadr].copy()

    def coil_commands(self) -> np.ndarray:
        """``(4,)`` current coil commands (X1, X2, Y1, Y2), N."""
        return self.data.ctrl[self._act].copy()

    def set_coil_commands(self, u_n: np.ndarray) -> None:
        """Set the ``(4,)`` coil commands (N); MuJoCo clamps them to the ctrlrange."""
        self.data.ctrl[self._act] = u_n

    def coil_forces(self) -> np.ndarray:
        """``(4,)`` forces the coils apply now (after their current lag), N."""
        return self.data.actuator_force[self._act].copy()

    def accelerometers_xy(self) -> np.ndarray:
        """``(2, 2)`` x, y readings of acc1 and acc2 in their (plate-fixed) frames, m/s^2."""
        s = self.data.sensordata
        return np.array([s[a : a + 2] for a in self._acc_adr])

    def accelerometer_sites_xy(self) -> np.ndarray:
        """``(2, 2)`` accelerometer positions in the plate frame, m."""
        return np.array([self.model.site(a).pos[:2] for a in ACCELEROMETERS])

    def part_positions(self) -> np.ndarray:
        """``(N, 3)`` world positions of the parts' body frames, m (order of ``part_names``)."""
        return self.data.xpos[self._part_bodies].copy()

    def part_xy(self) -> np.ndarray:
        """``(N, 2)`` world xy of the parts, m."""
        return self.data.xpos[self._part_bodies, :2].copy()

    def part_velocities(self) -> np.ndarray:
        """``(N, 3)`` world linear velocities of the parts, m/s."""
        return self.data.qvel[self._part_free_v[:, None] + np.arange(3)].copy()

    def parts_on_plate(self, margin_m: float = 0.0) -> np.ndarray:
        """``(N,)`` bool: part centre above the plate's top surface footprint and not below it."""
        xy = self.part_xy() - self.plate_pose()[:2]
        z = self.part_positions()[:, 2]
        inside = np.all(np.abs(xy) <= PLATE_HALF_SIZE_M - margin_m, axis=1)
        from feedsim.upm.parts import PLATE_TOP_Z_M

        return inside & (z > PLATE_TOP_Z_M - 0.005)

    # --- full state for rollouts --------------------------------------------------------------
    def state(self) -> np.ndarray:
        """Full physics state (``mjSTATE_FULLPHYSICS``) of the current data."""
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        out = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, out, spec)
        return out

    def set_state(self, state: np.ndarray) -> None:
        """Restore a state from :meth:`state` and recompute derived quantities."""
        mujoco.mj_setState(self.model, self.data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_forward(self.model, self.data)
