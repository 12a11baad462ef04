"""Checks on planar part geometry, raising :class:`InputError` with one-line messages.

Every check names what is wrong and where (vertex and hole indices are 0-based, in
the order the vertices were given).  ``where`` is a prefix such as ``"part file x.json"``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LinearRing, Polygon

from feedsim.errors import InputError
from feedsim.planar.limits import MAX_VERTICES, check_vertex_count


def _prefix(where: str) -> str:
    return f"{where}: " if where else ""


def as_ring(raw: Any, *, where: str = "", what: str = "polygon") -> np.ndarray:
    """Parse ``raw`` (a sequence of ``[x, y]`` pairs, metres) into an ``(N, 2)`` float array.

    Raises :class:`InputError` for non-numeric or non-finite coordinates and fewer than 3 vertices.
    """
    pre = _prefix(where)
    if not isinstance(raw, (Sequence, np.ndarray)) or isinstance(raw, (str, bytes)):
        raise InputError(f"{pre}{what} must be a list of [x, y] vertices")
    if len(raw) > MAX_VERTICES:
        check_vertex_count(len(raw), MAX_VERTICES, where=f"{pre}{what}".rstrip(": "))
    pts = []
    for i, p in enumerate(raw):
        if (
            not isinstance(p, (Sequence, np.ndarray))
            or isinstance(p, (str, bytes))
            or len(p) != 2
            or not all(isinstance(c, (int, float, np.integer, np.floating)) and not isinstance(c, bool) for c in p)
        ):
            raise InputError(f"{pre}{what} vertex {i}: expected [x, y] numbers, got {p!r}")
        x, y = float(p[0]), float(p[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InputError(f"{pre}{what} vertex {i} has a non-finite coordinate ({p[0]!r}, {p[1]!r})")
        pts.append((x, y))
    if len(pts) < 3:
        raise InputError(f"{pre}{what} needs at least 3 vertices, got {len(pts)}")
    return np.asarray(pts, dtype=float)


def signed_area(ring: np.ndarray) -> float:
    """Shoelace signed area (m^2) of a closed ring ``(N, 2)``; positive when counter-clockwise."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _segments_intersect(p: np.ndarray, q: np.ndarray, r: np.ndarray, s: np.ndarray, tol: float) -> np.ndarray:
    """Whether closed segments ``p-q`` and ``r-s`` (arrays ``(..., 2)``) touch or cross (with ``tol``)."""

    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    def on_seg(a, b, c, o):
        return (
            (np.abs(o) <= tol)
            & (np.minimum(a[..., 0], b[..., 0]) - tol <= c[..., 0])
            & (c[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + tol)
            & (np.minimum(a[..., 1], b[..., 1]) - tol <= c[..., 1])
            & (c[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + tol)
        )

    o1, o2, o3, o4 = orient(p, q, r), orient(p, q, s), orient(r, s, p), orient(r, s, q)
    proper = (((o1 > tol) & (o2 < -tol)) | ((o1 < -tol) & (o2 > tol))) & (
        ((o3 > tol) & (o4 < -tol)) | ((o3 < -tol) & (o4 > tol))
    )
    return proper | on_seg(p, q, r, o1) | on_seg(p, q, s, o2) | on_seg(r, s, p, o3) | on_seg(r, s, q, o4)


def _all_on_one_line(ring: np.ndarray, scale: float) -> bool:
    """Whether every vertex lies on one line (O(n)): measured against the vertex farthest from vertex 0."""
    d = ring - ring[0]
    far = d[int(np.argmax(np.einsum("ij,ij->i", d, d)))]
    cross = np.abs(far[0] * d[:, 1] - far[1] * d[:, 0])
    return bool(np.max(cross) <= 1e-12 * scale * scale)


def _first_crossing(ring: np.ndarray, nxt: np.ndarray, tol: float) -> tuple[int, int] | None:
    """The first pair (i, j), i < j, in lexicographic order, of non-adjacent edges that touch or cross.

    Candidate pairs come from an R-tree of the edges' bounding boxes (shapely's STRtree, GEOS),
    queried for a block of edges at a time, so time and memory grow like n log n plus the
    number of candidate pairs in one block, never like n^2.
    """
    n = len(ring)
    segments = shapely.linestrings(np.stack([ring, nxt], axis=1))
    tree = shapely.STRtree(segments)
    lo = np.minimum(ring, nxt) - tol
    hi = np.maximum(ring, nxt) + tol
    boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    block = 256
    for start in range(0, n, block):
        idx = np.arange(start, min(start + block, n))
        q, j = tree.query(boxes[idx], predicate="intersects")
        i = idx[q]
        keep = (j > i + 1) & ~((i == 0) & (j == n - 1))  # adjacent edges share a vertex: checked as folds
        i, j = i[keep], j[keep]
        if i.size == 0:
            continue
        hit = _segments_intersect(ring[i], nxt[i], ring[j], nxt[j], tol)
        if hit.any():
            order = np.lexsort((j[hit], i[hit]))
            k = int(order[0])
            return int(i[hit][k]), int(j[hit][k])
    return None


def check_simple(ring: np.ndarray, *, where: str = "", what: str = "polygon") -> None:
    """Raise unless ``ring`` ``(N, 2)`` is a simple polygon of non-zero area.

    Reports repeated vertices, zero area and the first self-intersection, naming the
    vertex that starts the later of the two offending edges.  Cost O(n log n) (GEOS's
    ``is_simple``; an R-tree of the edges to locate a crossing), memory O(n).
    """
    pre = _prefix(where)
    n = len(ring)
    scale = float(np.max(np.ptp(ring, axis=0)))
    if scale == 0.0:
        raise InputError(f"{pre}{what} has zero area (all vertices coincide)")
    nxt = np.roll(ring, -1, axis=0)
    edge_len = np.hypot(*(nxt - ring).T)
    short = np.nonzero(edge_len <= 1e-12 * scale)[0]
    if short.size:
        i = int(short[0])
        raise InputError(f"{pre}{what} has a repeated vertex {(i + 1) % n} (same as vertex {i})")
    if _all_on_one_line(ring, scale):
        raise InputError(f"{pre}{what} has zero area (all vertices on one line)")
    if LinearRing(ring).is_simple:
        if abs(signed_area(ring)) <= 1e-12 * scale * scale:
            raise InputError(f"{pre}{what} has zero area")
        return
    tol = 1e-12 * scale * scale
    # adjacent edges may only share their common vertex: check they do not overlap (fold back)
    a, b, c = np.roll(ring, 1, axis=0), ring, nxt
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - b[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - b[:, 0])
    dot = (b[:, 0] - a[:, 0]) * (c[:, 0] - b[:, 0]) + (b[:, 1] - a[:, 1]) * (c[:, 1] - b[:, 1])
    folds = np.nonzero((np.abs(cross) <= tol) & (dot < 0))[0]
    first_fold = int(folds[0]) if folds.size else None
    crossing = _first_crossing(ring, nxt, tol)
    if crossing is not None:
        i, j = crossing
        if first_fold is None or j < first_fold:
            raise InputError(
                f"{pre}{what} is self-intersecting at vertex {j} (edge {i}-{(i + 1) % n} meets edge {j}-{(j + 1) % n})"
            )
    if first_fold is not None:
        raise InputError(f"{pre}{what} is self-intersecting at vertex {first_fold} (its edges fold back)")
    raise InputError(f"{pre}{what} is self-intersecting")


def check_holes(outer: np.ndarray, holes: list[np.ndarray], *, where: str = "") -> None:
    """Raise unless every hole is simple, strictly inside ``outer`` and apart from the other holes.

    Strict containment and disjoint holes keep the part's interior connected.
    """
    pre = _prefix(where)
    outer_poly = Polygon(outer)
    outer_ring = LinearRing(outer)
    polys = []
    for h, hole in enumerate(holes):
        check_simple(hole, where=where, what=f"hole {h}")
        hp = Polygon(hole)
        if hp.exterior.intersects(outer_ring):
            raise InputError(f"{pre}hole {h} crosses or touches the outer boundary")
        if not hp.within(outer_poly):
            raise InputError(f"{pre}hole {h} lies outside the outer boundary")
        polys.append(hp)
    if len(polys) > 1:
        # R-tree of the holes (not all pairs): report the first hole h meeting an earlier hole g.
        a, b = shapely.STRtree(polys).query(polys, predicate="intersects")
        keep = a > b
        if keep.any():
            h_idx, g_idx = a[keep], b[keep]
            k = int(np.lexsort((g_idx, h_idx))[0])
            raise InputError(f"{pre}holes {int(g_idx[k])} and {int(h_idx[k])} overlap or touch")
