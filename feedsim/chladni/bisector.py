"""Exact area bisector and squeeze-field moment of a polygonal part, batched over orientations.

Convention (``docs/cli.md``): squeeze line x = 0, unit field (-sign x, 0) (one
unit of force per unit area), part orientation ``theta`` rad CCW.  For each ``theta`` the part
(centred frame, see :mod:`feedsim.chladni.geometry`) is rotated and the unique vertical
bisector ``x = offset`` is found; translating the part by ``-offset`` puts the bisector on the
squeeze line (translational equilibrium, condition I).

Everything is exact up to floating point: the area left of a vertical line is
``-sum_e integral y dx`` over the clipped edges (the cut itself has dx = 0 and adds nothing),
which is piecewise quadratic in the cut position, monotone, with the chord length as its
derivative; the bisector is its root (safeguarded Newton to 1e-15 of the area).  First
moments follow from Green's theorem the same way.  No sampling of points inside the part.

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


def _clip_edges(x0, y0, x1, y1, xc):
    """Every edge ``(m, E)`` clipped to the side ``x <= xc`` (``xc`` shape ``(m, 1)``).

    Returns ``(left0, left1, crossing, yq, xs, ys, xe, ye)``, each ``(m, E)``: whether the start
    and the end lie left of the cut, whether the edge crosses it, the y where it does (the start's
    y where it does not), and the clipped edge's start ``(xs, ys)`` and end ``(xe, ye)`` (an end
    right of the cut moved onto it).
    """
    left0 = x0 <= xc
    left1 = x1 <= xc
    crossing = left0 != left1
    t = np.divide(xc - x0, x1 - x0, out=np.zeros_like(x0), where=crossing)
    yq = y0 + t * (y1 - y0)
    xs = np.where(left0, x0, xc)
    ys = np.where(left0, y0, yq)
    xe = np.where(left1, x1, xc)
    ye = np.where(left1, y1, yq)
    return left0, left1, crossing, yq, xs, ys, xe, ye


def _clip_left(x0, y0, x1, y1, xb):
    """Integrals over the part left of ``x = xb`` (``xb`` shape ``(m,)``, edges ``(m, E)``).

    Returns ``(A_left, S_left_x, S_left_y, L, J, K)``, each ``(m,)``.
    """
    xc = xb[:, None]
    left0, left1, _, yq, xs, ys, xe, ye = _clip_edges(x0, y0, x1, y1, xc)
    exit_ = left0 & ~left1  # x0 <= xb < x1: the boundary leaves the left side (chord bottom)
    entry = left1 & ~left0  # x1 <= xb < x0: the boundary comes back (chord top)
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


def _area_chord(x0, y0, x1, y1, xb):
    """Area left of ``x = xb`` and chord length there, each ``(m,)`` (the cheap part of _clip_left)."""
    xc = xb[:, None]
    _, left1, crossing, yq, xs, ys, xe, ye = _clip_edges(x0, y0, x1, y1, xc)
    area = -0.5 * np.einsum("ij,ij->i", xe - xs, ys + ye)
    w = np.where(crossing, np.where(left1, 1.0, -1.0), 0.0)
    return area, np.einsum("ij,ij->i", w, yq)


def _bisector_offsets(x0, y0, x1, y1, half_area: float, guess=None, max_iter: int = 100) -> np.ndarray:
    """Bisector x per row: safeguarded Newton on the exact, monotone, C^1 left area A(x).

    dA/dx is the chord length, so Newton converges quadratically inside a combinatorial class;
    the bracket [min x, max x] shrinks every step and bisection takes over when Newton leaves it.
    Stops when |A - A/2| <= 1e-15 A or the bracket no longer shrinks.
    """
    lo = np.minimum(x0.min(axis=1), x1.min(axis=1))
    hi = np.maximum(x0.max(axis=1), x1.max(axis=1))
    x = np.zeros(x0.shape[0]) if guess is None else np.clip(np.asarray(guess, dtype=float), lo, hi)
    tol = 2e-15 * half_area
    idx = np.arange(x0.shape[0])
    for _ in range(max_iter):
        area, chord = _area_chord(x0[idx], y0[idx], x1[idx], y1[idx], x[idx])
        r = area - half_area
        xi = x[idx]
        lo[idx] = np.where(r < 0, xi, lo[idx])
        hi[idx] = np.where(r >= 0, xi, hi[idx])
        new = xi - np.divide(r, chord, out=np.full_like(r, np.nan), where=chord > 0)
        ok = np.isfinite(new) & (new > lo[idx]) & (new < hi[idx])
        new = np.where(ok, new, 0.5 * (lo[idx] + hi[idx]))
        conv = np.abs(r) <= tol
        x[idx] = np.where(conv, xi, new)
        done = conv | (np.abs(new - xi) <= 4e-16 * np.maximum(np.abs(lo[idx]), np.abs(hi[idx])))
        idx = idx[~done]
        if not idx.size:
            break
    return x


def bisector_state(edges: PartEdges, thetas: np.ndarray, *, guess: np.ndarray | None = None) -> BisectorState:
    """Exact bisector, moment and moment slope at each orientation in ``thetas`` ``(m,)`` (rad).

    ``guess`` ``(m,)``: optional starting offsets (m), e.g. from nearby orientations.
    """
    thetas = np.atleast_1d(np.asarray(thetas, dtype=float))
    x0, y0 = rotate_xy(edges.p0, thetas)
    x1, y1 = rotate_xy(edges.p1, thetas)
    xb = _bisector_offsets(x0, y0, x1, y1, 0.5 * edges.area, guess)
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

    ``zero_tol`` (m^3) is the |M| counted as zero; default 1e-14 * area * radius.
    """
    m = moment(edges, thetas)
    tol = 1e-14 * edges.area * edges.radius if zero_tol is None else zero_tol
    return np.where(np.abs(m) <= tol, 0, np.sign(m)).astype(int)
