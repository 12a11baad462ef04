"""Squeeze functions (Lemma 7): initial orientation -> stable orientation reached.

A :class:`SqueezeFunction` is a monotone step function of period ``period`` (rad): step i is
the half-open interval ``[starts[i], starts[i + 1])`` and maps to ``values[i]``.  Values are
stored *unwrapped* (non-decreasing, the last may exceed ``period``), so the function on the
whole line is ``s(theta + period) = s(theta) + period``.

The base function is for the contract's squeeze line x = 0, whose direction is pi/2.  A
squeeze line at angle ``phi`` (rad, CCW from the x axis) is the base field rotated by
``phi - pi/2``, so ``s_phi(theta) = s(theta - phi + pi/2) + phi - pi/2``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

BASE_LINE_ANGLE = math.pi / 2  # direction of the squeeze line x = 0


@dataclass(frozen=True)
class SqueezeFunction:
    """Monotone step function ``S^1 -> S^1`` with period ``period`` (rad).

    Attributes:
        starts: ``(n,)`` step starts in ``[0, period)``, increasing, rad.
        values: ``(n,)`` image of each step, unwrapped and non-decreasing, rad.
        period: rad (pi for a squeeze field with an asymmetric part; 2 pi / lcm(k, 2) in general).
    """

    starts: np.ndarray
    values: np.ndarray
    period: float

    def __call__(self, theta: np.ndarray | float) -> np.ndarray:
        """s(theta) for ``theta`` of any shape (rad); same shape, rad (not reduced mod 2 pi)."""
        theta = np.asarray(theta, dtype=float)
        k = np.floor(theta / self.period)
        r = theta - k * self.period
        i = np.searchsorted(self.starts, r, side="right") - 1
        wrap = i < 0
        i = np.where(wrap, len(self.starts) - 1, i)
        return self.values[i] + (k - wrap) * self.period

    def at_line(self, phi: float, theta: np.ndarray | float) -> np.ndarray:
        """The squeeze function of a squeeze line at angle ``phi`` (rad CCW from x), at ``theta``."""
        shift = phi - BASE_LINE_ANGLE
        return self(np.asarray(theta, dtype=float) - shift) + shift

    @property
    def widths(self) -> np.ndarray:
        """``(n,)`` step widths, rad."""
        return np.diff(np.concatenate([self.starts, [self.starts[0] + self.period]]))


def _unique_mod(values: Sequence[float], period: float, tol: float = 1e-9) -> np.ndarray:
    """``values`` reduced to ``[0, period)``, sorted, with points within ``tol`` (also across
    the wrap) merged."""
    v = np.sort(np.mod(np.asarray(values, dtype=float), period))
    v = np.where(v >= period - tol, 0.0, v)
    v = np.sort(v)
    if v.size < 2:
        return v
    return v[np.concatenate([[True], np.diff(v) > tol])]


def from_equilibria(
    stable: Sequence[float],
    unstable: Sequence[float],
    period: float,
    *,
    turn_between: Callable[[np.ndarray], np.ndarray] | None = None,
) -> SqueezeFunction:
    """Build the squeeze function from equilibria (Lemma 7).

    Args:
        stable, unstable: orientations (rad) over any number of periods; reduced mod ``period``.
        period: rad.
        turn_between: optional callable ``thetas -> signs`` (the turn function) used for gaps
            between two equilibria of the same kind; default assumes strict alternation.

    Rules: a stable orientation maps to itself; t = +1 (-1) maps to the nearest CCW (CW)
    stable one; an unstable orientation maps, by convention, to the nearest CCW stable one.
    """
    st = _unique_mod(stable, period)
    un = _unique_mod(unstable, period)
    if st.size == 0:
        raise ValueError("no stable orientation: cannot build a squeeze function")
    if un.size == 0:
        # single basin without an unstable point cannot happen for a continuous periodic turn function
        return SqueezeFunction(np.array([0.0]), np.array([st[0]]), period)
    pts = np.concatenate([st, un])
    kind = np.concatenate([np.ones(st.size, bool), np.zeros(un.size, bool)])
    order = np.argsort(pts)
    pts, kind = pts[order], kind[order]
    n = pts.size
    nxt = np.concatenate([pts[1:], [pts[0] + period]])
    if turn_between is not None:
        signs = np.asarray(turn_between(0.5 * (pts + nxt)))
    else:
        # strict alternation: gap after an unstable point turns CCW (+1), after a stable one CW (-1)
        signs = np.where(kind, -1, 1)
    ext_pts = np.concatenate([pts - period, pts, pts + period])
    ext_stable = np.nonzero(np.concatenate([kind, kind, kind]))[0]
    idx = np.arange(n) + n
    ccw = ext_stable[np.searchsorted(ext_stable, idx + 1)]  # first stable strictly after point i
    cw = ext_stable[np.searchsorted(ext_stable, idx, side="right") - 1]  # last stable at or before i
    # image of the open gap after point i; it also holds at the point itself (Lemma 7), except at a
    # degenerate touching root, a single orientation
    gap_img = np.where(signs > 0, ext_pts[ccw], ext_pts[cw])
    prev = np.concatenate([[gap_img[-1] - period], gap_img[:-1]])
    keep = np.abs(gap_img - prev) > 1e-12
    if not keep.any():
        return SqueezeFunction(pts[:1].copy(), gap_img[:1].copy(), period)
    return SqueezeFunction(pts[keep].copy(), gap_img[keep].copy(), period)


def arc_span(points: np.ndarray, period: float) -> float:
    """Length (rad) of the shortest arc of the circle of length ``period`` containing ``points``."""
    p = np.sort(np.mod(np.asarray(points, dtype=float), period))
    if p.size <= 1:
        return 0.0
    gaps = np.diff(np.concatenate([p, [p[0] + period]]))
    return float(period - gaps.max())


def compose(sq: SqueezeFunction, angles: Sequence[float], theta0: np.ndarray) -> np.ndarray:
    """Orientations after squeezing at line ``angles`` (rad) in order, from ``theta0`` (rad)."""
    th = np.asarray(theta0, dtype=float)
    for phi in angles:
        th = sq.at_line(phi, th)
    return th
