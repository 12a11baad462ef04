"""The planar part: a simple polygon with optional holes, in metres, in the part's own frame."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from shapely import affinity
from shapely.geometry import Polygon

from feedsim.errors import InputError
from feedsim.planar.validation import as_ring, check_holes, check_simple, signed_area


def _ring_first_moment(ring: np.ndarray) -> np.ndarray:
    """First moment of area ``(Sx, Sy)`` (m^3) of a closed ring, signed like its area."""
    x, y = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    return np.array([np.sum((x + xn) * cr), np.sum((y + yn) * cr)]) / 6.0


@dataclass(frozen=True, eq=False)
class PlanarPart:
    """A planar part of uniform density: outer boundary plus holes, in the part's own frame.

    Attributes:
        name: short name (a built-in name or the ``name`` field of a part file).
        vertices: ``(N, 2)`` outer boundary in metres, counter-clockwise.
        holes: list of ``(M_i, 2)`` hole boundaries in metres, clockwise (every ring keeps
            the material on its left).
        description: one line for listings.

    Build one with :func:`feedsim.planar.make_part` (validates) or :func:`feedsim.planar.load_part`.
    """

    name: str
    vertices: np.ndarray
    holes: list[np.ndarray] = field(default_factory=list)
    description: str = ""

    @cached_property
    def _origin(self) -> np.ndarray:
        """Reference point for the moment sums (bounding-box centre): avoids cancellation for
        parts far from their frame's origin."""
        return 0.5 * (self.vertices.min(axis=0) + self.vertices.max(axis=0))

    @cached_property
    def area_m2(self) -> float:
        """Area (m^2): the outer boundary's minus the holes'."""
        o = self._origin
        return signed_area(self.vertices - o) + sum(signed_area(h - o) for h in self.holes)

    @cached_property
    def centroid(self) -> np.ndarray:
        """Centre of area ``(2,)`` in metres, in the part's own frame."""
        o = self._origin
        s = _ring_first_moment(self.vertices - o) + sum((_ring_first_moment(h - o) for h in self.holes), np.zeros(2))
        return o + s / self.area_m2

    @property
    def rings(self) -> list[np.ndarray]:
        """Outer boundary followed by the holes, each ``(N_i, 2)``, material on the left."""
        return [self.vertices, *self.holes]

    @cached_property
    def radius_m(self) -> float:
        """Largest distance (m) from the centre of area to a vertex."""
        return float(max(np.max(np.hypot(*(r - self.centroid).T)) for r in self.rings))

    @cached_property
    def shapely(self) -> Polygon:
        """The part as a shapely polygon (part frame)."""
        return Polygon(self.vertices, [h[::-1] for h in self.holes])

    @cached_property
    def symmetry_order(self) -> int:
        """Rotational symmetry order k >= 1: the part maps onto itself under rotation by 2 pi / k.

        Tested with shapely: the symmetric difference with the rotated part (about the centre of
        area) must have area below 1e-9 of the part's.  Only k dividing the outer vertex count
        (collinear vertices removed) can qualify.
        """
        outer = _drop_collinear(self.vertices)
        n = len(outer)
        poly = self.shapely
        cx, cy = self.centroid
        for k in range(n, 1, -1):
            if n % k:
                continue
            rot = affinity.rotate(poly, 360.0 / k, origin=(cx, cy))
            if poly.symmetric_difference(rot).area <= 1e-9 * self.area_m2:
                return k
        return 1

    def rotated(self, theta: float) -> PlanarPart:
        """The part rotated by ``theta`` (rad, CCW) about its own frame's origin."""
        c, s = math.cos(theta), math.sin(theta)
        rot = np.array([[c, -s], [s, c]])
        return PlanarPart(self.name, self.vertices @ rot.T, [h @ rot.T for h in self.holes], self.description)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready summary for listings (SI units)."""
        return {
            "name": self.name,
            "kind": "planar",
            "description": self.description,
            "n_vertices": int(len(self.vertices)),
            "n_holes": len(self.holes),
            "area_m2": self.area_m2,
            "centroid": [float(c) for c in self.centroid],
            "symmetry_order": self.symmetry_order,
            "vertices": self.vertices.tolist(),
            "holes": [h.tolist() for h in self.holes],
        }


def _drop_collinear(ring: np.ndarray) -> np.ndarray:
    """``ring`` without vertices that lie on the segment joining their neighbours."""
    a, b, c = np.roll(ring, 1, axis=0), ring, np.roll(ring, -1, axis=0)
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - b[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - b[:, 0])
    scale = float(np.max(np.ptp(ring, axis=0)))
    keep = np.abs(cross) > 1e-12 * scale * scale
    return ring[keep] if keep.sum() >= 3 else ring


def make_part(
    name: str, vertices: Any, holes: Any = (), *, description: str = "", where: str = ""
) -> PlanarPart:
    """Validate and build a :class:`PlanarPart`.

    Args:
        name: the part's name.
        vertices: outer boundary, ``(N, 2)`` in metres, either orientation.
        holes: hole boundaries, each ``(M_i, 2)`` in metres, either orientation.
        description: one line for listings.
        where: prefix for error messages, e.g. ``"part file x.json"``.

    Raises:
        InputError: fewer than 3 vertices, non-finite numbers, zero area, self-intersection,
            holes outside or crossing the boundary or each other.
    """
    outer = as_ring(vertices, where=where)
    check_simple(outer, where=where)
    if signed_area(outer) < 0:
        outer = outer[::-1].copy()
    hole_rings = []
    for h, raw in enumerate(holes):
        ring = as_ring(raw, where=where, what=f"hole {h}")
        hole_rings.append(ring)
    check_holes(outer, hole_rings, where=where)
    hole_rings = [r[::-1].copy() if signed_area(r) > 0 else r for r in hole_rings]
    part = PlanarPart(name, outer, hole_rings, description)
    if part.area_m2 <= 1e-12 * float(np.max(np.ptp(outer, axis=0))) ** 2:
        raise InputError(f"{where + ': ' if where else ''}part has zero area")
    return part
