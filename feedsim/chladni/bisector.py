"""Exact area bisector and squeeze-field moment of a polygonal part, batched over orientations.

Convention (``../shared/cli-contract.md``): squeeze line x = 0, unit field (-sign x, 0) (one
unit of force per unit area), part orientation ``theta`` rad CCW.  For each ``theta`` the part
(centred frame, see :mod:`feedsim.chladni.geometry`) is rotated and the unique vertical
bisector ``x = offset`` is found; translating the part by ``-offset`` puts the bisector on the
squeeze line (translational equilibrium, condition I).

Everything is exact up to floating point: the area left of a vertical line is
``-sum_e integral y dx`` over the clipped edges (the cut itself has dx = 0 and adds nothing),
which is piecewise quadratic in the cut position; first moments follow from Green's theorem
the same way.  No sampling of points inside the part.

Quantities (per unit force density, so moments are in m^3):

- moment ``M = integral (r - c) x f dA = S_right,y - S_left,y``; M > 0 turns the part CCW.
- slope ``dM/dtheta = -2 S_left,x - 2 K + 2 J^2 / L`` with the chord integrals
  ``L = integral dy``, ``J = integral y dy``, ``K = integral y^2 dy`` along the bisector inside
  the part (derived by differentiating under rigid rotation; checked against finite
  differences in the tests).
- potential ``U = integral |x| dA`` at the bisector; ``M = -dU/dtheta``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from feedsim.chladni.geometry import PartEdges, rotate_xy


@dataclass(frozen=True)
class BisectorState:
    """The bisector and moment at each orientation; every array has shape ``(m,)``.

    Attributes:
        theta: orientations, rad.
        offset: x of the bisector in the field frame with the centre of area at x = 0, m
            (so in equilibrium on the squeeze line the centre of area sits at x = -offset).
        chord: L, total length of the bisector inside the part, m.
        moment: M, m^3 (N m per N/m^2 of field).
        slope: dM/dtheta, m^3/rad.
        potential: U = integral |x| dA with the bisector on the squeeze line, m^3.
        chord_mean_y: J / L, mean y of the chord in the field frame, m.
    """

    theta: np.ndarray
    offset: np.ndarray
    chord: np.ndarray
    moment: np.ndarray
    slope: np.ndarray
    potential: np.ndarray
    chord_mean_y: np.ndarray


def _clip_left(x0, y0, x1, y1, xb):
    """Integrals over the part left of ``x = xb`` (``xb`` shape ``(m,)``, edges ``(m, E)``).

    Returns ``(A_left, S_left_x, S_left_y, L, J, K)``, each ``(m,)``.
    """
    xc = xb[:, None]
    left0 = x0 <= xc
    left1 = x1 <= xc
    exit_ = left0 & ~left1  # x0 <= xb < x1: the boundary leaves the left side (chord bottom)
    entry = left1 & ~left0  # x1 <= xb < x0: the boundary comes back (chord top)
    crossing = exit_ | entry
    t = np.divide(xc - x0, x1 - x0, out=np.zeros_like(x0), where=crossing)
    yq = y0 + t * (y1 - y0)
    xs = np.where(left0, x0, xc)
    ys = np.where(left0, y0, yq)
    xe = np.where(left1, x1, xc)
    ye = np.where(left1, y1, yq)
    ddx = xe - xs
    a_left = -0.5 * np.sum(ddx * (ys + ye), axis=1)
    s_y = -np.sum(ddx * (ys * ys + ys * ye + ye * ye), axis=1) / 6.0
    us, ue = xs - xc, xe - xc
    s_x = xb * a_left + np.sum((ye - ys) * (us * us + us * ue + ue * ue), axis=1) / 6.0
    w = entry.astype(float) - exit_.astype(float)
    chord = np.sum(w * yq, axis=1)
    j = 0.5 * np.sum(w * yq * yq, axis=1)
    k = np.sum(w * yq * yq * yq, axis=1) / 3.0
    return a_left, s_x, s_y, chord, j, k


def _sweep_offsets(x0, y0, x1, y1, half_area: float, radius: float) -> np.ndarray:
    """Bisector x for each row, from the piecewise-linear chord length (sorted sweep over edge ends)."""
    m, e = x0.shape
    dx = x1 - x0
    steep = np.abs(dx) <= 1e-9 * radius  # (near-)vertical: no x extent, handled by the Newton polish
    xlo = np.minimum(x0, x1)
    xhi = np.maximum(x0, x1)
    ylo = np.where(x0 <= x1, y0, y1)
    yhi = np.where(x0 <= x1, y1, y0)
    sgn = np.where(x1 < x0, 1.0, -1.0)  # edges running -x bound the chord from above
    slope = np.divide(yhi - ylo, xhi - xlo, out=np.zeros_like(x0), where=~steep)
    b0 = np.where(steep, 0.0, sgn * (ylo - slope * xlo))
    c0 = np.where(steep, 0.0, sgn * slope)
    xs = np.concatenate([xlo, xhi], axis=1)
    db = np.concatenate([b0, -b0], axis=1)
    dc = np.concatenate([c0, -c0], axis=1)
    order = np.argsort(xs, axis=1, kind="stable")
    xs = np.take_along_axis(xs, order, axis=1)
    bc = np.cumsum(np.take_along_axis(db, order, axis=1), axis=1)
    cc = np.cumsum(np.take_along_axis(dc, order, axis=1), axis=1)
    seg = bc[:, :-1] * np.diff(xs, axis=1) + 0.5 * cc[:, :-1] * (xs[:, 1:] ** 2 - xs[:, :-1] ** 2)
    acum = np.concatenate([np.zeros((m, 1)), np.cumsum(seg, axis=1)], axis=1)
    k = np.clip(np.sum(acum <= half_area, axis=1) - 1, 0, 2 * e - 2)
    rows = np.arange(m)
    xk = xs[rows, k]
    rhs = half_area - acum[rows, k]
    lk = bc[rows, k] + cc[rows, k] * xk
    ck = cc[rows, k]
    disc = np.sqrt(np.maximum(lk * lk + 2.0 * ck * rhs, 0.0))
    den = lk + disc
    u = np.divide(2.0 * rhs, den, out=np.zeros_like(den), where=den > 0)
    return np.clip(xk + np.clip(u, 0.0, None), xs[:, 0], xs[:, -1])


def bisector_state(edges: PartEdges, thetas: np.ndarray, *, polish: int = 3) -> BisectorState:
    """Exact bisector, moment and moment slope at each orientation in ``thetas`` ``(m,)`` (rad).

    ``polish`` Newton steps on the exact clipped area refine the swept bisector offset.
    """
    thetas = np.atleast_1d(np.asarray(thetas, dtype=float))
    x0, y0 = rotate_xy(edges.p0, thetas)
    x1, y1 = rotate_xy(edges.p1, thetas)
    half = 0.5 * edges.area
    xb = _sweep_offsets(x0, y0, x1, y1, half, edges.radius)
    xmin = np.minimum(x0.min(axis=1), x1.min(axis=1))
    xmax = np.maximum(x0.max(axis=1), x1.max(axis=1))
    for _ in range(polish):
        a_left, s_x, s_y, chord, j, k = _clip_left(x0, y0, x1, y1, xb)
        step = np.divide(half - a_left, chord, out=np.zeros_like(chord), where=chord > 0)
        xb = np.clip(xb + step, xmin, xmax)
    a_left, s_x, s_y, chord, j, k = _clip_left(x0, y0, x1, y1, xb)
    moment = -2.0 * s_y
    safe_chord = np.where(chord > 0, chord, np.inf)
    slope = -2.0 * s_x - 2.0 * k + 2.0 * j * j / safe_chord
    # U = integral |x - xb| dA = (S_right,x - xb A_right) - (S_left,x - xb A_left), S_right,x = -S_left,x
    potential = -2.0 * s_x - xb * (edges.area - 2.0 * a_left)
    return BisectorState(
        theta=thetas,
        offset=xb,
        chord=chord,
        moment=moment,
        slope=slope,
        potential=potential,
        chord_mean_y=j / safe_chord,
    )


def moment(edges: PartEdges, thetas: np.ndarray) -> np.ndarray:
    """Moment function M(theta) (m^3) of the unit squeeze field, ``(m,)`` for ``thetas`` ``(m,)``."""
    return bisector_state(edges, thetas).moment


def turn(edges: PartEdges, thetas: np.ndarray, *, zero_tol: float | None = None) -> np.ndarray:
    """Turn function t(theta) in {-1, 0, 1} (Definition 5): the sign of the moment.

    ``zero_tol`` (m^3) is the |M| counted as zero; default 1e-12 * area * radius.
    """
    m = moment(edges, thetas)
    tol = 1e-12 * edges.area * edges.radius if zero_tol is None else zero_tol
    return np.where(np.abs(m) <= tol, 0, np.sign(m)).astype(int)
