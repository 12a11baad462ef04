"""Geometry of the helical bowl: the track as a solid helical ramp along the bowl wall with a V-trap
pit, as exact convex collision pieces and as one visual mesh (trimesh; the trap cut by a manifold3d
boolean).  Pure: no MuJoCo.

Bowl frame: z up, the bowl axis on z, the bottom surface at z = 0, the wall's inner face at radius R.
Angles theta count counter-clockwise seen from above, parts climb in +theta.  The track surface at
(r, theta) (R - width <= r <= R, 0 <= theta <= 2 pi turns) is z = pitch theta / (2 pi) + (R - r) tan(tilt):
it rises along the helix and tilts down towards the wall.  Below the surface the ramp is solid down to
the bottom, so that nothing wedges under it; the V-trap is a pit through the ramp that opens to the
bowl's centre.  Track frame at angle theta_0 (the design tools' frame, at the wall): x = R (theta -
theta_0) along the wall, y = R - r inwards, z up (right-handed: tangent x inward = up).

Collision: the ramp is cut into angular segments of ``seg_rad``; each segment, clipped by the trap's
half-planes {psi <= alpha} and {psi >= beta} (developed coordinates x, y), is convex up to the
helicoid's twist over one segment (< 1 um for 3-degree segments at R = 0.2 m), so the convex hulls
are an exact decomposition by construction (coacd's concavity tolerance, 1-5 % of the bowl's size,
would put the track surface millimetres off).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely.geometry as sg
import trimesh

from feedsim.bowl.track import BowlTrack

EXIT_GAP_RAD = float(np.deg2rad(10.0))  # the ramp ends this short of a full turn: the outfeed
SOLID_MAX_M = 0.025  # the ramp is solid to the bottom up to this height, then a shelf (parts pass under)
SHELF_DEPTH_M = 0.005  # thickness of the shelf part of the track


def ramp_end(track: BowlTrack) -> float:
    """Angle where the ramp ends (its top, the outfeed), radians."""
    return 2 * np.pi * track.turns - EXIT_GAP_RAD


@dataclass(frozen=True)
class HelixTrap:
    """A V-trap on the helix: apex on the wall at angle ``theta_rad``; alpha, beta as in the track frame."""

    theta_rad: float
    alpha: float
    beta: float


TILT_IN_RAD = float(np.deg2rad(20.0))  # the tilt grows from 0 at the foot of the ramp (flush with the bottom)


def surface_z(track: BowlTrack, r: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Track surface height (m) at radius ``r`` and angle ``theta``."""
    th = np.asarray(theta, dtype=float)
    tilt = np.tan(track.tilt_rad) * np.clip(th / TILT_IN_RAD, 0.0, 1.0)
    return track.pitch_m * th / (2 * np.pi) + (track.radius_m - np.asarray(r)) * tilt


def developed_to_polar(track: BowlTrack, xy: np.ndarray, theta0: float) -> tuple[np.ndarray, np.ndarray]:
    """Track-frame (x, y) at angle ``theta0`` -> (r, theta)."""
    xy = np.asarray(xy, float)
    return track.radius_m - xy[..., 1], theta0 + xy[..., 0] / track.radius_m


def polar_to_world(r: np.ndarray, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.stack([r * np.cos(theta), r * np.sin(theta), z], axis=-1)


def track_frame(track: BowlTrack, theta: float) -> tuple[np.ndarray, np.ndarray]:
    """(origin (3,), rotation (3, 3) track frame -> bowl frame) at the wall, angle ``theta``, on the
    track surface; columns: tangent (+x), inward (+y), the surface normal (+z, tilted and sloped)."""
    R = track.radius_m
    o = polar_to_world(np.array(R), np.array(theta), surface_z(track, np.array(R), np.array(theta)))
    t = np.array([-np.sin(theta), np.cos(theta), 0.0])
    n_in = np.array([-np.cos(theta), -np.sin(theta), 0.0])
    # surface tangent vectors: along the helix at the wall, and inward (rising by the tilt)
    ex = t * R + np.array([0.0, 0.0, track.pitch_m / (2 * np.pi)])
    ex /= np.linalg.norm(ex)
    ey = n_in + np.array([0.0, 0.0, np.tan(track.tilt_rad)])
    ey -= ex * np.dot(ey, ex)
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    return o, np.c_[ex, ey, ez]


def _segment_polys(track: BowlTrack, t0: float, t1: float, trap: HelixTrap | None) -> list[np.ndarray]:
    """The segment [t0, t1] of the ramp's plan as polygons in the trap's developed coordinates
    (or in plain (x, y) of theta = t0 without a trap), each convex."""
    R, W = track.radius_m, track.width_m
    th0 = trap.theta_rad if trap is not None else t0
    quad = sg.Polygon([(R * (t0 - th0), 0.0), (R * (t1 - th0), 0.0), (R * (t1 - th0), W), (R * (t0 - th0), W)])
    if trap is None:
        return [np.asarray(quad.exterior.coords)[:-1]]
    # {psi <= alpha} = {x <= -y cot(alpha)} and {psi >= beta} = {x >= -y cot(beta)} (apex at the origin)
    ca, cb, B = 1.0 / np.tan(trap.alpha), 1.0 / np.tan(trap.beta), 10.0
    left = sg.Polygon([(-B, -1.0), (ca, -1.0), (-ca, 1.0), (-B, 1.0)])
    right = sg.Polygon([(cb, -1.0), (B, -1.0), (B, 1.0), (-cb, 1.0)])
    out = []
    for half in (left, right):
        g = quad.intersection(half)
        if g.area > 1e-10:
            out.append(np.asarray(g.exterior.coords)[:-1])
    return out


def ramp_pieces(
    track: BowlTrack, trap: HelixTrap | None = None, *, seg_rad: float = np.deg2rad(3.0), theta_end: float | None = None
) -> list[np.ndarray]:
    """Convex collision pieces of the solid ramp, each (k, 3) vertices in the bowl frame (m).

    The ramp runs from theta = 0 to ``theta_end`` (default 2 pi turns), from the bottom (z = 0; the
    first ``seg_rad`` dips 1 mm below it) up to the track surface.
    """
    end = ramp_end(track) if theta_end is None else theta_end
    edges = np.arange(0.0, end + 1e-12, seg_rad)
    if edges[-1] < end - 1e-9:
        edges = np.append(edges, end)
    pieces = []
    th0 = trap.theta_rad if trap is not None else None
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        for poly in _segment_polys(track, t0, t1, trap):
            r, th = developed_to_polar(track, poly, th0 if th0 is not None else t0)
            # densify along theta is unnecessary within one segment; top follows the surface
            zs = surface_z(track, r, th)
            zb = -0.001 if float(np.min(zs)) <= SOLID_MAX_M else float(np.min(zs)) - SHELF_DEPTH_M
            top = polar_to_world(r, th, zs)
            bot = polar_to_world(r, th, np.full_like(r, zb))
            pieces.append(np.vstack([top, bot]))
    return pieces


def wall_pieces(track: BowlTrack, *, seg_rad: float = np.deg2rad(6.0), thickness_m: float = 0.006) -> list[np.ndarray]:
    """Convex pieces of the bowl's cylindrical wall (inner face at R) up to the track's top plus its wall height."""
    R = track.radius_m
    top = track.pitch_m * track.turns + track.wall_height_m
    edges = np.arange(0.0, 2 * np.pi + 1e-12, seg_rad)
    out = []
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        th = np.array([t0, t1, t1, t0])
        r = np.array([R, R, R + thickness_m, R + thickness_m])
        out.append(np.vstack([polar_to_world(r, th, np.zeros(4)), polar_to_world(r, th, np.full(4, top))]))
    return out


def ramp_visual(track: BowlTrack, trap: HelixTrap | None = None, *, n_theta: int = 240) -> trimesh.Trimesh:
    """One watertight visual mesh of the ramp, the trap pit cut by a manifold3d boolean."""
    R, W = track.radius_m, track.width_m
    end = ramp_end(track)
    th = np.linspace(0.0, end, n_theta + 1)
    rs = np.array([R - W, R])
    # grid of vertices: for each theta, 4 corners: inner-top, outer-top, outer-bottom, inner-bottom
    verts = []
    for t in th:
        zt = surface_z(track, rs, np.array([t, t]))
        verts += [
            polar_to_world(rs[0], t, zt[0]),
            polar_to_world(rs[1], t, zt[1]),
            polar_to_world(rs[1], t, -0.001),
            polar_to_world(rs[0], t, -0.001),
        ]
    verts = np.array(verts)
    faces = []
    for i in range(n_theta):
        a, b = 4 * i, 4 * (i + 1)
        for k in range(4):
            k2 = (k + 1) % 4
            faces += [[a + k, b + k, b + k2], [a + k, b + k2, a + k2]]
    faces += [[0, 2, 1], [0, 3, 2]]
    e = 4 * n_theta
    faces += [[e, e + 1, e + 2], [e, e + 2, e + 3]]
    mesh = trimesh.Trimesh(verts, np.array(faces), process=True)
    trimesh.repair.fix_normals(mesh)
    if trap is None:
        return mesh
    import manifold3d

    # the pit: the V (developed coordinates) swept through the ramp's height, mapped onto the helix
    reach = W + 0.01  # both edges run 10 mm past the track's inner edge
    big = reach / min(np.sin(trap.alpha), np.sin(trap.beta))
    ts = np.linspace(0, 1, 40)
    l_end = reach / np.sin(trap.alpha) * np.array([-np.cos(trap.alpha), np.sin(trap.alpha)])
    r_end = reach / np.sin(trap.beta) * np.array([-np.cos(trap.beta), np.sin(trap.beta)])
    outline = np.vstack([ts[:, None] * l_end, l_end + ts[1:, None] * (r_end - l_end), (1 - ts[1:-1, None]) * r_end])
    outline[:, 1] -= 0.002  # reach just past the wall face
    rr, tt = developed_to_polar(track, outline, trap.theta_rad)
    zmax = float(surface_z(track, np.array(R - W), np.array(trap.theta_rad + big / R))) + 0.02
    lo = polar_to_world(rr, tt, np.full_like(rr, -0.01))
    hi = polar_to_world(rr, tt, np.full_like(rr, zmax))
    n = len(outline)
    pv = np.vstack([lo, hi])
    pf = []
    for i in range(n):
        j = (i + 1) % n
        pf += [[i, j, n + j], [i, n + j, n + i]]
    for i in range(1, n - 1):
        pf += [[0, i + 1, i], [n, n + i, n + i + 1]]
    prism = trimesh.Trimesh(pv, np.array(pf), process=True)
    if prism.volume < 0:
        prism.invert()
    prism = prism.convex_hull if not prism.is_watertight else prism

    def to_m(m: trimesh.Trimesh):
        return manifold3d.Manifold(
            manifold3d.Mesh(
                vert_properties=np.asarray(m.vertices, np.float32), tri_verts=np.asarray(m.faces, np.uint32)
            )
        )

    res = (to_m(mesh) - to_m(prism)).to_mesh()
    return trimesh.Trimesh(np.asarray(res.vert_properties)[:, :3], np.asarray(res.tri_verts), process=True)
