"""The earlier UPM method (Reznik & Canny, ICRA 1998): parallel moves from sequences of rotations.

A plate rotating about a centre ``C_j`` with an asymmetric angular velocity ``w(t) = w0 g(t)``
(``g`` with mean ``sgn g = f_bar``, e.g. ``cos t - cos 2t``, ``f_bar = 1/3``) pushes a part at rest
at ``P`` with the mean Coulomb force ``f_bar mu m g u_j(P)``, where
``u_j(P) = (P - C_j)^perp / |P - C_j|`` is the CCW unit tangent: the same magnitude at every
radius.  A part then drifts at a speed proportional to that force; with ``drift_speed_m_s``
the drift under a unit field, rotation ``j`` run for ``k_j`` seconds (negative: the opposite
sense) displaces part ``i`` by ``k_j drift_speed u_j(P_i)`` (small displacements add).

For ``N`` parts and desired displacements ``d_i`` the durations solve the ``2N x M`` linear
system ``U k = d`` (``M >= 2N`` rotations, least squares).  Rotations are linearly independent
but far from orthogonal: every rotation moves every part ("cross-talk"), ``U`` is
ill-conditioned and the durations long; compare :func:`jet_crosstalk` (the jet's
off-diagonal response is small).  Units: metres, seconds; frames: world xy.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.upm.jets import jet_force_map


def _points(points_xy: np.ndarray) -> np.ndarray:
    p = np.atleast_2d(np.asarray(points_xy, dtype=float))
    if p.ndim != 2 or p.shape[1] != 2 or not np.all(np.isfinite(p)):
        raise ValueError(f"points must be a finite (N, 2) array, got shape {np.shape(points_xy)}")
    return p


def rotation_field(points_xy: np.ndarray, center_xy: np.ndarray | tuple[float, float]) -> np.ndarray:
    """Unit CCW tangents ``(P - C)^perp / |P - C|`` at the points, ``(N, 2)`` (0 at ``P = C``)."""
    p = _points(points_xy)
    rel = p - np.asarray(center_xy, dtype=float).reshape(2)
    r = np.linalg.norm(rel, axis=1, keepdims=True)
    perp = np.stack([-rel[:, 1], rel[:, 0]], axis=1)
    return np.divide(perp, r, out=np.zeros_like(perp), where=r > 0)


def rotation_matrix(points_xy: np.ndarray, centers_xy: np.ndarray) -> np.ndarray:
    """``U`` ``(2N, M)``: column ``j`` stacks ``u_j(P_i)`` as ``(x_0, y_0, x_1, y_1, ...)``."""
    p = _points(points_xy)
    c = _points(centers_xy)
    return np.stack([rotation_field(p, cj).reshape(-1) for cj in c], axis=1)


def ring_centers(points_xy: np.ndarray, m: int, *, radius_m: float, center_xy=(0.0, 0.0)) -> np.ndarray:
    """``m`` rotation centres evenly on a circle (radius ``radius_m`` about ``center_xy``), ``(m, 2)``."""
    if m < 1:
        raise ValueError("m must be >= 1")
    ang = 2.0 * math.pi * (np.arange(m) + 0.5) / m
    c = np.asarray(center_xy, dtype=float).reshape(2)
    return c + radius_m * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def solve_durations(
    points_xy: np.ndarray,
    displacements_xy: np.ndarray,
    centers_xy: np.ndarray,
    *,
    drift_speed_m_s: float,
) -> tuple[np.ndarray, float, float]:
    """Least-squares rotation durations for desired part displacements.

    Args:
      points_xy: ``(N, 2)`` part positions, m.
      displacements_xy: ``(N, 2)`` desired displacements, m.
      centers_xy: ``(M, 2)`` rotation centres, m; ``M >= 2N`` (the paper's requirement).
      drift_speed_m_s: a part's drift speed under one rotation's unit field, m/s (> 0).

    Returns:
      ``(k, cond, residual_m)``: durations ``(M,)`` in seconds (signed: negative is the
      clockwise sense), the 2-norm condition number of ``U`` and the displacement residual
      ``|U k drift - d|`` in metres.
    """
    p = _points(points_xy)
    d = _points(displacements_xy)
    c = _points(centers_xy)
    if d.shape != p.shape:
        raise ValueError("displacements_xy must have the shape of points_xy")
    if len(c) < 2 * len(p):
        raise ValueError(f"need M >= 2N rotations: {len(c)} centres for {len(p)} parts")
    if not (math.isfinite(drift_speed_m_s) and drift_speed_m_s > 0):
        raise ValueError("drift_speed_m_s must be finite and > 0")
    u = rotation_matrix(p, c) * drift_speed_m_s
    k, *_ = np.linalg.lstsq(u, d.reshape(-1), rcond=None)
    residual = float(np.linalg.norm(u @ k - d.reshape(-1)))
    return k, condition_number(p, c), residual


def condition_number(points_xy: np.ndarray, centers_xy: np.ndarray) -> float:
    """2-norm condition number of ``U`` (ratio of its extreme singular values; inf if rank-deficient)."""
    s = np.linalg.svd(rotation_matrix(points_xy, centers_xy), compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


def rotation_crosstalk(points_xy: np.ndarray, centers_xy: np.ndarray, durations_s: np.ndarray) -> np.ndarray:
    """Per part, the total path length of its motion over the sequence divided by its net
    displacement (``>= 1``; 1 means no wasted motion), ``(N,)``, ``inf`` for zero net motion."""
    p = _points(points_xy)
    c = _points(centers_xy)
    k = np.asarray(durations_s, dtype=float)
    u = rotation_matrix(p, c).reshape(len(p), 2, len(c))  # (N, 2, M)
    steps = u * k[None, None, :]
    path = np.linalg.norm(steps, axis=1).sum(axis=1)
    net = np.linalg.norm(steps.sum(axis=2), axis=1)
    return np.divide(path, net, out=np.full_like(path, math.inf), where=net > 0)


def jet_crosstalk(points_xy: np.ndarray, *, rho_m: float) -> np.ndarray:
    """``C`` ``(N, N)``: mean force magnitude on part ``i`` from a jet centred on part ``j``,
    relative to the jet's force at its centre (``1/3 mu m g``); the diagonal is 1."""
    p = _points(points_xy)
    out = np.empty((len(p), len(p)))
    for j, cj in enumerate(p):
        f = jet_force_map(p, center_xy=cj, direction_xy=(1.0, 0.0), rho_m=rho_m, n_samples=6000)
        out[:, j] = np.linalg.norm(f, axis=1) * 3.0
    return out
