"""Net force and moment of a smooth force-density field over polygonal parts, by adaptive quadrature.

Source paper eqs. (1)-(2): f_P = \\int_P f dA,  M_P = \\int_P (r - c) x f dA (z component, CCW
positive).  Units: points in m, f in N/m^2, force in N, moment in N m, any consistent planar frame.

Method (exact geometry, adaptive in the field):

1. *Signed fan.*  A footprint is given by its directed boundary edges (outer ring CCW, holes CW -
   the ``feedsim.sim.force_fields`` convention).  Every edge (a, b) spans the triangle (c, a, b)
   with the footprint's reference point c; the signed integrals over these triangles add up to the
   integral over the polygon exactly, holes and non-convex parts included (Green's theorem: a point
   outside the part is covered as often counter-clockwise as clockwise).  Nothing is rasterised,
   so there is no boundary bias - a fixed coarse grid biases the moment, this does not.
2. *Rule.*  On each triangle a 4 x 4 collapsed Gauss-Legendre (Stroud conical product) rule, exact
   for polynomials of degree 6, is applied to the integrand vector (f_x, f_y, (r - c) x f).
3. *Adaptivity.*  Each triangle is split into its four midpoint children and the rule applied to
   each; the estimate of the triangle's error is e_T = |Q(T) - sum Q(children)|.  A triangle is
   accepted (with its children's sum) when e_T <= tol * |T| / |fan| for force and moment, else its
   children are refined in turn, up to ``max_level`` splits.  All triangles of all footprints are
   processed as one vectorised batch per level.

Error bound: the returned ``error_force`` / ``error_moment`` is the sum of e_T over the accepted
triangles.  For an integrand with bounded 7th derivatives the error of the children's sum is
O(h^7 |T|) while e_T is dominated by the parent's error, ~2^7 times larger, so the returned value
bounds the true error of the returned integrals with that margin (the sum of a-posteriori estimates
bounds the error of the sum, the triangle inequality).  It is an estimate, not a proof, for
integrands that are not smooth on the scale of a triangle; ``tests/chladni/test_modes_quadrature.py``
checks it against dense references.  The tolerance is ``tol = max(rtol * scale, atol)`` per
footprint, with scale = \\int |f| dA over the fan (force) and that times the footprint radius
(moment), measured on the first level.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

_GL_N = 4
_gx, _gw = np.polynomial.legendre.leggauss(_GL_N)
_gx = 0.5 * (_gx + 1.0)
_gw = 0.5 * _gw
_U, _V = np.meshgrid(_gx, _gx, indexing="ij")
_WU, _WV = np.meshgrid(_gw, _gw, indexing="ij")
#: Reference-triangle nodes (X, Y) in {X, Y >= 0, X + Y <= 1} and weights summing to 1/2.
REF_X = _U.ravel()
REF_Y = ((1.0 - _U) * _V).ravel()
REF_W = (_WU * _WV * (1.0 - _U)).ravel()

DensityFn = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class WrenchResult:
    """Net force ``(n, 2)`` N, moment ``(n,)`` N m about the reference points, their error bounds
    ``error_force`` ``(n,)`` N (Euclidean norm) and ``error_moment`` ``(n,)`` N m, the number of
    field evaluations, the deepest refinement level used and whether every triangle met its
    tolerance before ``max_level``."""

    force: np.ndarray
    moment: np.ndarray
    error_force: np.ndarray
    error_moment: np.ndarray
    evaluations: int
    levels: int
    converged: bool


def _rule(density: DensityFn, tri: np.ndarray, ref: np.ndarray, *, with_abs: bool = False):
    """Q(T) for triangles ``(T, 3, 2)``: ``(T, 3)`` = (force x, force y, moment about ``ref``); with
    ``with_abs`` also the rule's value of the integral of |f| over T ``(T,)``."""
    a = tri[:, 0]
    e1 = tri[:, 1] - a
    e2 = tri[:, 2] - a
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    pts = a[:, None, :] + REF_X[None, :, None] * e1[:, None, :] + REF_Y[None, :, None] * e2[:, None, :]
    f = np.asarray(density(pts.reshape(-1, 2)), dtype=float).reshape(pts.shape)
    r = pts - ref[:, None, :]
    m = r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]
    w = REF_W[None, :] * det[:, None]
    q = np.stack([(w * f[..., 0]).sum(1), (w * f[..., 1]).sum(1), (w * m).sum(1)], axis=1)
    if with_abs:
        return q, (np.abs(w) * np.hypot(f[..., 0], f[..., 1])).sum(1)
    return q


def _children(tri: np.ndarray) -> np.ndarray:
    """The four midpoint children ``(4T, 3, 2)`` of triangles ``(T, 3, 2)``, same orientation,
    ordered child-major per parent (rows 4t .. 4t+3 belong to parent t)."""
    v0, v1, v2 = tri[:, 0], tri[:, 1], tri[:, 2]
    m01, m12, m20 = 0.5 * (v0 + v1), 0.5 * (v1 + v2), 0.5 * (v2 + v0)
    kids = np.stack(
        [
            np.stack([v0, m01, m20], axis=1),
            np.stack([m01, v1, m12], axis=1),
            np.stack([m20, m12, v2], axis=1),
            np.stack([m01, m12, m20], axis=1),
        ],
        axis=1,
    )
    return kids.reshape(-1, 3, 2)


def integrate_wrench(
    density: DensityFn,
    p0: np.ndarray,
    p1: np.ndarray,
    owner: np.ndarray,
    centres: np.ndarray,
    *,
    rtol: float = 1e-6,
    atol: float = 0.0,
    max_level: int = 8,
    max_triangles: int = 50_000,
) -> WrenchResult:
    """Force and moment of ``density`` (points ``(N, 2)`` m -> ``(N, 2)`` N/m^2) over n footprints.

    Args:
        density: vectorised force density.
        p0, p1: ``(E, 2)`` directed boundary edges (m), material on the left.
        owner: ``(E,)`` footprint index of each edge, in ``[0, n)``.
        centres: ``(n, 2)`` reference points (m): fan apex and moment point of each footprint.
        rtol, atol: tolerance ``max(rtol * scale, atol)`` (N for force, N m for moment; atol is used
            for both).
        max_level: most midpoint splits of a fan triangle.
        max_triangles: most triangles refined at once (bounds memory and time); when the next level
            would exceed it, or at ``max_level``, every remaining triangle is accepted and
            ``converged`` is False.
    """
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    owner = np.asarray(owner, dtype=np.intp)
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    n = centres.shape[0]
    force = np.zeros((n, 2))
    moment = np.zeros(n)
    err_f = np.zeros(n)
    err_m = np.zeros(n)
    if p0.shape[0] == 0:
        return WrenchResult(force, moment, err_f, err_m, 0, 0, True)
    tri = np.stack([centres[owner], p0, p1], axis=1)
    det = (tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1]) - (tri[:, 1, 1] - tri[:, 0, 1]) * (
        tri[:, 2, 0] - tri[:, 0, 0]
    )
    keep = det != 0.0
    tri, own = tri[keep], owner[keep]
    area = np.abs(det[keep])
    fan_area = np.bincount(own, weights=area, minlength=n)
    radius = np.zeros(n)
    np.maximum.at(radius, own, np.linalg.norm(tri[:, 1:] - tri[:, :1], axis=-1).max(axis=1))
    evaluations = tri.shape[0] * REF_W.size
    q, qabs = _rule(density, tri, centres[own], with_abs=True)
    scale = np.bincount(own, weights=qabs, minlength=n)
    tol_f = np.maximum(rtol * scale, atol)
    tol_m = np.maximum(rtol * scale * radius, atol)
    level = 0
    converged = True
    while tri.shape[0]:
        kids = _children(tri)
        kown = np.repeat(own, 4)
        qk = _rule(density, kids, centres[kown])
        evaluations += kids.shape[0] * REF_W.size
        qsum = qk.reshape(-1, 4, 3).sum(axis=1)
        est = np.abs(q - qsum)
        ef = np.hypot(est[:, 0], est[:, 1])
        em = est[:, 2]
        share = area / np.where(fan_area[own] > 0, fan_area[own], 1.0)
        ok = (ef <= tol_f[own] * share) & (em <= tol_m[own] * share)
        if level >= max_level or 4 * int((~ok).sum()) > max_triangles:
            converged = bool(ok.all())
            ok[:] = True
        np.add.at(force, own[ok], qsum[ok, :2])
        np.add.at(moment, own[ok], qsum[ok, 2])
        np.add.at(err_f, own[ok], ef[ok])
        np.add.at(err_m, own[ok], em[ok])
        bad = ~ok
        if not bad.any():
            break
        sel = np.repeat(bad, 4)
        tri = kids[sel]
        q = qk[sel]
        own = kown[sel]
        area = np.repeat(area[bad] / 4.0, 4)
        level += 1
    return WrenchResult(force, moment, err_f, err_m, int(evaluations), level, converged)


def polygon_edges(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Directed edges ``(p0, p1)`` of one polygon given as rings (outer first, then holes), oriented
    outer CCW and holes CW."""
    p0s, p1s = [], []
    for j, r in enumerate(rings):
        r = np.asarray(r, dtype=float)
        x, y = r[:, 0], r[:, 1]
        a = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        if (a > 0) != (j == 0):
            r = r[::-1]
        p0s.append(r)
        p1s.append(np.roll(r, -1, axis=0))
    return np.concatenate(p0s), np.concatenate(p1s)


def integrate_polygon(
    density: DensityFn, rings: list[np.ndarray], about: np.ndarray, *, rtol: float = 1e-6, atol: float = 0.0
) -> WrenchResult:
    """:func:`integrate_wrench` for one polygon (rings in m, outer first) with moment about ``about``."""
    p0, p1 = polygon_edges(rings)
    return integrate_wrench(
        density, p0, p1, np.zeros(len(p0), dtype=np.intp), np.asarray(about, float)[None], rtol=rtol, atol=atol
    )
