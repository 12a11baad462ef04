"""Net force and moment of a force-density field over a planar part (source paper eqs. 1-2).

    f_P = integral_P f dA,        M_P = integral_P (r - c) x f dA   (z component, CCW > 0)

Two exact methods, both for piecewise-constant fields (a unit squeeze field is constant on each
side of its line):

- :func:`halfplane_moments` / :func:`squeeze_wrench`: vectorised over many footprints at once,
  by Green's theorem on the boundary edges clipped to a half-plane.  In the line's own frame
  (s along the line, u along its normal, the half-plane u >= 0) the integrands are chosen so
  that the cut along u = 0 contributes nothing: ``A = oint s du``, ``S_s = oint s^2/2 du``,
  ``S_u = -oint u^2/2 ds``.  Only the clipped boundary edges are summed (holes are rings with
  the material on the left).  This is the kernel the MuJoCo field hook and the first-order
  simulator use.
- :func:`piecewise_wrench`: any piecewise-constant field given as ``(region, vector)`` pairs,
  by shapely polygon clipping (area and centroid of ``part & region``).  The reference the
  tests compare the fast kernel against.

Poses: a part at pose ``(x, y, theta)`` has its centre of area at ``(x, y)`` (m, world/plate
frame) and is rotated by ``theta`` (rad, CCW) from its own frame.  Moments are about the
centre of area.  Units: the field is a force density (N/m^2), so forces are in N and moments
in N m; with a unit field (1 N/m^2) they are the areas (m^2) and first moments (m^3).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from feedsim.planar import PlanarPart
from feedsim.sim.force_fields import Footprints


def footprints_of(parts: Sequence[PlanarPart], names: Sequence[str] | None = None) -> Footprints:
    """:class:`~feedsim.sim.force_fields.Footprints` of planar parts, each in its own frame."""
    names = [f"p{i}" for i in range(len(parts))] if names is None else list(names)
    return Footprints.from_rings(names, [p.rings for p in parts])


def tiled(fp: Footprints, count: int) -> Footprints:
    """``fp`` (one or more footprints) repeated ``count`` times: for many poses of the same parts."""
    n = fp.count
    e = len(fp.owner)
    owner = (np.arange(count)[:, None] * n + fp.owner[None, :]).ravel()
    return Footprints(
        names=tuple(f"{nm}#{k}" for k in range(count) for nm in fp.names),
        p0=np.tile(fp.p0, (count, 1)),
        p1=np.tile(fp.p1, (count, 1)),
        owner=owner.reshape(count * e),
        area=np.tile(fp.area, count),
        polar=np.tile(fp.polar, count),
        centre=np.tile(fp.centre, (count, 1)),
    )


def footprint_moments(p0: np.ndarray, p1: np.ndarray, owner: np.ndarray, centres: np.ndarray):
    """Area ``(n,)`` m^2 and first moment about ``centres`` ``(n, 2)`` m^3 of each whole footprint."""
    n = len(centres)
    q0 = p0 - centres[owner]
    q1 = p1 - centres[owner]
    cr = q0[:, 0] * q1[:, 1] - q1[:, 0] * q0[:, 1]
    area = np.bincount(owner, 0.5 * cr, n)
    sx = np.bincount(owner, (q0[:, 0] + q1[:, 0]) * cr, n) / 6.0
    sy = np.bincount(owner, (q0[:, 1] + q1[:, 1]) * cr, n) / 6.0
    return area, np.stack([sx, sy], axis=1)


def halfplane_moments(
    p0: np.ndarray,
    p1: np.ndarray,
    owner: np.ndarray,
    centres: np.ndarray,
    point: np.ndarray,
    normal: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Area and first moment of each footprint's part on the side ``normal . (r - point) > 0``.

    Args:
        p0, p1: ``(E, 2)`` directed boundary edges, m (material on the left).
        owner: ``(E,)`` footprint index of each edge.
        centres: ``(n, 2)`` reference points (the centres of area), m.
        point: ``(2,)`` a point on the line, m, or ``(n, 2)``: one line per footprint.
        normal: ``(2,)`` unit normal of the line (pointing into the half-plane), or ``(n, 2)``.

    Returns:
        ``(area (n,) m^2, first moment about centres (n, 2) m^3)``, exact up to rounding.
    """
    n = len(centres)
    point = np.asarray(point, dtype=float)
    normal = np.asarray(normal, dtype=float)
    if normal.ndim == 2:  # one line per footprint
        nxf, nyf = normal[:, 0], normal[:, 1]
        d = (centres[:, 0] - point[:, 0]) * nxf + (centres[:, 1] - point[:, 1]) * nyf
        nx, ny = nxf[owner], nyf[owner]
    else:
        nxf, nyf = float(normal[0]), float(normal[1])
        nx, ny = nxf, nyf
        d = (centres[:, 0] - point[0]) * nx + (centres[:, 1] - point[1]) * ny  # signed distance of centres
    tx, ty = ny, -nx  # line direction with (t, n) right-handed: s along t, u along n
    c = centres[owner]
    dd = d[owner]
    q0x, q0y = p0[:, 0] - c[:, 0], p0[:, 1] - c[:, 1]
    q1x, q1y = p1[:, 0] - c[:, 0], p1[:, 1] - c[:, 1]
    s0 = q0x * tx + q0y * ty
    s1 = q1x * tx + q1y * ty
    u0 = q0x * nx + q0y * ny + dd
    u1 = q1x * nx + q1y * ny + dd
    area, m_s, m_u = _clip_sums(s0, u0, s1, u1, owner, n)
    # back to the centred x, y frame: r - c = s t + (u - d) n
    m_u -= d * area
    sx = m_s * nyf + m_u * nxf
    sy = -m_s * nxf + m_u * nyf
    return area, np.stack([sx, sy], axis=1)


def squeeze_wrench(
    p0: np.ndarray,
    p1: np.ndarray,
    owner: np.ndarray,
    centres: np.ndarray,
    point: np.ndarray,
    normal: np.ndarray,
    magnitude: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Wrench of the squeeze field ``f = -magnitude sign(normal . (r - point)) normal`` on footprints.

    ``point``, ``normal`` (and ``magnitude``) may be given per footprint (``(n, 2)``, ``(n,)``).

    Returns ``(force (n, 2), moment (n,))`` (N and N m for ``magnitude`` in N/m^2), moment
    about ``centres``.  The field points toward the line from both sides (Definition 1).
    """
    a_pos, s_pos = halfplane_moments(p0, p1, owner, centres, point, normal)
    a_all, s_all = footprint_moments(p0, p1, owner, centres)
    nvec = np.broadcast_to(np.asarray(normal, dtype=float), (len(centres), 2))
    mag = np.asarray(magnitude, dtype=float)
    # positive side pushed along -n, negative side along +n
    force = (mag * (a_all - 2.0 * a_pos))[:, None] * nvec
    s = s_all - 2.0 * s_pos
    moment = mag * (s[:, 0] * nvec[:, 1] - s[:, 1] * nvec[:, 0])
    return force, moment


def squeeze_wrench_at_poses(
    fp: Footprints,
    poses: np.ndarray,
    point: np.ndarray,
    normal: np.ndarray,
    magnitude: float | np.ndarray = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`squeeze_wrench` on footprints at ``poses`` ``(n, 3)`` (centre of area x, y; theta),
    computed in each body's frame: the line is turned into the body frame instead of the
    boundary being turned into the world, so the edges are never moved (the fast path of the
    first-order simulator and the MuJoCo hook).  Same result as placing the footprints.
    ``point``, ``normal``, ``magnitude`` as in :func:`squeeze_wrench` (one, or one per footprint).
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    n = len(poses)
    if len(fp.owner) <= SMALL_EDGES and np.ndim(normal) == 1 and np.ndim(magnitude) == 0:
        return squeeze_wrench_small(fp, poses, point, normal, magnitude)
    nw = np.broadcast_to(np.asarray(normal, dtype=float), (n, 2))
    pt = np.broadcast_to(np.asarray(point, dtype=float), (n, 2))
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    # body-frame normal R(theta)^T n and signed distance of the centre from the line
    nbx = c * nw[:, 0] + s * nw[:, 1]
    nby = -s * nw[:, 0] + c * nw[:, 1]
    d = (poses[:, 0] - pt[:, 0]) * nw[:, 0] + (poses[:, 1] - pt[:, 1]) * nw[:, 1]
    owner = fp.owner
    ex, ey = nbx[owner], nby[owner]
    x0, y0, x1, y1 = fp.p0[:, 0], fp.p0[:, 1], fp.p1[:, 0], fp.p1[:, 1]
    s0 = x0 * ey - y0 * ex  # s = t_b . b with t_b = (n_by, -n_bx)
    s1 = x1 * ey - y1 * ex
    dd = d[owner]
    u0 = x0 * ex + y0 * ey + dd
    u1 = x1 * ex + y1 * ey + dd
    area, m_s, m_u = _clip_sums(s0, u0, s1, u1, owner, n)
    m_u -= d * area
    # first moment of the positive side about the centre, world frame: t m_s + n m_u
    spx = m_s * nw[:, 1] + m_u * nw[:, 0]
    spy = -m_s * nw[:, 0] + m_u * nw[:, 1]
    mag = np.asarray(magnitude, dtype=float)
    # the whole footprint's first moment about its own centre of area is zero
    force = (mag * (fp.area - 2.0 * area))[:, None] * nw
    moment = mag * (-2.0) * (spx * nw[:, 1] - spy * nw[:, 0])
    return force, moment


SMALL_EDGES = 96  # up to this many edges in total, the scalar (pure-Python) kernel is faster than numpy's


def squeeze_wrench_small(
    fp: Footprints,
    poses: np.ndarray,
    point: Sequence[float] | Sequence[Sequence[float]],
    normal: Sequence[float] | Sequence[Sequence[float]],
    magnitude: float | Sequence[float] = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`squeeze_wrench_at_poses` for few edges, in scalar Python (the same formulas, term by
    term): per call it costs microseconds where numpy's per-operation overhead costs hundreds (the
    MuJoCo field hook evaluates it on a handful of parts every few steps).  Several lines
    (``point``, ``normal`` of shape ``(L, 2)``, ``magnitude`` ``(L,)``) give their superposition."""
    pts = np.asarray(point, dtype=float).reshape(-1, 2).tolist()
    nrm = np.asarray(normal, dtype=float).reshape(-1, 2).tolist()
    mags = np.broadcast_to(np.asarray(magnitude, dtype=float), (len(nrm),)).tolist()
    lines = [(p[0], p[1], q[0], q[1], m) for p, q, m in zip(pts, nrm, mags, strict=True)]
    n = len(poses)
    out = squeeze_wrench_lists(fp, poses.tolist(), lines)
    arr = np.array(out, dtype=float).reshape(n, 3)
    return arr[:, :2].copy(), arr[:, 2].copy()


def squeeze_wrench_lists(
    fp: Footprints, poses: list, lines: list[tuple[float, float, float, float, float]]
) -> list[tuple[float, float, float]]:
    """The scalar kernel: ``poses`` ``[(x, y, theta), ...]``, ``lines`` ``[(px, py, nx, ny, magnitude)]``
    (their superposition) -> ``[(fx, fy, moment), ...]``, plain Python floats (no numpy at all)."""
    geo = fp.small_edges()
    fa = fp.small_areas()
    n = len(poses)
    fx = [0.0] * n
    fy = [0.0] * n
    mo = [0.0] * n
    trig = [(math.cos(q[2]), math.sin(q[2]), q[0], q[1]) for q in poses]
    for px, py, nx, ny, mag in lines:
        area = [0.0] * n
        ms = [0.0] * n
        mu = [0.0] * n
        frame = [(c * nx + s * ny, -s * nx + c * ny, (x - px) * nx + (y - py) * ny) for c, s, x, y in trig]
        for k, x0, y0, x1, y1 in geo:
            ex, ey, d = frame[k]
            u0 = x0 * ex + y0 * ey + d
            u1 = x1 * ex + y1 * ey + d
            if u0 < 0 and u1 < 0:
                continue
            s0 = x0 * ey - y0 * ex
            s1 = x1 * ey - y1 * ex
            if u0 < 0:  # enters the half-plane
                s0 = s0 + u0 / (u0 - u1) * (s1 - s0)
                u0 = 0.0
            elif u1 < 0:  # leaves it
                s1 = s0 + u0 / (u0 - u1) * (s1 - s0)
                u1 = 0.0
            du = u1 - u0
            area[k] += 0.5 * (s0 + s1) * du
            ms[k] += du * (s0 * s0 + s0 * s1 + s1 * s1)
            mu[k] -= (s1 - s0) * (u0 * u0 + u0 * u1 + u1 * u1)
        for k in range(n):
            a = area[k]
            m_s = ms[k] / 6.0
            m_u = mu[k] / 6.0 - frame[k][2] * a
            spx = m_s * ny + m_u * nx
            spy = -m_s * nx + m_u * ny
            f = mag * (fa[k] - 2.0 * a)
            fx[k] += f * nx
            fy[k] += f * ny
            mo[k] += -2.0 * mag * (spx * ny - spy * nx)
    return list(zip(fx, fy, mo, strict=True))


def _clip_sums(s0, u0, s1, u1, owner, n):
    """Green's-theorem sums over edges clipped to u >= 0: (area, integral s dA, integral u dA)."""
    in0 = u0 >= 0
    in1 = u1 >= 0
    cross = in0 != in1
    t = np.divide(u0, u0 - u1, out=np.zeros_like(u0), where=cross)
    sq = s0 + t * (s1 - s0)
    keep = in0 | in1
    ss = np.where(in0, s0, sq) * keep
    se = np.where(in1, s1, sq) * keep
    us = np.where(in0, u0, 0.0)
    ue = np.where(in1, u1, 0.0)
    du = ue - us
    area = np.bincount(owner, 0.5 * (ss + se) * du, n)
    m_s = np.bincount(owner, du * (ss * ss + ss * se + se * se), n) / 6.0
    m_u = -np.bincount(owner, (se - ss) * (us * us + us * ue + ue * ue), n) / 6.0
    return area, m_s, m_u


def place(fp: Footprints, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World edges of footprints at ``poses`` ``(n, 3)`` = (x, y of the centre of area, theta).

    Returns ``(p0, p1, centres)``.
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    p0, p1 = fp.placed(poses[:, :2], poses[:, 2])
    return p0, p1, poses[:, :2]


def placed_polygon(part: PlanarPart, pose: Sequence[float]) -> Polygon:
    """The part as a shapely polygon at ``pose`` = (x, y of its centre of area, theta)."""
    x, y, th = (float(v) for v in pose)
    c, s = np.cos(th), np.sin(th)
    rot = np.array([[c, -s], [s, c]])
    cen = np.asarray(part.centroid, dtype=float)
    rings = [(np.asarray(r, float) - cen) @ rot.T + [x, y] for r in part.rings]
    return Polygon(rings[0], rings[1:])


def piecewise_wrench(
    polygon: BaseGeometry,
    centre: Sequence[float],
    regions: Sequence[tuple[BaseGeometry, Sequence[float]]],
) -> tuple[np.ndarray, float]:
    """Exact wrench of a piecewise-constant field on a polygon, by shapely clipping.

    Args:
        polygon: the part in the world (holes allowed), m.
        centre: point the moment is taken about (the centre of area), m.
        regions: ``(region, vector)`` pairs: the field equals ``vector`` (N/m^2) on ``region``;
            regions should not overlap (overlaps are counted once per region, i.e. summed).

    Returns:
        ``(force (2,) N, moment N m)``.
    """
    c = np.asarray(centre, dtype=float)
    force = np.zeros(2)
    moment = 0.0
    for region, vec in regions:
        piece = polygon.intersection(region)
        a = piece.area
        if a <= 0:
            continue
        v = np.asarray(vec, dtype=float)
        r = np.array(piece.centroid.coords[0]) - c
        force += a * v
        moment += a * (r[0] * v[1] - r[1] * v[0])
    return force, float(moment)
