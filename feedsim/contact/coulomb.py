"""Pure Coulomb reference predictors: what ideal dry friction does to free parts on a moving plate.

These are the references MuJoCo's soft friction is checked against (the UPM's jets and
rotations, the bowl's track).  Pure numpy, no MuJoCo.

Plate motion: any object with ``t_s`` ``(T,)`` (s, uniform step), ``q`` ``(T, 3)`` plate pose
(x m, y m, yaw rad) and ``qd`` ``(T, 3)`` its velocity (m/s, m/s, rad/s) -- e.g.
:class:`feedsim.upm.trajectory.PlateTrajectory`.  The plate is a rigid planar body whose
centre is at ``q[:2]``; the velocity of the plate material at world point ``P`` is
``qd[:2] + qd[2] (P - q[:2])^perp``.  Frames: world xy, metres, seconds.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np


class PlanarMotion(Protocol):
    """A sampled rigid planar plate motion (see the module docstring)."""

    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray


def predict_free_part_displacement(
    traj: PlanarMotion,
    points_xy: np.ndarray,
    *,
    mu: float,
    gravity_m_s2: float,
    coast_s: float = 0.05,
    v0_xy: np.ndarray | None = None,
) -> np.ndarray:
    """Coulomb prediction ``(N, 2)`` (m) of how far free point parts move under a plate motion.

    Each part at ``points_xy`` ``(N, 2)`` feels ``mu g`` along its slip (plate velocity at the
    part minus its own), sticks when the slip would reverse within a step, and coasts to rest on
    the still plate for up to ``coast_s`` after the motion.  Unlike an at-rest force map it
    keeps the part's own velocity.  ``v0_xy`` ``(N, 2)``: the parts' velocities at the start
    (m/s; default at rest).  ``gravity_m_s2``: ``|g|`` (the model's ``opt.gravity``).
    """
    p = np.array(points_xy, float).reshape(-1, 2)
    v = np.zeros_like(p) if v0_xy is None else np.array(v0_xy, float).reshape(p.shape)
    h = float(traj.t_s[1] - traj.t_s[0])
    dv_max = mu * gravity_m_s2 * h
    start = p.copy()
    for n in range(len(traj.t_s) - 1):
        q, qd = traj.q[n], traj.qd[n]
        r = p - q[:2]
        vp = qd[:2] + qd[2] * np.column_stack([-r[:, 1], r[:, 0]])
        slip = vp - v
        s = np.hypot(slip[:, 0], slip[:, 1])
        stick = s <= dv_max
        v = np.where(stick[:, None], vp, v + dv_max * slip / np.maximum(s, 1e-300)[:, None])
        p = p + v * h
    for _ in range(int(round(coast_s / h))):
        s = np.hypot(v[:, 0], v[:, 1])
        if not np.any(s > 0):
            break
        stop = s <= dv_max
        v = np.where(stop[:, None], 0.0, v - dv_max * v / np.maximum(s, 1e-300)[:, None])
        p = p + v * h
    return p - start


def disc_cells(radius_m: float, n_rings: int, n_sectors: int) -> np.ndarray:
    """``(n_rings * n_sectors, 2)`` centres of equal-area cells of a disc, body frame, m."""
    edges = radius_m * np.sqrt(np.linspace(0.0, 1.0, n_rings + 1))
    mid = np.sqrt(0.5 * (edges[1:] ** 2 + edges[:-1] ** 2))  # radius halving each ring's area
    cells = []
    for i, r in enumerate(mid):
        a = 2 * math.pi * (np.arange(n_sectors) + 0.5 * (i % 2)) / n_sectors
        cells.append(np.column_stack([r * np.cos(a), r * np.sin(a)]))
    return np.vstack(cells)


def predict_flat_disc_displacement(
    traj: PlanarMotion,
    points_xy: np.ndarray,
    *,
    radius_m: float,
    mu: float,
    gravity_m_s2: float,
    coast_s: float = 0.05,
    step_s: float = 1e-5,
    slip_band_m_s: float = 3e-4,
    n_rings: int = 6,
    n_sectors: int = 16,
    v0_xy: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Coulomb sliding of free flat discs (uniform pressure over the face) under a plate motion.

    The physically exact reference for a coin or chip lying flat: each of ``n_rings x
    n_sectors`` equal-area cells carries ``m g / n`` of the load and feels ``mu`` times it
    along its own slip (plate velocity at the cell minus the disc's, including the disc's
    spin), so the disc translates *and* spins (friction torque up to ``2/3 mu m g a``).
    Coulomb's ``sgn`` is regularised as ``s / max(|s|, slip_band_m_s)``; explicit Euler with
    ``step_s`` (``mu g step_s / slip_band_m_s`` = 0.1: stable, within 1 % of a smaller band).
    The plate follows ``traj`` (linearly interpolated) and then rests for ``coast_s``.
    ``v0_xy`` ``(N, 2)``: initial disc velocities, m/s (default at rest; initial spin zero).

    Returns ``(displacement (N, 2) m, peak |spin| (N,) rad/s)``.
    """
    cells = disc_cells(radius_m, n_rings, n_sectors)  # (E, 2)
    w = 1.0 / len(cells)
    inertia_per_mass = 0.5 * radius_m**2
    p = np.array(points_xy, float).reshape(-1, 2)
    start = p.copy()
    th = np.zeros(len(p))
    v = np.zeros_like(p) if v0_xy is None else np.array(v0_xy, float).reshape(p.shape)
    om = np.zeros(len(p))
    om_peak = np.zeros(len(p))
    t_ref, h_ref = traj.t_s, float(traj.t_s[1] - traj.t_s[0])
    for n in range(int(round((t_ref[-1] + coast_s) / step_s))):
        t = n * step_s
        if t < t_ref[-1]:
            j = min(int(t / h_ref), len(t_ref) - 2)
            f = (t - t_ref[j]) / h_ref
            q = traj.q[j] * (1 - f) + traj.q[j + 1] * f
            qd = traj.qd[j] * (1 - f) + traj.qd[j + 1] * f
        else:
            q, qd = traj.q[-1], np.zeros(3)
        c, s = np.cos(th)[:, None], np.sin(th)[:, None]
        ex = c * cells[None, :, 0] - s * cells[None, :, 1]  # (N, E) world offsets of the cells
        ey = s * cells[None, :, 0] + c * cells[None, :, 1]
        rx, ry = p[:, None, 0] + ex - q[0], p[:, None, 1] + ey - q[1]
        sx = qd[0] - qd[2] * ry - (v[:, None, 0] - om[:, None] * ey)
        sy = qd[1] + qd[2] * rx - (v[:, None, 1] + om[:, None] * ex)
        k = mu * gravity_m_s2 * w / np.maximum(np.hypot(sx, sy), slip_band_m_s)
        acc = np.column_stack([(k * sx).sum(1), (k * sy).sum(1)])
        alpha = (k * (ex * sy - ey * sx)).sum(1) / inertia_per_mass
        v = v + step_s * acc
        om = om + step_s * alpha
        p = p + step_s * v
        th = th + step_s * om
        om_peak = np.maximum(om_peak, np.abs(om))
    return p - start, om_peak


def drift_velocity_1d(plate_velocity_m_s: np.ndarray, step_s: float, *, mu: float, gravity_m_s2: float) -> np.ndarray:
    """Velocity ``(T,)`` (m/s) of a free part on a plate moving along one axis (1-D Coulomb).

    Integrates ``dv_p/dt = mu g sgn(v - v_p)`` with sticking (the part follows the plate while
    the plate's acceleration stays below ``mu g``) on the samples ``plate_velocity_m_s``
    ``(T,)`` taken every ``step_s``, from rest.  Average a settled tail for the drift velocity.
    """
    dv = mu * gravity_m_s2 * step_s
    plate = np.asarray(plate_velocity_m_s, float)
    vp = 0.0
    out = np.empty(len(plate))
    for k in range(len(plate)):  # sequential stick-slip update; ~1e6 cheap steps
        rel = plate[k] - vp
        if abs(rel) <= dv:
            vp = plate[k]
        else:
            vp += dv if rel > 0 else -dv
        out[k] = vp
    return out
