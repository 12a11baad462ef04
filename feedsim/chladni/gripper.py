"""Frictionless parallel-jaw gripper: the diameter function of the convex hull (Goldberg 1993).

The jaws are parallel to the squeeze line x = 0 and close along x, so the diameter at
orientation theta (rad) is the x-extent of the rotated hull, ``d(theta) = max x - min x`` (m).
A frictionless squeeze rotates the part to decrease d: local minima are stable, maxima are
unstable.  d has period pi.  Between the orientations where a hull edge is parallel to the
jaws (kinks), the extreme vertices are fixed and ``d = |D| cos(theta + beta)`` for their
difference D; its only interior critical point is a maximum (where D is along x).  Minima can
only sit at kinks, where d' jumps up from negative to positive.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import ConvexHull

from feedsim.chladni.equilibria import TWO_PI, Equilibria
from feedsim.chladni.geometry import rotate_xy
from feedsim.planar import PlanarPart


def hull_vertices(part: PlanarPart) -> np.ndarray:
    """``(H, 2)`` convex hull vertices of ``part`` (part frame, m), CCW."""
    hull = ConvexHull(part.vertices)
    return part.vertices[hull.vertices]


def diameter(part_or_hull: PlanarPart | np.ndarray, thetas: np.ndarray) -> np.ndarray:
    """Diameter function d(theta) (m), ``(m,)`` for ``thetas`` ``(m,)`` (rad)."""
    hull = hull_vertices(part_or_hull) if isinstance(part_or_hull, PlanarPart) else part_or_hull
    x, _ = rotate_xy(hull, np.atleast_1d(np.asarray(thetas, dtype=float)))
    return x.max(axis=1) - x.min(axis=1)


def _slope(hull: np.ndarray, thetas: np.ndarray) -> np.ndarray:
    """d'(theta) (m/rad) using the extreme vertices at ``thetas`` (one-sided at kinks)."""
    x, y = rotate_xy(hull, thetas)
    imax = np.argmax(x, axis=1)
    imin = np.argmin(x, axis=1)
    rows = np.arange(len(thetas))
    return -(y[rows, imax] - y[rows, imin])  # d x_v / d theta = -y_v


def gripper_equilibria(part: PlanarPart) -> Equilibria:
    """Stable (diameter minima) and unstable (maxima) orientations over ``[0, 2 pi)``, sorted.

    Offsets are the x of the centre of area (m) when the jaws close symmetrically about x = 0;
    the moment slopes do not apply to the gripper and are NaN.
    """
    hull = hull_vertices(part)
    edges = np.roll(hull, -1, axis=0) - hull
    # kinks: an edge parallel to the jaws (direction +-y after rotation): theta = pi/2 - angle(e) mod pi
    kinks = np.mod(math.pi / 2 - np.arctan2(edges[:, 1], edges[:, 0]), math.pi)
    kinks = np.unique(np.round(kinks, 14))
    eps = 1e-9
    left = _slope(hull, kinks - eps)
    right = _slope(hull, kinks + eps)
    minima = kinks[(left < 0) & (right > 0)]
    # maxima inside each piece between kinks
    ends = np.concatenate([kinks, [kinks[0] + math.pi]])
    mids = 0.5 * (ends[:-1] + ends[1:])
    x, y = rotate_xy(hull, mids)
    imax, imin = np.argmax(x, axis=1), np.argmin(x, axis=1)
    dvec = hull[imax] - hull[imin]
    tmax = np.mod(-np.arctan2(dvec[:, 1], dvec[:, 0]), math.pi)
    # bring into the piece [ends[i], ends[i+1])
    tmax = np.where(tmax < ends[:-1], tmax + math.pi, tmax)
    inside = (tmax > ends[:-1] + 1e-13) & (tmax < ends[1:] - 1e-13)
    maxima = np.mod(tmax[inside], math.pi)
    # a kink with d' going + to - cannot happen (max of smooth pieces); a kink where d' keeps its
    # sign is no equilibrium
    st = np.sort(np.mod(np.concatenate([minima, minima + math.pi]), TWO_PI))
    un = np.sort(np.mod(np.concatenate([maxima, maxima + math.pi]), TWO_PI))
    c = np.asarray(part.centroid)

    def offsets(thetas):
        xs, _ = rotate_xy(hull, thetas)
        cx, _ = rotate_xy(c[None, :], thetas)
        return cx[:, 0] - 0.5 * (xs.max(axis=1) + xs.min(axis=1))

    return Equilibria(
        stable=st,
        unstable=un,
        stable_offset=offsets(st),
        unstable_offset=offsets(un),
        stable_slope=np.full(st.size, np.nan),
        unstable_slope=np.full(un.size, np.nan),
    )


def gripper_turn(part: PlanarPart, thetas: np.ndarray) -> np.ndarray:
    """Gripper turn function: -sign d'(theta), in {-1, 0, 1}."""
    return -np.sign(_slope(hull_vertices(part), np.atleast_1d(np.asarray(thetas, dtype=float)))).astype(int)
