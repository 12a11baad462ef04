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


TRAP_WALL_HALF_M = 0.055  # the straight wall at the trap reaches this far along it either side of the apex


@dataclass(frozen=True)
class HelixTrap:
    """A V-trap on the helix: apex at angle ``theta_rad`` on a straight stretch of wall; alpha, beta as in
    the track frame.

    The designs (``feedsim.bowl.traps``) assume a straight wall.  Against the bowl's round wall a part's
    straight wall edge of length L touches at its ends and stands L^2 / (8 R) off the wall in between
    (1.0 mm for the l-block's 40 mm edge at R = 0.2 m), and the l-block's designed trap T(0.6283,
    2.7705) stops feeding its fed pose beyond ~0.7 mm off the wall (critical beta 2.63 rad at 1 mm:
    ``hopping.fed_pose_margin_beta``; in MuJoCo the fed pose fell into the trap on the round wall).
    So at the trap the wall is a chord of the circle, ``wall_half_m`` either side of its middle (a
    straight wall insert), and the V is cut relative to it: the trap frame has x along the chord,
    y inwards from it, the apex at chord position ``apex_x_m`` from the chord's middle (0: at the
    middle; negative: upstream of it).  The bowl's twist conveys along circles, so on the chord the
    drive points into the wall by asin(-x / R) upstream of the middle and away from it downstream
    (16 degrees at the insert's ends): an apex upstream of the middle keeps the drive pressing parts
    onto the insert while they cross the pit.  ``theta_rad`` is the apex's angle either way.
    ``wall_half_m = 0``: the apex on the round wall.
    """

    theta_rad: float
    alpha: float
    beta: float
    wall_half_m: float = TRAP_WALL_HALF_M
    apex_x_m: float = 0.0


def chord_middle_theta(track: BowlTrack, trap: HelixTrap) -> float:
    """Angle (rad) of the straight insert's middle (the foot of the chord from the bowl axis): the
    apex's angle ``trap.theta_rad`` less the angle its offset ``apex_x_m`` along the chord subtends."""
    d = np.arcsin(trap.wall_half_m / track.radius_m)
    return float(trap.theta_rad - np.arctan2(trap.apex_x_m, track.radius_m * np.cos(d)))


def trap_frame_xy(track: BowlTrack, trap: HelixTrap) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(origin (2,), x axis (2,), y axis (2,)) of the trap frame in the bowl's plan: the apex on the
    chord (``trap.apex_x_m`` from its middle), x along the chord (the climbing direction), y inwards
    (towards the axis)."""
    d = np.arcsin(trap.wall_half_m / track.radius_m)
    tm = chord_middle_theta(track, trap)
    u = np.array([np.cos(tm), np.sin(tm)])
    ex = np.array([-u[1], u[0]])
    return track.radius_m * np.cos(d) * u + trap.apex_x_m * ex, ex, -u


def trap_to_plan(track: BowlTrack, trap: HelixTrap, xy: np.ndarray) -> np.ndarray:
    """Trap-frame (x, y) (..., 2) -> bowl-plan (X, Y) (..., 2), m."""
    o, ex, ey = trap_frame_xy(track, trap)
    xy = np.asarray(xy, float)
    return o + xy[..., :1] * ex + xy[..., 1:2] * ey


def plan_to_trap(track: BowlTrack, trap: HelixTrap, XY: np.ndarray) -> np.ndarray:
    """Bowl-plan (X, Y) (..., 2) -> trap-frame (x, y) (..., 2), m."""
    o, ex, ey = trap_frame_xy(track, trap)
    d = np.asarray(XY, float) - o
    return np.stack([d @ ex, d @ ey], axis=-1)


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
    """The segment [t0, t1] of the ramp's plan as convex polygons in the bowl's plan (X, Y): the quad
    of its four corners, clipped by the trap's half-planes (trap frame) where it overlaps the trap's
    span (:func:`trap_span`; farther along, the curving track would enter the V's extension)."""
    R, W = track.radius_m, track.width_m
    corners = polar_to_world(np.array([R - W, R, R, R - W]), np.array([t0, t0, t1, t1]), np.zeros(4))[:, :2]
    quad = sg.Polygon(corners)
    if trap is None:
        return [np.asarray(quad.exterior.coords)[:-1]]
    lo, hi = trap_span(track, trap)
    if t1 <= lo or t0 >= hi:
        return [np.asarray(quad.exterior.coords)[:-1]]
    # {psi <= alpha} = {x <= -y cot(alpha)} and {psi >= beta} = {x >= -y cot(beta)} (apex at the origin)
    # the pit: the V {alpha < psi < beta} between x_l and x_r, where its edges reach y = W (the track's
    # width off the chord); beyond them the floor is whole (the curving track would run on inside the
    # V's extension).  The floor = quad minus the pit, as four convex pieces.
    ca, cb = 1.0 / np.tan(trap.alpha), 1.0 / np.tan(trap.beta)
    x_l, x_r, B, Y = -W * ca, -W * cb, 2.0, 0.5  # B, Y: beyond the bowl (m)
    parts = [
        [(-B, -Y), (x_l, -Y), (x_l, Y), (-B, Y)],
        [(x_l, -Y), (x_r, -Y), (x_r, Y), (x_l, Y)],
        [(x_l, -Y), (x_r, -Y), (x_r, Y), (x_l, Y)],
        [(x_r, -Y), (B, -Y), (B, Y), (x_r, Y)],
    ]
    left = sg.Polygon([(-B, -Y), (Y * ca, -Y), (-Y * ca, Y), (-B, Y)])
    right = sg.Polygon([(Y * cb, -Y), (B, -Y), (B, Y), (-Y * cb, Y)])
    halves = [sg.Polygon(parts[0]), sg.Polygon(parts[1]).intersection(left)]
    halves += [sg.Polygon(parts[2]).intersection(right), sg.Polygon(parts[3])]
    out = []
    for half in halves:
        if half.is_empty or half.area < 1e-12:
            continue
        g = quad.intersection(sg.Polygon(trap_to_plan(track, trap, np.asarray(half.exterior.coords)[:-1])))
        if g.geom_type == "Polygon" and g.area > 1e-10:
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
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        for poly in _segment_polys(track, t0, t1, trap):
            r = np.hypot(poly[:, 0], poly[:, 1])
            tm = 0.5 * (t0 + t1)
            th = tm + (np.arctan2(poly[:, 1], poly[:, 0]) - tm + np.pi) % (2 * np.pi) - np.pi
            # densify along theta is unnecessary within one segment; top follows the surface
            zs = surface_z(track, r, th)
            zb = -0.001 if float(np.min(zs)) <= SOLID_MAX_M else float(np.min(zs)) - SHELF_DEPTH_M
            top = polar_to_world(r, th, zs)
            bot = polar_to_world(r, th, np.full_like(r, zb))
            pieces.append(np.vstack([top, bot]))
    return pieces


def wall_pieces(
    track: BowlTrack, trap: HelixTrap | None = None, *, seg_rad: float = np.deg2rad(6.0), thickness_m: float = 0.006
) -> list[np.ndarray]:
    """Convex pieces of the bowl's cylindrical wall (inner face at R) up to the track's top plus its wall
    height, and with a trap its straight insert (:func:`trap_wall_piece`)."""
    R = track.radius_m
    top = track.pitch_m * track.turns + track.wall_height_m
    edges = np.arange(0.0, 2 * np.pi + 1e-12, seg_rad)
    out = []
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        th = np.array([t0, t1, t1, t0])
        r = np.array([R, R, R + thickness_m, R + thickness_m])
        out.append(np.vstack([polar_to_world(r, th, np.zeros(4)), polar_to_world(r, th, np.full(4, top))]))
    if trap is not None and trap.wall_half_m > 0:
        out.append(trap_wall_piece(track, trap))
        out += trap_leadin_pieces(track, trap)
    return out


def _lean(track: BowlTrack, trap: HelixTrap, plan: np.ndarray, zb: float, top: float) -> np.ndarray:
    """Prism over the plan points (k, 2) from zb to top, its faces leaning back by the floor's tilt about
    the floor's height at the apex (so they meet the tilted floor at a right angle); (2k, 3)."""
    _, _, ey = trap_frame_xy(track, trap)
    z_f = float(surface_z(track, np.array(track.radius_m), np.array(trap.theta_rad)))
    lean = np.tan(track.tilt_rad)
    bot = plan + ey * (z_f - zb) * lean
    upper = plan - ey * (top - z_f) * lean
    n = len(plan)
    return np.vstack([np.c_[bot, np.full(n, zb)], np.c_[upper, np.full(n, top)]])


LEADIN_FROM_M, LEADIN_TO_M, LEADIN_PIECES = -0.085, -0.025, 4


def trap_leadin_pieces(track: BowlTrack, trap: HelixTrap) -> list[np.ndarray]:
    """Fill the concave corner where the round wall meets the straight insert upstream (a 16-degree
    kink for a 55 mm half-length: measured, the fed pose's front caught on it and the part left the
    wall by 8 mm, then fell at the apex): a quadratic Bezier wall from the round wall at chord
    position x = LEADIN_FROM_M (from the chord's middle) to the chord at LEADIN_TO_M, its control point
    the corner, as LEADIN_PIECES
    convex wedges (each the triangle of two curve points and the corner), kinks of ~5 degrees."""
    R = track.radius_m
    d = float(np.arcsin(trap.wall_half_m / R))
    phi1 = float(np.arcsin(LEADIN_FROM_M / R))
    # chord-frame points (x from the chord's middle), then shifted into the trap frame (x from the apex)
    shift = np.array([trap.apex_x_m, 0.0])
    p1 = np.array([LEADIN_FROM_M, R * np.cos(d) - R * np.cos(phi1)]) - shift
    e = np.array([-trap.wall_half_m, 0.0]) - shift
    q = np.array([LEADIN_TO_M, 0.0]) - shift
    t = np.linspace(0.0, 1.0, LEADIN_PIECES + 1)[:, None]
    curve = (1 - t) ** 2 * p1 + 2 * t * (1 - t) * e + t**2 * q
    th = chord_middle_theta(track, trap) + np.array([phi1, -d])
    zs = surface_z(track, np.full(2, R), th)
    zb = -0.001 if float(np.min(zs)) <= SOLID_MAX_M else float(np.min(zs)) - SHELF_DEPTH_M
    top = track.pitch_m * track.turns + track.wall_height_m
    behind = e + np.array([0.0, -1e-4])  # the corner, 0.1 mm behind the walls
    return [
        _lean(track, trap, trap_to_plan(track, trap, np.array([curve[k], curve[k + 1], behind])), zb, top)
        for k in range(LEADIN_PIECES)
    ]


def trap_wall_piece(track: BowlTrack, trap: HelixTrap, n_arc: int = 12) -> np.ndarray:
    """The straight wall insert at the trap: the circular segment between the chord and the round wall
    (convex), from the track's underside (the bottom where the ramp is solid) to the wall's top; (k, 3)."""
    R = track.radius_m
    d = float(np.arcsin(trap.wall_half_m / R))
    tm = chord_middle_theta(track, trap)
    th = np.linspace(tm - d, tm + d, n_arc)
    zs = surface_z(track, np.full(n_arc, R), th)
    zb = -0.001 if float(np.min(zs)) <= SOLID_MAX_M else float(np.min(zs)) - SHELF_DEPTH_M
    top = track.pitch_m * track.turns + track.wall_height_m
    plan = polar_to_world(np.full(n_arc, R + 1e-4), th, np.zeros(n_arc))[:, :2]
    # the face leans back by the floor's tilt, so wall and floor meet at a right angle as on the straight
    # track (against a vertical wall a 40 mm tall pose tilted 3 degrees leans its top on the wall and
    # stands 2 mm off it at the floor, beyond what its trap tolerates); sheared about the floor's height
    return _lean(track, trap, plan, zb, top)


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
    # the pit as in _segment_polys: the V between x_l and x_r, out to Y = 0.1 m (past the track's inner
    # edge there), its apex 2 mm behind the wall face
    big = W / min(np.sin(trap.alpha), np.sin(trap.beta))
    x_l, x_r, Y = -W / np.tan(trap.alpha), -W / np.tan(trap.beta), 0.1
    outline = np.array([(0.0, -0.002), (x_r, W), (x_r, Y), (x_l, Y), (x_l, W)])
    XY = trap_to_plan(track, trap, outline)
    zmax = float(surface_z(track, np.array(R - W), np.array(trap.theta_rad + big / R))) + 0.02
    lo = np.c_[XY, np.full(len(XY), -0.01)]
    hi = np.c_[XY, np.full(len(XY), zmax)]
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


ZONES = ("centre", "wall_bottom", "helix", "trap", "past_trap", "pit")


def zone_of(track: BowlTrack, trap: HelixTrap, r: float, theta: float, z: float) -> str:
    """Where a part's centre of mass at bowl-frame (r, theta, z) is (m, rad): one of :data:`ZONES`.

    ``centre``: on the bowl bottom inside the track's inner edge (3 mm margin); ``wall_bottom``: within
    the track's radii but below its surface (under the shelf, in the outfeed gap, beside the foot);
    ``helix`` / ``trap`` / ``past_trap``: on the track (C no more than 3 mm under the surface) upstream
    of, within or downstream of the trap's span (:func:`trap_span`; within it also C 3-8 mm under the
    surface: tipping into the pit); ``pit``: within the trap's span, 8 mm or more under the surface
    (fallen through the trap, or, where the track is a shelf, passing under it).
    """
    R, W = track.radius_m, track.width_m
    lo, hi = trap_span(track, trap)
    th = float(theta) % (2 * np.pi)
    zs = float(surface_z(track, np.array(min(r, R)), np.array(th)))
    if r <= R - W - 0.003:
        return "centre"
    if lo < th < hi and z < zs - 0.008:
        return "pit"
    if lo < th < hi and z < zs - 0.003 and th <= ramp_end(track):
        return "trap"  # 3-8 mm under the surface over the trap's span: tipping into the pit
    if z > zs - 0.003 and th <= ramp_end(track):
        if th < lo:
            return "helix"
        return "trap" if th < hi else "past_trap"
    return "wall_bottom"


def trap_span(track: BowlTrack, trap: HelixTrap) -> tuple[float, float]:
    """(first, last) angle of the trap's zone (rad): the pit's extent over the track (the V between the
    trap-frame x where its edges reach y = W), widened by 4 degrees upstream and 6 downstream."""
    R, W = track.radius_m, track.width_m
    x_l, x_r = -W / np.tan(trap.alpha), -W / np.tan(trap.beta)
    ys = np.linspace(0.0, 0.1, 201)
    ends = trap_to_plan(track, trap, np.r_[np.c_[np.full_like(ys, x_l), ys], np.c_[np.full_like(ys, x_r), ys]])
    r = np.hypot(ends[:, 0], ends[:, 1])
    th = trap.theta_rad + (np.arctan2(ends[:, 1], ends[:, 0]) - trap.theta_rad + np.pi) % (2 * np.pi) - np.pi
    on = (r >= R - W) & (r <= R)
    return float(th[on].min()) - np.deg2rad(4.0), float(th[on].max()) + np.deg2rad(6.0)


WALL_CHORD_M = 0.2 * (1 - np.cos(np.deg2rad(3.0)))  # the 6-degree wall pieces' faces stand this far inside R


def pose_on_helix(
    track: BowlTrack, transform: np.ndarray, vertices: np.ndarray, theta: float, *, gap_m: float = 5e-4
) -> tuple[np.ndarray, np.ndarray]:
    """Bowl-frame placement of a part resting on the track in a track pose, its C at angle ``theta``.

    Args:
        transform: (4, 4) part frame -> track frame of the pose (``TrackPose.transform``: floor z = 0,
            wall y = 0, C at x = 0).
        vertices: (n, 3) the part's vertices, part frame.  The round wall bows in by x^2 / (2 R) at
            track-frame x from the tangent point and stands vertical over the tilted floor, so the part
            is set off the wall until no vertex is within ``gap_m`` of it (plus the wall pieces' chord
            depth), and ``gap_m`` above the floor.

    Returns:
        (position (3,) of the part frame's origin, rotation (3, 3) part frame -> bowl frame).
    """
    o, Rf = track_frame(track, theta)
    T = np.asarray(transform, float)
    v = np.asarray(vertices, float) @ T[:3, :3].T + T[:3, 3]
    # inward distance of a vertex from the vertical wall: y cos(tilt) - z sin(tilt) (the frame is tilted)
    ct, st = np.cos(track.tilt_rad), np.sin(track.tilt_rad)
    dy = float(np.max(v[:, 0] ** 2 / (2 * track.radius_m) + v[:, 2] * st - v[:, 1] * ct)) / ct + WALL_CHORD_M + gap_m
    return o + Rf @ (T[:3, 3] + np.array([0.0, dy, gap_m])), Rf @ T[:3, :3]
