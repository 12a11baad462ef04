"""The UPM plant: named access to the plate, its coils and accelerometers, and the parts on it.

Frames and units: world z up, metres, seconds, radians.  The plate's generalised coordinates
are the joints ``plate_x``, ``plate_y`` (slides, m) and ``plate_yaw`` (hinge about z through the
plate centre, rad), all zero at the ``home`` keyframe.  Coils (actuators ``X1 X2 Y1 Y2``) push
along their site's x axis, which turns with the plate.  Everything is read by name through
:class:`feedsim.sim.plant.Plant`; open-loop coil commands run through :meth:`UpmPlant.run_coils`
(one :meth:`Plant.rollout`).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from feedsim.sim.plant import Plant
from feedsim.sim.simulation import Simulation
from feedsim.upm.feedforward import CoilCalibration, PdGains, plan_feedforward
from feedsim.upm.plate import (
    ACCELEROMETERS,
    COILS,
    PLATE_HALF_SIZE_M,
    PLATE_JOINTS,
    PLATE_TOP_Z_M,
    PlateParams,
)
from feedsim.upm.trajectory import PlateTrajectory

OFF_PLATE_DROP_M = 0.005  # a part whose centre is this far below the plate top has fallen off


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


class UpmPlant(Plant):
    """Named access to a simulated UPM.

    Args:
      sim: the simulation (``ctx.simulate(root)``, or :meth:`from_root` for an unrecorded one).
      part_names: bodies treated as parts; default every body with a free joint.
    """

    def __init__(self, sim: Simulation, part_names: list[str] | None = None) -> None:
        super().__init__(sim)
        model = self.model
        if part_names is None:
            part_names = [
                model.body(model.jnt_bodyid[j]).name
                for j in range(model.njnt)
                if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
            ]
        self.part_names = list(part_names)
        self._qadr = np.array([model.joint(j).qposadr[0] for j in PLATE_JOINTS])
        self._vadr = np.array([model.joint(j).dofadr[0] for j in PLATE_JOINTS])
        self._coils = self.actuator_ids(COILS)
        self._part_bodies = np.array([model.body(n).id for n in self.part_names], dtype=int)
        self._part_free_q = np.array([model.jnt_qposadr[model.body_jntadr[b]] for b in self._part_bodies], dtype=int)
        self._part_free_v = np.array([model.jnt_dofadr[model.body_jntadr[b]] for b in self._part_bodies], dtype=int)
        self._acc = [self.sensor_slice(a) for a in ACCELEROMETERS]
        self.params = plate_params(model)

    @classmethod
    def from_root(cls, root, **kwargs) -> UpmPlant:
        """Compile ``root`` into an unrecorded simulation and reset to ``home``."""
        plant = super().from_root(root, **kwargs)
        plant.reset()
        return plant

    # --- state -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Plate to ``home`` (zero pose, at rest, coils off); parts keep their initial poses."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def gravity_m_s2(self) -> float:
        """``|g|`` of the model (``opt.gravity``), m/s^2."""
        return float(np.linalg.norm(self.model.opt.gravity))

    def plate_pose(self) -> np.ndarray:
        """``(3,)`` plate (x m, y m, yaw rad) relative to home."""
        return self.data.qpos[self._qadr].copy()

    def plate_velocity(self) -> np.ndarray:
        """``(3,)`` plate (vx m/s, vy m/s, omega_z rad/s): velocity of the plate centre and spin."""
        return self.data.qvel[self._vadr].copy()

    def plate_velocities(self, states: np.ndarray) -> np.ndarray:
        """``(T, 3)`` plate velocities (as :meth:`plate_velocity`) in full-physics ``states`` ``(T, nstate)``."""
        return np.asarray(states)[:, 1 + self.model.nq + self._vadr]

    def plate_acceleration(self) -> np.ndarray:
        """``(3,)`` plate generalised acceleration from the last step (m/s^2, m/s^2, rad/s^2)."""
        return self.data.qacc[self._vadr].copy()

    # --- coils -------------------------------------------------------------------------------
    def coil_commands(self) -> np.ndarray:
        """``(4,)`` current coil commands (X1, X2, Y1, Y2), N."""
        return self.data.ctrl[self._coils].copy()

    def set_coil_commands(self, u_n: np.ndarray) -> None:
        """Set the ``(4,)`` coil commands (N); MuJoCo clamps them to the ctrlrange."""
        self.data.ctrl[self._coils] = u_n

    def coil_forces(self) -> np.ndarray:
        """``(4,)`` forces the coils apply now (after their current lag), N."""
        return self.data.actuator_force[self._coils].copy()

    def coil_states(self) -> np.ndarray:
        """``(4,)`` the coils' filter states (their force per unit gain now), N."""
        return self.data.act[self.model.actuator_actadr[self._coils]].copy()

    def set_true_coils(self, gain: np.ndarray, tau_s: np.ndarray) -> None:
        """Set the *true* ``(4,)`` coil gains and time constants of the simulated hardware.

        Changes the compiled model in place (unit-to-unit variation); a controller learns
        them only by calibration (:func:`feedsim.upm.calibration.calibrate`).
        """
        self.model.actuator_gainprm[self._coils, 0] = gain
        self.model.actuator_dynprm[self._coils, 0] = tau_s

    def coil_controls(self, u4: np.ndarray) -> np.ndarray:
        """``(n, nu)`` full control rows with ``u4`` ``(n, 4)`` in the coil columns (others 0)."""
        u4 = np.asarray(u4, float)
        full = np.zeros((len(u4), self.model.nu))
        full[:, self._coils] = u4
        return full

    def run_coils(self, u4: np.ndarray, *, return_states: bool = False):
        """Run ``(n, 4)`` coil commands inside MuJoCo from the current state (:meth:`Plant.rollout`)."""
        return self.rollout(self.coil_controls(u4), return_states=return_states)

    # --- accelerometers ------------------------------------------------------------------------
    def accelerometers_xy(self, sensordata: np.ndarray | None = None) -> np.ndarray:
        """``(..., 2, 2)`` x, y readings of acc1 and acc2 in their (plate-fixed) frames, m/s^2.

        From the current data, or from rows ``(..., nsensordata)`` of a :meth:`rollout` result.
        """
        s = self.data.sensordata if sensordata is None else np.asarray(sensordata)
        return np.stack([s[..., a.start : a.start + 2] for a in self._acc], axis=-2)

    def accelerometer_sites_xy(self) -> np.ndarray:
        """``(2, 2)`` accelerometer positions in the plate frame, m."""
        return np.array([self.model.site(a).pos[:2] for a in ACCELEROMETERS])

    # --- parts ---------------------------------------------------------------------------------
    def part_positions(self) -> np.ndarray:
        """``(N, 3)`` world positions of the parts' body frames, m (order of ``part_names``)."""
        return self.data.xpos[self._part_bodies].copy()

    def part_xy(self) -> np.ndarray:
        """``(N, 2)`` world xy of the parts, m."""
        return self.data.xpos[self._part_bodies, :2].copy()

    def part_velocities(self) -> np.ndarray:
        """``(N, 3)`` world linear velocities of the parts, m/s."""
        return self.data.qvel[self._part_free_v[:, None] + np.arange(3)].copy()

    def part_heights(self, states: np.ndarray) -> np.ndarray:
        """``(T, N)`` world z of the parts (m) in full-physics ``states`` ``(T, nstate)``."""
        return self.state_qpos(states)[:, self._part_free_q + 2]

    def part_spins(self, states: np.ndarray) -> np.ndarray:
        """``(T, N)`` spin about each part's own z axis (rad/s) in ``states`` ``(T, nstate)``."""
        nq = self.model.nq
        qvel = np.asarray(states)[:, 1 + nq : 1 + nq + self.model.nv]
        return qvel[:, self._part_free_v + 5]  # free joint: angular velocity in the body frame

    def parts_on_plate(self, margin_m: float = 0.0) -> np.ndarray:
        """``(N,)`` bool: part centre above the plate's top surface footprint and not below it."""
        xy = self.part_xy() - self.plate_pose()[:2]
        z = self.part_positions()[:, 2]
        inside = np.all(np.abs(xy) <= PLATE_HALF_SIZE_M - margin_m, axis=1)
        return inside & (z > PLATE_TOP_Z_M - OFF_PLATE_DROP_M)


def run_closed_loop(
    plant: UpmPlant,
    traj: PlateTrajectory,
    calib: CoilCalibration,
    gains: PdGains | None,
) -> np.ndarray:
    """Step the plant along ``traj`` with feed-forward plus PD feedback, one Python call a step.

    Returns the measured plate pose/velocity ``(T, 6)`` at the reference samples (row 0: start).
    Slow path, for checks and closed-loop experiments; open-loop pulses use
    :meth:`feedsim.upm.plant.UpmPlant.run_coils`.
    """
    p = plant.params
    ff = plan_feedforward(traj, p, calib, act0=plant.coil_states())
    pinv = np.linalg.pinv(p.allocation)
    out = np.empty((len(traj), 6))
    out[0] = np.concatenate([plant.plate_pose(), plant.plate_velocity()])
    for n in range(len(traj) - 1):
        u = ff.ctrl[n].copy()
        if gains is not None:
            q, qd = plant.plate_pose(), plant.plate_velocity()
            w = gains.kp * (traj.q[n] - q) + gains.kd * (traj.qd[n] - qd)
            c, s = math.cos(q[2]), math.sin(q[2])
            wb = np.array([c * w[0] + s * w[1], -s * w[0] + c * w[1], w[2]])
            u += (pinv @ wb) / calib.gain
        plant.set_coil_commands(np.clip(u, -p.coil_limit_n, p.coil_limit_n))
        plant.sim.step(1)
        out[n + 1] = np.concatenate([plant.plate_pose(), plant.plate_velocity()])
    return out
