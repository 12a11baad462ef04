"""Coil forces that make the UPM plate follow a commanded rigid motion.

A commanded rigid velocity field ``v(P, t) = u(t) + omega(t) (P - C)^perp`` (eq. 4 of Reznik &
Canny: a translation plus a rotation about a point ``C``) is, for the plate's joints, the
reference trajectory ``q_ref(t) = (x, y, yaw)`` of the plate centre with
``qdot_ref = (u - omega C^perp, omega)`` (small-motion reading, see :mod:`feedsim.upm.jets`).

Feed-forward (rigid-body dynamics of the plate on its flexures, all known from the model):
``w = M qddot_ref + D qdot_ref + K q_ref`` (world frame), turned into the plate frame, split over
the four coils with the minimum-norm allocation, then pre-distorted for each coil's gain and
current lag (``CoilCalibration``) by inverting MuJoCo's exact first-order filter step.
Feedback: a PD law on the plate's measured pose and velocity (stepped, closed-loop mode), and,
for open-loop pulses run inside MuJoCo, a correction blended into the reference from the plate
state measured at the start of each pulse (:func:`blend_initial_error`).

Calibration (§3 of the paper): :func:`calibrate` drives each coil with a battery of sinusoids,
reads the two corner accelerometers, recovers the wrench each coil produced with the plate
model, and fits each coil's gain and time constant.

Shapes: ``T`` time samples; poses ``(T, 3)`` as (x m, y m, yaw rad); coil arrays ``(T, 4)``
in the order X1, X2, Y1, Y2 (N).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from feedsim.upm import jets
from feedsim.upm.plant import UpmPlant
from feedsim.upm.plate import PlateParams


# --------------------------------------------------------------------------------------------
# Reference trajectories
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlateTrajectory:
    """Reference plate motion sampled at the simulation steps.

    Attributes:
      t_s: ``(T,)`` sample times from the start of the motion, s.
      q: ``(T, 3)`` pose (x m, y m, yaw rad) relative to home.
      qd: ``(T, 3)`` velocity (m/s, m/s, rad/s).
      qdd: ``(T, 3)`` acceleration (m/s^2, m/s^2, rad/s^2).
    """

    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    def __len__(self) -> int:
        return len(self.t_s)


def _step_times(duration_s: float, timestep_s: float) -> np.ndarray:
    n = int(round(duration_s / timestep_s))
    return np.arange(n + 1) * timestep_s


def trajectory_from_velocity(
    velocity: Callable[[np.ndarray], np.ndarray],
    duration_s: float,
    timestep_s: float,
    *,
    q0: np.ndarray | None = None,
) -> PlateTrajectory:
    """Integrate a plate-centre velocity ``velocity(t (T,)) -> (T, 3)`` into a trajectory.

    ``q`` is integrated with Simpson's rule on half steps (error ~ h^4 q^(5)), ``qdd`` by a
    central difference of ``velocity`` (error ~ 1e-12 relative for the jets' frequencies).
    """
    t = _step_times(duration_s, timestep_s)
    h = timestep_s
    tt = np.concatenate([t, t[:-1] + h / 2])
    v_all = np.asarray(velocity(tt), float)
    v, v_mid = v_all[: len(t)], v_all[len(t) :]
    inc = (v[:-1] + 4 * v_mid + v[1:]) * (h / 6)
    q = np.zeros((len(t), 3)) if q0 is None else np.tile(np.asarray(q0, float), (len(t), 1))
    q[1:] += np.cumsum(inc, axis=0)
    eps = 1e-6
    qdd = (np.asarray(velocity(t + eps), float) - np.asarray(velocity(t - eps), float)) / (2 * eps)
    return PlateTrajectory(t, q, v, qdd)


def _quintic(
    start: tuple[np.ndarray, np.ndarray, np.ndarray],
    end: tuple[np.ndarray, np.ndarray, np.ndarray],
    duration_s: float,
    t_s: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic per axis matching (q, qd, qdd) ``start`` at 0 and ``end`` at ``duration_s``.

    Returns ``(q, qd, qdd)`` each ``(len(t_s), 3)``.
    """
    T = duration_s
    a = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, T, T**2, T**3, T**4, T**5],
            [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
            [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
        ]
    )
    rhs = np.vstack([*start, *end])  # (6, 3)
    c = np.linalg.solve(a, rhs)
    t = np.asarray(t_s)[:, None]
    powers = np.hstack([t**k for k in range(6)])
    d1 = np.hstack([np.zeros_like(t)] + [k * t ** (k - 1) for k in range(1, 6)])
    d2 = np.hstack([np.zeros_like(t)] * 2 + [k * (k - 1) * t ** (k - 2) for k in range(2, 6)])
    return powers @ c, d1 @ c, d2 @ c


DEFAULT_LEAD_S = 0.005  # lead-in/out ramps: ~7 coil time constants, so the coil currents can follow


def _jet_period_arrays(kw: dict, t_s: np.ndarray, sign: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) ``(T, 3)`` of one jet period from ``t_s = 0``, zero pose at its start.

    ``sign = -1`` flips the rotation of eq. 4 (``omega -> -omega``) and keeps the translation:
    ``v_- = 2 v_trans - v_+`` with ``v_trans`` the jet about the origin without its spin.
    """

    def pose(tt: np.ndarray) -> np.ndarray:
        xy, th = jets.plate_rigid_displacement_jet(tt, **kw)
        if sign > 0:
            return np.column_stack([xy, th])
        xy0, _ = jets.plate_rigid_displacement_jet(tt, **{**kw, "center_xy": (0.0, 0.0)})
        return np.column_stack([2 * xy0 - xy, -th])

    def vel(tt: np.ndarray) -> np.ndarray:
        v, w = jets.plate_rigid_velocity_jet(tt, **kw)
        if sign > 0:
            return np.column_stack([v, w])
        v0, _ = jets.plate_rigid_velocity_jet(tt, **{**kw, "center_xy": (0.0, 0.0)})
        return np.column_stack([2 * v0 - v, -w])

    eps = 1e-6
    q = pose(t_s) - pose(np.zeros(1))
    return q, vel(t_s), (vel(t_s + eps) - vel(t_s - eps)) / (2 * eps)


def jet_trajectory(
    *,
    center_xy: np.ndarray,
    direction_xy: np.ndarray,
    amplitude_m_s: float,
    rho_m: float,
    n_periods: int,
    timestep_s: float,
    freq_hz: float = jets.DEFAULT_FREQ_HZ,
    lead_s: float = DEFAULT_LEAD_S,
    alternate_spin: bool = True,
) -> PlateTrajectory:
    """Plate trajectory of ``n_periods`` closed jet periods (eq. 4), from rest at home to rest.

    Each period is :func:`feedsim.upm.jets.plate_rigid_displacement_jet` shifted so that the
    pose is zero at its start (the motion is closed, so it also ends there).  Eq. 4 starts and
    ends with zero velocity but a non-zero angular acceleration, which a coil with a current
    lag cannot reach in one step: quintic ramps of ``lead_s`` before, between and after the
    periods bring the acceleration from 0 to the jet's and back (they move the plate by
    ~ qdd lead_s^2 / 20, microns).

    ``alternate_spin`` flips the sign of the rotation every other period.  A free part far from
    ``C`` slides under the rotation, and its velocity integrates ``sgn(sin(2 tau / 3))`` from
    rest: a triangle wave of non-zero mean, i.e. a tangential drift of ``mu g pi^2 / w1^2``
    (``w1 = 2 pi (2f/3)``; 1.3 mm per period for mu = 0.3) that the at-rest force map (eq. 2)
    does not show.  Alternating the spin cancels that drift pairwise; the force at ``C`` and the
    at-rest map (mirrored about the feeding line) are unchanged.  See docs/upm.md.
    """
    kw = dict(
        center_xy=center_xy,
        direction_xy=direction_xy,
        amplitude_m_s=amplitude_m_s,
        rho_m=rho_m,
        freq_hz=freq_hz,
    )

    def period(tp: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _jet_period_arrays(kw, tp, -1.0 if (alternate_spin and k % 2 == 1) else 1.0)

    return chain_periods(period, n_periods, jets.jet_period_s(freq_hz), timestep_s, lead_s=lead_s)


def chain_periods(
    period: Callable[[np.ndarray, int], tuple[np.ndarray, np.ndarray, np.ndarray]],
    n_periods: int,
    period_s: float,
    timestep_s: float,
    *,
    lead_s: float = DEFAULT_LEAD_S,
) -> PlateTrajectory:
    """Chain ``n_periods`` closed plate motions, from rest at home to rest, with quintic ramps.

    ``period(t (T,), k) -> (q, qd, qdd)`` ``(T, 3)`` gives period ``k`` on ``t`` from 0 to
    ``period_s``, with zero pose at ``t = 0`` (a closed motion also ends there).  Quintic
    ramps of ``lead_s`` before, between and after the periods join their accelerations, which
    a coil with a current lag cannot jump (see :func:`jet_trajectory`).
    """
    h = timestep_s
    n_per = int(round(period_s / h))
    n_lead = max(int(round(lead_s / h)), 0)
    tp = np.arange(n_per + 1) * h
    z = np.zeros(3)
    qs, qds, qdds = [], [], []
    prev_end = (z, z, z)
    for k in range(n_periods):
        q, qd, qdd = period(tp, k)
        if n_lead > 0:
            tl = np.arange(n_lead) * h
            bq, bqd, bqdd = _quintic(prev_end, (q[0], qd[0], qdd[0]), n_lead * h, tl)
            qs.append(bq), qds.append(bqd), qdds.append(bqdd)
        qs.append(q[:-1]), qds.append(qd[:-1]), qdds.append(qdd[:-1])
        prev_end = (q[-1], qd[-1], qdd[-1])
    if n_lead > 0:
        tl = np.arange(n_lead + 1) * h
        bq, bqd, bqdd = _quintic(prev_end, (z, z, z), n_lead * h, tl)
        qs.append(bq), qds.append(bqd), qdds.append(bqdd)
    else:
        qs.append(prev_end[0][None]), qds.append(prev_end[1][None]), qdds.append(prev_end[2][None])
    q, qd, qdd = np.vstack(qs), np.vstack(qds), np.vstack(qdds)
    return PlateTrajectory(np.arange(len(q)) * h, q, qd, qdd)


def rest_trajectory(duration_s: float, timestep_s: float) -> PlateTrajectory:
    """The plate held at home for ``duration_s``."""
    t = _step_times(duration_s, timestep_s)
    z = np.zeros((len(t), 3))
    return PlateTrajectory(t, z, z.copy(), z.copy())


def blend_initial_error(
    traj: PlateTrajectory, q0: np.ndarray, qd0: np.ndarray, *, blend_time_s: float = 0.01
) -> PlateTrajectory:
    """Add a critically damped correction so the reference starts at the measured state.

    ``e(t) = (e0 + (ed0 + e0 / tb) t) exp(-t / tb)`` with ``e0 = q0 - q_ref(0)`` and
    ``ed0 = qd0 - qd_ref(0)``: the reference then equals the plate's state at ``t = 0`` and
    returns to the commanded motion within a few ``tb`` (pulse-to-pulse feedback).
    """
    tb = blend_time_s
    e0 = np.asarray(q0, float) - traj.q[0]
    ed0 = np.asarray(qd0, float) - traj.qd[0]
    t = traj.t_s[:, None]
    a = e0[None, :]
    b = (ed0 + e0 / tb)[None, :]
    ex = np.exp(-t / tb)
    e = (a + b * t) * ex
    ed = (b - (a + b * t) / tb) * ex
    edd = (-2 * b / tb + (a + b * t) / tb**2) * ex
    return PlateTrajectory(traj.t_s, traj.q + e, traj.qd + ed, traj.qdd + edd)


# --------------------------------------------------------------------------------------------
# Feed-forward
# --------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------
# Running it
# --------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------
# Calibration from the accelerometers (§3)
# --------------------------------------------------------------------------------------------
CALIBRATION_FREQS_HZ = (10.0, 2 * 35.0 / 3, 35.0, 70.0, 120.0)  # jet's f, 2f, 2f/3 plus brackets


@dataclass(frozen=True)
class CalibrationReport:
    """Result of :func:`calibrate`.

    Attributes:
      calib: the fitted :class:`CoilCalibration`.
      freqs_hz: drive frequencies of the battery.
      response: ``(4, F)`` complex coil force per unit command, measured.
      residual: ``(4,)`` RMS misfit of the fitted coil model to ``response`` (relative).
    """

    calib: CoilCalibration
    freqs_hz: tuple[float, ...]
    response: np.ndarray
    residual: np.ndarray


def plate_acceleration_from_accelerometers(acc_xy: np.ndarray, sites_xy: np.ndarray) -> np.ndarray:
    """Plate-frame (ax, ay, alpha_z) ``(..., 3)`` from two corner accelerometers.

    ``acc_xy``: ``(..., 2, 2)`` x, y readings (m/s^2) of sensors at plate points ``sites_xy``
    ``(2, 2)`` placed symmetrically about the centre (``P2 = -P1``).  For a rigid plate
    ``a_i = a_c + alpha P_i^perp - omega^2 P_i``: the mean gives ``a_c``; the half difference,
    projected on ``P1^perp``, gives ``alpha`` (the centripetal term is along ``P1``).
    """
    p1 = np.asarray(sites_xy, float)[0]
    if not np.allclose(np.asarray(sites_xy)[1], -p1, atol=1e-9):
        raise ValueError("accelerometers must sit symmetrically about the plate centre")
    a = np.asarray(acc_xy, float)
    ac = 0.5 * (a[..., 0, :] + a[..., 1, :])
    half = 0.5 * (a[..., 0, :] - a[..., 1, :])
    perp = np.array([-p1[1], p1[0]])
    alpha = half @ perp / float(p1 @ p1)
    return np.concatenate([ac, alpha[..., None]], axis=-1)


def _lockin(signal: np.ndarray, t_s: np.ndarray, freq_hz: float) -> np.ndarray:
    """Complex amplitude ``A`` of ``Re(A exp(i w t))`` in ``signal`` ``(T, ...)`` (whole cycles)."""
    e = np.exp(-1j * 2 * math.pi * freq_hz * t_s)
    return 2 * np.tensordot(e, signal, axes=(0, 0)) / len(t_s)


def _filter_response(freq_hz: np.ndarray, gain: float, tau_s: float, h: float) -> np.ndarray:
    """Complex force per unit command of ``filterexact`` at ``freq_hz`` (force lags act one step)."""
    k = 1 - math.exp(-h / tau_s)
    z1 = np.exp(-1j * 2 * math.pi * np.asarray(freq_hz) * h)  # one-step delay
    return gain * k * z1 / (1 - (1 - k) * z1)


def calibrate(
    plant: UpmPlant,
    *,
    freqs_hz: tuple[float, ...] = CALIBRATION_FREQS_HZ,
    drive_n: float = 40.0,
    settle_s: float = 0.3,
    measure_cycles: int = 6,
    accel_noise_m_s2: float = 0.0,
    rng: np.random.Generator | None = None,
) -> CalibrationReport:
    """Fit each coil's gain and time constant from accelerometer data (§3 of the paper).

    For every coil and frequency the plate starts at home, the coil alone is driven with
    ``drive_n sin(2 pi f t)`` for ``settle_s`` plus ``measure_cycles`` whole cycles (inside
    MuJoCo; the amplitude ramps up over the first half of ``settle_s`` so the lightly damped
    flexure mode is barely excited and does not leak into the measurement), and the two
    accelerometers give the plate-frame acceleration.  Its complex
    amplitude ``A`` at ``f`` is turned into the wrench the coil produced with the plate model,
    ``W = (K + i w D - w^2 M) A / (-w^2)``, projected on the coil's allocation column, and
    divided by the command amplitude.  ``gain`` and ``tau_s`` are then fitted to those
    responses by least squares.  ``accel_noise_m_s2`` adds white sensor noise (std, m/s^2).

    The plant's state is restored to home afterwards.
    """
    p = plant.params
    h = p.timestep_s
    b = p.allocation
    sites = plant.accelerometer_sites_xy()
    mass = np.diag(p.mass_matrix)
    response = np.zeros((4, len(freqs_hz)), complex)
    for j, f in enumerate(freqs_hz):
        n_settle = int(round(settle_s * f)) / f
        t_end = n_settle + measure_cycles / f
        n = int(round(t_end / h))
        t_ctrl = np.arange(n) * h
        t = t_ctrl  # rollout's sensor row n is computed in step n's mj_forward, at time n h
        mask = t > n_settle + 1e-12
        w = 2 * math.pi * f
        for i in range(4):
            plant.reset()
            ctrl = np.zeros((n, 4))
            ramp = 0.5 - 0.5 * np.cos(np.pi * np.clip(t_ctrl / (0.5 * n_settle), 0.0, 1.0))
            ctrl[:, i] = drive_n * ramp * np.sin(w * t_ctrl)
            acc = plant.accelerometers_xy(plant.run_coils(ctrl))
            if accel_noise_m_s2 > 0:
                g = rng if rng is not None else np.random.default_rng(0)
                acc = acc + g.normal(0.0, accel_noise_m_s2, acc.shape)
            a_plate = plate_acceleration_from_accelerometers(acc[mask], sites)
            amp = _lockin(a_plate, t[mask], f)  # (3,) complex, plate frame ~ world (small yaw)
            wrench = (p.stiffness + 1j * w * p.damping - w**2 * mass) * amp / (-(w**2))
            col = b[:, i]
            # Command drive_n sin(w t) = Re(-i drive_n e^{iwt}) with t counted from the step start.
            response[i, j] = (col @ wrench) / (col @ col) / (-1j * drive_n)
    plant.reset()
    freqs = np.asarray(freqs_hz, float)
    gains, taus, resid = np.zeros(4), np.zeros(4), np.zeros(4)
    for i in range(4):

        def misfit(x: np.ndarray, i: int = i) -> np.ndarray:
            r = _filter_response(freqs, x[0], x[1], h) - response[i]
            return np.concatenate([r.real, r.imag]) / np.abs(response[i]).mean()

        sol = least_squares(misfit, x0=[1.0, float(np.median(p.coil_tau_s))], bounds=([0.05, 1e-5], [20, 0.05]))
        gains[i], taus[i] = sol.x
        resid[i] = float(np.sqrt(np.mean(sol.fun**2)))
    return CalibrationReport(CoilCalibration(gains, taus), tuple(freqs_hz), response, resid)


MAX_COIL_SPREAD = 0.45  # +-45 % unit variation: gains and lags stay well inside the fit's bounds
CALIBRATION_NOISE_M_S2 = 0.2  # accelerometer noise std of a MEMS device at this bandwidth (assumed)


def seeded_coils(rng: np.random.Generator, spread: float, nominal_tau_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Seeded unit-to-unit coil variation: ``(gain (4,), tau_s (4,))``, each ``1 +- spread`` uniform."""
    if not (0.0 <= spread <= MAX_COIL_SPREAD):
        raise ValueError(f"coil spread must lie in [0, {MAX_COIL_SPREAD}], got {spread!r}")
    gain = 1.0 + spread * rng.uniform(-1, 1, 4)
    tau = np.asarray(nominal_tau_s, float) * (1.0 + spread * rng.uniform(-1, 1, 4))
    return gain, tau


def calibrate_seeded_unit(seed: int, spread: float, accel_noise_m_s2: float) -> dict:
    """Calibrate a bare UPM whose coils got :func:`seeded_coils` variation; JSON-ready result.

    Returns ``coils``, the fitted ``gain``/``tau_s``, the ``true_gain``/``true_tau_s`` and the
    fit's ``residual`` per coil, and the battery's ``freqs_hz``.
    """
    from feedsim.upm import parts
    from feedsim.upm.plate import COILS

    rng = np.random.default_rng(seed)
    plant = UpmPlant.from_root(parts.apply_regime(parts.load_scene()), part_names=[])
    gain, tau = seeded_coils(rng, spread, plant.params.coil_tau_s)
    plant.set_true_coils(gain, tau)
    rep = calibrate(plant, accel_noise_m_s2=accel_noise_m_s2, rng=rng)
    return {
        "coils": list(COILS),
        "gain": rep.calib.gain.tolist(),
        "tau_s": rep.calib.tau_s.tolist(),
        "true_gain": gain.tolist(),
        "true_tau_s": tau.tolist(),
        "residual": rep.residual.tolist(),
        "freqs_hz": list(rep.freqs_hz),
    }
