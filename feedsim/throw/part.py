"""The 1JAG part: convex hull, centre of mass, radius of gyration and per-edge geometry (§2).

Frames and units (metres, radians):

- **part frame**: the frame the part's vertices are written in.
- **hull vertices** ``hull`` ``(m, 2)``: the convex hull, counter-clockwise, relative to the
  centre of mass, written in the part frame, starting from the part's first hull vertex *as
  given* (the CLI contract's convention): edge ``E^i`` joins ``V^i`` and ``V^{i+1}``
  (``V^m = V^0``).
- **orientation** ``psi``: the part frame's CCW rotation from the world (``F``) axes.  The part
  rests on edge ``i`` when ``psi = psi_rest[i]``; then ``V^i`` is the left vertex of the edge
  and ``V^{i+1}`` the right one, and the rotated coordinates are the edge frame ``F^i`` of the
  paper (``u`` along +x, ``v`` opposite gravity, origin at the centre of mass).

Only the hull touches the flat arm, so a non-convex part (the bracket) is treated as its hull;
the mass properties (centre of mass, radius of gyration) are those of the real part (uniform
density, holes removed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from feedsim.errors import InputError


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def hull_indices(points: np.ndarray, *, tol: float = 1e-12) -> list[int]:
    """Indices of the strict convex hull of ``points`` ``(N, 2)``, CCW, collinear points dropped.

    The list starts at the hull vertex with the smallest index in ``points`` (the first hull
    vertex as given).  Andrew's monotone chain.
    """
    pts = np.asarray(points, dtype=float)
    scale = float(np.max(np.ptp(pts, axis=0))) or 1.0
    eps = tol * scale * scale
    order = sorted(range(len(pts)), key=lambda k: (pts[k, 0], pts[k, 1]))
    lower: list[int] = []
    for k in order:
        while len(lower) >= 2 and _cross(pts[lower[-2]], pts[lower[-1]], pts[k]) <= eps:
            lower.pop()
        lower.append(k)
    upper: list[int] = []
    for k in reversed(order):
        while len(upper) >= 2 and _cross(pts[upper[-2]], pts[upper[-1]], pts[k]) <= eps:
            upper.pop()
        upper.append(k)
    hull = lower[:-1] + upper[:-1]
    start = hull.index(min(hull))
    return hull[start:] + hull[:start]


def _ring_moments(ring: np.ndarray) -> tuple[float, np.ndarray, float]:
    """Signed area (m^2), first moment (m^3) and polar second moment about the origin (m^4)."""
    x, y = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    area = 0.5 * float(np.sum(cr))
    first = np.array([np.sum((x + xn) * cr), np.sum((y + yn) * cr)]) / 6.0
    polar = float(np.sum(cr * (x * x + x * xn + xn * xn + y * y + y * yn + yn * yn))) / 12.0
    return area, first, polar


def mass_properties(rings: list[np.ndarray]) -> tuple[np.ndarray, float]:
    """Centre of area ``(2,)`` m and radius of gyration about it (m) of a polygon with holes.

    ``rings``: the outer boundary CCW then holes CW (material on the left of every ring).
    Moments are summed about the bounding-box centre to avoid cancellation.
    """
    o = 0.5 * (rings[0].min(axis=0) + rings[0].max(axis=0))
    area, first, polar = 0.0, np.zeros(2), 0.0
    for ring in rings:
        a, f, p = _ring_moments(np.asarray(ring, dtype=float) - o)
        area, first, polar = area + a, first + f, polar + p
    c = first / area
    j_c = polar - area * float(c @ c)
    return o + c, math.sqrt(j_c / area)


@dataclass(frozen=True, eq=False)
class ThrowPart:
    """A planar part as the 1JAG sees it.

    Attributes:
        name: the part's name.
        vertices_given: ``(N, 2)`` boundary in the part frame, m, in the order given.
        com: ``(2,)`` centre of mass in the part frame, m.
        rho_m: radius of gyration about the centre of mass, m.
        hull: ``(m, 2)`` hull vertices relative to the centre of mass (part-frame axes), m,
            CCW from the first hull vertex as given.
        hull_source: ``(m,)`` index of each hull vertex in ``vertices_given``.
        description: one line.
    """

    name: str
    vertices_given: np.ndarray
    com: np.ndarray
    rho_m: float
    hull: np.ndarray
    hull_source: np.ndarray
    description: str = ""

    # -- per-edge geometry (arrays of length m) ------------------------------------------------
    @property
    def n_edges(self) -> int:
        """Number of hull edges m."""
        return int(len(self.hull))

    @cached_property
    def edge_angle(self) -> np.ndarray:
        """``(m,)`` direction of ``V^{i+1} - V^i`` in the part frame, rad CCW from +x."""
        e = np.roll(self.hull, -1, axis=0) - self.hull
        return np.arctan2(e[:, 1], e[:, 0])

    @cached_property
    def psi_rest(self) -> np.ndarray:
        """``(m,)`` orientation (rad) at which edge i lies flat on the arm, facing down."""
        return -self.edge_angle

    @cached_property
    def edge_frames(self) -> np.ndarray:
        """``(m edges, m vertices, 2)`` hull vertices in every edge frame ``F^i``, m."""
        out = []
        for a in self.psi_rest:
            c, s = math.cos(a), math.sin(a)
            out.append(self.hull @ np.array([[c, -s], [s, c]]).T)
        return np.stack(out)

    def edge_frame(self, i: int) -> np.ndarray:
        """``(m, 2)`` hull vertices in the edge frame ``F^i`` (rest on edge i), m."""
        return self.edge_frames[i]

    @cached_property
    def u_l(self) -> np.ndarray:
        """``(m,)`` u coordinate of the left vertex ``V^i`` of each edge in ``F^i``, m."""
        return np.array([self.edge_frames[i, i, 0] for i in range(self.n_edges)])

    @cached_property
    def u_r(self) -> np.ndarray:
        """``(m,)`` u coordinate of the right vertex ``V^{i+1}`` of each edge in ``F^i``, m."""
        m = self.n_edges
        return np.array([self.edge_frames[i, (i + 1) % m, 0] for i in range(m)])

    @cached_property
    def d(self) -> np.ndarray:
        """``(m,)`` height d^i of the centre of mass above edge i when resting on it, m."""
        return np.array([-self.edge_frames[i, i, 1] for i in range(self.n_edges)])

    @cached_property
    def stable(self) -> np.ndarray:
        """``(m,)`` bool: edge i is stable (``u_l^i < 0 < u_r^i``)."""
        return (self.u_l < 0.0) & (self.u_r > 0.0)

    @cached_property
    def stable_edges(self) -> list[int]:
        """Indices of the stable edges, ascending (the set S)."""
        return [int(i) for i in np.flatnonzero(self.stable)]

    @cached_property
    def radius_m(self) -> float:
        """Part radius r: distance from the centre of mass to the farthest vertex, m."""
        return float(np.max(np.hypot(self.hull[:, 0], self.hull[:, 1])))

    @cached_property
    def d_min(self) -> float:
        """Smallest d^i over the stable edges, m."""
        return float(np.min(self.d[self.stable]))

    def check_edge(self, i: int, *, need_stable: bool = True) -> int:
        """Validate an edge index (``InputError`` if out of range or, optionally, unstable)."""
        if not isinstance(i, (int, np.integer)) or not 0 <= int(i) < self.n_edges:
            raise InputError(f"part {self.name}: edge {i} out of range (edges 0..{self.n_edges - 1})")
        if need_stable and not self.stable[int(i)]:
            raise InputError(
                f"part {self.name}: edge {i} is unstable (stable edges: {', '.join(map(str, self.stable_edges))})"
            )
        return int(i)

    def describe(self) -> dict[str, Any]:
        """JSON-ready per-edge table (SI units)."""
        return {
            "part": self.name,
            "rho_m": self.rho_m,
            "radius_m": self.radius_m,
            "com": self.com.tolist(),
            "edges": [
                {
                    "edge": i,
                    "d": float(self.d[i]),
                    "u_l": float(self.u_l[i]),
                    "u_r": float(self.u_r[i]),
                    "stable": bool(self.stable[i]),
                }
                for i in range(self.n_edges)
            ],
        }


def throw_part(name: str, vertices: Any, holes: Any = (), *, description: str = "") -> ThrowPart:
    """Build a :class:`ThrowPart` from a boundary in the order given (either orientation).

    Args:
        vertices: ``(N, 2)`` outer boundary, m, in the order given (sets the edge numbering).
        holes: hole rings, m (any orientation); they change only the mass properties.

    Raises:
        InputError: fewer than 3 hull vertices or zero area.
    """
    given = np.asarray(vertices, dtype=float)
    if given.ndim != 2 or given.shape[1] != 2 or len(given) < 3 or not np.all(np.isfinite(given)):
        raise InputError(f"part {name}: need at least 3 finite (x, y) vertices")
    outer = given if _ring_moments(given)[0] > 0 else given[::-1]
    rings = [outer]
    for h in holes:
        ring = np.asarray(h, dtype=float)
        rings.append(ring if _ring_moments(ring)[0] < 0 else ring[::-1])
    if _ring_moments(outer)[0] <= 1e-12 * float(np.max(np.ptp(outer, axis=0))) ** 2:
        raise InputError(f"part {name}: zero area")
    com, rho = mass_properties(rings)
    idx = hull_indices(given)
    if len(idx) < 3:
        raise InputError(f"part {name}: convex hull is degenerate")
    hull = given[idx] - com
    return ThrowPart(name, given, com, rho, hull, np.array(idx), description)


def from_planar(part: Any, vertices_given: Any | None = None) -> ThrowPart:
    """A :class:`ThrowPart` from a :class:`feedsim.planar.PlanarPart`.

    ``vertices_given``: the boundary in the order the user wrote it (part files may be
    clockwise, and ``make_part`` stores them CCW); defaults to ``part.vertices``.
    """
    given = part.vertices if vertices_given is None else vertices_given
    return throw_part(part.name, given, part.holes, description=part.description)


def load_throw_part(spec: str) -> ThrowPart:
    """A built-in planar part or a JSON part file, numbered from its first hull vertex as given."""
    import json
    from pathlib import Path

    from feedsim.planar import builtin_names, load_part

    part = load_part(spec)  # validates (InputError on any problem)
    given = None
    if spec not in builtin_names():
        given = json.loads(Path(spec).read_text(encoding="utf-8"))["vertices"]
    return from_planar(part, given)
