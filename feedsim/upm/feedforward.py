"""Feed-forward coil commands for a plate trajectory (pure numpy, no MuJoCo).

Rigid-body dynamics of the plate on its flexures, all known from the model:
``w = M qddot_ref + D qdot_ref + K q_ref`` (world frame), turned into the plate frame, split over
the four coils with the minimum-norm allocation, then pre-distorted for each coil's gain and
current lag (:class:`CoilCalibration`) by inverting MuJoCo's exact first-order filter step.
:class:`PdGains` is the feedback of the stepped closed-loop mode
(:func:`feedsim.upm.plant.run_closed_loop`).

Shapes: ``T`` time samples; wrenches ``(T, 3)`` (Fx N, Fy N, tau_z N m); coil arrays ``(T, 4)``
in the order X1, X2, Y1, Y2 (N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.upm.plate import PlateParams
from feedsim.upm.trajectory import PlateTrajectory


@dataclass(frozen=True)
class CoilCalibration:
    """Per-coil force gain and current time constant, as believed by the controller.

    Attributes:
      gain: ``(4,)`` force per unit command (1 = nominal).
      tau_s: ``(4,)`` first-order current lag, s.
    """

    gain: np.ndarray
    tau_s: np.ndarray

    @staticmethod
    def nominal(params: PlateParams) -> CoilCalibration:
        """Datasheet values: unit gain and the model file's nominal time constant."""
        nominal_tau = float(np.median(params.coil_tau_s))
        return CoilCalibration(np.ones(4), np.full(4, nominal_tau))


def feedforward_wrench(traj: PlateTrajectory, params: PlateParams) -> np.ndarray:
    """Plate-frame wrench ``(T, 3)`` (Fx N, Fy N, tau_z N m) that produces ``traj``.

    ``w_world = M qdd + D qd + K q``; the force part is rotated into the plate frame by the
    reference yaw (the coils turn with the plate), the torque is frame-independent.  The
    acceleration of step ``n`` is the discrete ``(qd[n+1] - qd[n]) / h`` that MuJoCo's
    semi-implicit step integrates (the sampled ``qdd[n]`` would lag the motion by half a step,
    a 2 % velocity error at 2f = 70 Hz); the last sample uses ``qdd``.
    """
    qdd = traj.qdd.copy()
    if len(traj) > 1:
        h = traj.t_s[1] - traj.t_s[0]
        qdd[:-1] = np.diff(traj.qd, axis=0) / h
    w = qdd * np.diag(params.mass_matrix) + traj.qd * params.damping + traj.q * params.stiffness
    c, s = np.cos(traj.q[:, 2]), np.sin(traj.q[:, 2])
    fx = c * w[:, 0] + s * w[:, 1]
    fy = -s * w[:, 0] + c * w[:, 1]
    return np.column_stack([fx, fy, w[:, 2]])


def allocate(wrench_plate: np.ndarray, params: PlateParams) -> np.ndarray:
    """Minimum-norm coil forces ``(T, 4)`` (N) that produce the plate-frame wrench ``(T, 3)``."""
    return np.asarray(wrench_plate) @ np.linalg.pinv(params.allocation).T


def coil_commands(
    forces_n: np.ndarray, calib: CoilCalibration, timestep_s: float, *, act0: np.ndarray | None = None
) -> np.ndarray:
    """Commands ``(T-1, 4)`` so the coils deliver ``forces_n[1:]`` at steps ``1 .. T-1``.

    Inverts MuJoCo's ``filterexact`` step ``a' = a + (u - a)(1 - exp(-h / tau))`` and the force
    ``F = gain a`` at each step.  The force at step 0 is the current coil state ``act0``
    (default: the requested ``forces_n[0]``), which a real coil cannot change instantly.
    """
    a = np.asarray(forces_n, float) / calib.gain
    a = a.copy()
    if act0 is not None:
        a[0] = act0
    k = 1.0 - np.exp(-timestep_s / calib.tau_s)
    return a[:-1] + (a[1:] - a[:-1]) / k


@dataclass
class FeedforwardPlan:
    """A precomputed open-loop pulse.

    Attributes:
      traj: the reference (``T`` samples).
      forces_n: ``(T, 4)`` coil forces the plate model needs.
      ctrl: ``(T-1, 4)`` coil commands for the ``T-1`` steps, clipped to the coil limits.
      saturation: largest ``|command| / limit`` before clipping (> 1 means clipped).
    """

    traj: PlateTrajectory
    forces_n: np.ndarray
    ctrl: np.ndarray
    saturation: float


def plan_feedforward(
    traj: PlateTrajectory,
    params: PlateParams,
    calib: CoilCalibration,
    *,
    act0: np.ndarray | None = None,
) -> FeedforwardPlan:
    """Feed-forward coil commands for ``traj`` (see the module docstring)."""
    forces = allocate(feedforward_wrench(traj, params), params)
    u = coil_commands(forces, calib, params.timestep_s, act0=act0)
    sat = float(np.max(np.abs(u) / params.coil_limit_n)) if len(u) else 0.0
    return FeedforwardPlan(traj, forces, np.clip(u, -params.coil_limit_n, params.coil_limit_n), sat)


def max_feasible_scale(traj: PlateTrajectory, params: PlateParams, calib: CoilCalibration) -> float:
    """Largest factor by which a zero-start ``traj`` can be scaled without clipping a coil.

    The plate is linear, so the commands scale with the trajectory (away from the first step).
    """
    u = coil_commands(allocate(feedforward_wrench(traj, params), params), calib, params.timestep_s)
    peak = float(np.max(np.abs(u[1:]) / params.coil_limit_n))
    return math.inf if peak == 0 else 1.0 / peak


@dataclass(frozen=True)
class PdGains:
    """Plate feedback gains on (x, y, yaw): stiffness ``kp`` and damping ``kd`` per axis."""

    kp: np.ndarray
    kd: np.ndarray

    @staticmethod
    def for_bandwidth(params: PlateParams, bandwidth_hz: float = 30.0, zeta: float = 0.7) -> PdGains:
        """Gains placing the closed-loop poles at ``bandwidth_hz`` with damping ratio ``zeta``."""
        wn = 2 * math.pi * bandwidth_hz
        m = np.diag(params.mass_matrix)
        return PdGains(kp=m * wn**2, kd=2 * zeta * m * wn)


def field_velocity_error(measured_qd: np.ndarray, reference_qd: np.ndarray, points_xy: np.ndarray) -> np.ndarray:
    """Velocity error ``(T, N)`` (m/s) of the rigid field at plate points ``points_xy`` ``(N, 2)``.

    The field of a plate velocity ``(vx, vy, w)`` at a point ``P`` (plate centre at the origin) is
    ``(vx, vy) + w P^perp``; the error is the norm of the difference of the two fields.
    """
    dq = np.asarray(measured_qd) - np.asarray(reference_qd)
    p = np.asarray(points_xy, float)
    ex = dq[:, None, 0] - dq[:, None, 2] * p[None, :, 1]
    ey = dq[:, None, 1] + dq[:, None, 2] * p[None, :, 0]
    return np.hypot(ex, ey)
