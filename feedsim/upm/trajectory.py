"""Reference plate trajectories for the UPM controller (pure numpy, no MuJoCo).

A commanded rigid velocity field ``v(P, t) = u(t) + omega(t) (P - C)^perp`` (eq. 4 of Reznik &
Canny: a translation plus a rotation about a point ``C``) is, for the plate's joints, the
reference trajectory ``q_ref(t) = (x, y, yaw)`` of the plate centre with
``qdot_ref = (u - omega C^perp, omega)`` (small-motion reading, see :mod:`feedsim.upm.jets`).
Closed periods are chained with quintic ramps so a coil with a current lag can follow;
:func:`blend_initial_error` starts a reference from the plate's measured state.

Shapes: ``T`` time samples; poses ``(T, 3)`` as (x m, y m, yaw rad).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from feedsim.upm import jets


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
