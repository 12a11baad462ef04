"""Edge arrays of a planar part in its centred frame, the input of every exact computation.

The *centred part frame* is the part's own frame shifted so that its centre of area is the
origin.  Orientation ``theta`` (rad, CCW) rotates the part about that origin; the result is
the *field frame*, in which the squeeze line is parallel to the y axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from feedsim.planar import PlanarPart


@dataclass(frozen=True)
class PartEdges:
    """Directed boundary edges of a part, material on the left (outer CCW, holes CW).

    Attributes:
        p0, p1: ``(E, 2)`` edge start and end points, metres, centred part frame.
        vertices: ``(V, 2)`` all ring vertices, metres, centred part frame (V == E).
        area: part area, m^2.
        radius: largest vertex distance from the centre of area, m.
        centroid: centre of area in the part's own frame, ``(2,)`` m.
    """

    p0: np.ndarray
    p1: np.ndarray
    vertices: np.ndarray
    area: float
    radius: float
    centroid: np.ndarray

    @property
    def n_vertices(self) -> int:
        return int(len(self.vertices))


def part_edges(part: PlanarPart) -> PartEdges:
    """The :class:`PartEdges` of ``part`` (all rings, centred on the centre of area)."""
    c = np.asarray(part.centroid, dtype=float)
    rings = [np.asarray(r, dtype=float) - c for r in part.rings]
    p0 = np.concatenate(rings)
    p1 = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    # area and a centring correction from the centred coordinates themselves, so that the
    # clipping sums (which use these very numbers) see a consistent area and centre of area
    cross = p0[:, 0] * p1[:, 1] - p1[:, 0] * p0[:, 1]
    area = 0.5 * float(np.sum(cross))
    shift = np.array([np.sum((p0[:, 0] + p1[:, 0]) * cross), np.sum((p0[:, 1] + p1[:, 1]) * cross)]) / (6 * area)
    p0, p1 = p0 - shift, p1 - shift
    radius = float(np.max(np.hypot(p0[:, 0], p0[:, 1])))
    return PartEdges(p0=p0, p1=p1, vertices=p0.copy(), area=area, radius=radius, centroid=c + shift)


def rotate_xy(points: np.ndarray, thetas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Field-frame coordinates of ``points`` ``(P, 2)`` at each of ``thetas`` ``(m,)``: two ``(m, P)``."""
    c = np.cos(thetas)[:, None]
    s = np.sin(thetas)[:, None]
    px, py = points[:, 0][None, :], points[:, 1][None, :]
    return c * px - s * py, s * px + c * py
