"""Track poses of a polyhedral part (section 2.1), their floor features and star-hulls (Def. 3).

A *track pose* is a stable floor contact (a face of the convex hull whose plane contains the
perpendicular projection of the centre of mass C strictly inside the face) combined with a
stable wall contact (an edge of the convex hull of the part's projection onto the floor whose
line contains the projected C's foot strictly inside the edge).

Track frame (``docs/cli.md``): wall along the x axis (y = 0), floor 0 <= y <= width,
parts travel +x, z up.  A pose's transform puts the floor face on z = 0, the wall edge on y = 0
with the part at y >= 0, and the projected centre of mass at x = 0.  Metres throughout.

Poses congruent under a symmetry of the part (the placed part occupies the same space and has
the same centre of mass) are one physical pose; they are merged and counted in ``multiplicity``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.geometry as sg
import shapely.ops
import trimesh
from scipy.spatial import ConvexHull

from feedsim.parts3d.part import Part3D

PLANE_TOL_REL = 1e-7  # coplanarity / on-floor tolerance, relative to the part's size
SUPPORT_MARGIN_REL = 1e-6  # projected C must lie this far (relative) inside a face / edge


@dataclass(frozen=True, eq=False)
class FloorFeatures:
    """The features of a pose touching the floor, in track coordinates (x, y), metres.

    Attributes:
        polygons: faces on the floor, each an (n, 2) exterior ring (CCW, not closed) with holes
            as further (m, 2) rings in ``holes`` (same index).
        holes: per polygon, a list of hole rings.
        segments: edges on the floor not inside a face, each (2, 2).
        points: vertices on the floor not on a face or edge, each (2,).
    """

    polygons: tuple[np.ndarray, ...]
    holes: tuple[tuple[np.ndarray, ...], ...]
    segments: tuple[np.ndarray, ...]
    points: tuple[np.ndarray, ...]

    def geometry(self) -> shapely.Geometry:
        """The features as one shapely geometry (polygons, lines and points)."""
        parts: list[shapely.Geometry] = [sg.Polygon(p, list(h)) for p, h in zip(self.polygons, self.holes, strict=True)]
        parts += [sg.LineString(s) for s in self.segments]
        parts += [sg.Point(p) for p in self.points]
        return shapely.GeometryCollection(parts) if len(parts) != 1 else parts[0]

    def vertex_count(self) -> int:
        """n_i of the paper: vertices of all features (polygon rings, segment ends, points)."""
        n = sum(len(p) for p in self.polygons) + sum(len(h) for hs in self.holes for h in hs)
        return n + 2 * len(self.segments) + len(self.points)

    def as_lists(self) -> list[list[list[float]]]:
        """JSON form: polygons as vertex lists, segments as 2-point lists, points as 1-point lists."""
        out = [np.round(p, 12).tolist() for p in self.polygons]
        out += [np.round(s, 12).tolist() for s in self.segments]
        out += [[np.round(p, 12).tolist()] for p in self.points]
        return out


@dataclass(frozen=True, eq=False)
class TrackPose:
    """One stable track pose.

    Attributes:
        id: index in the part's pose list.
        floor_normal: outward unit normal (part frame) of the hull face on the floor, shape (3,).
        transform: (4, 4) part frame -> track frame (floor z = 0, wall y = 0, C at x = 0).
        com: centre of mass in track coordinates, shape (3,) (x = 0).
        features: floor features, track coordinates.
        wall_edge: the projected hull's edge on the wall, (2, 2) track (x, y) with y = 0.
        multiplicity: how many congruent floor/wall contact pairs this pose stands for.
        floor_face: index of the floor face in :func:`hull_faces` order.
    """

    id: int
    floor_normal: np.ndarray
    transform: np.ndarray
    com: np.ndarray
    features: FloorFeatures
    wall_edge: np.ndarray
    multiplicity: int = 1
    floor_face: int = -1
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def com_xy(self) -> np.ndarray:
        """C_i: the centre of mass projected onto the floor, (2,), track frame."""
        return self.com[:2].copy()

    def describe(self) -> dict:
        """JSON-ready summary (``vtrap design`` poses)."""
        return {
            "id": self.id,
            "floor_features": self.features.as_lists(),
            "com": [float(self.com[0]), float(self.com[1])],
            "com_height_m": float(self.com[2]),
            "floor_normal": [float(v) for v in self.floor_normal],
            "multiplicity": self.multiplicity,
        }


def _scale(part: Part3D) -> float:
    lo, hi = part.mesh.bounds
    return float(np.linalg.norm(hi - lo))


def hull_faces(mesh: trimesh.Trimesh) -> list[tuple[np.ndarray, float, np.ndarray]]:
    """Planar faces of the convex hull: (outward unit normal, offset d with n.x = d, vertex indices).

    Coplanar hull triangles are merged (tolerance :data:`PLANE_TOL_REL` of the size); vertex
    indices refer to ``mesh.vertices``.
    """
    pts = np.asarray(mesh.vertices, dtype=float)
    scale = float(np.linalg.norm(pts.max(0) - pts.min(0)))
    hull = ConvexHull(pts)
    tol = PLANE_TOL_REL * scale
    faces: list[tuple[np.ndarray, float, np.ndarray]] = []
    for eq in hull.equations:
        n, d = eq[:3], -eq[3]
        if any(np.dot(n, f[0]) > 1 - 1e-9 and abs(d - f[1]) < tol for f in faces):
            continue
        on = np.nonzero(np.abs(pts @ n - d) < tol)[0]
        faces.append((n / np.linalg.norm(n), float(d), on))
    return faces


def _rotation_to_down(n: np.ndarray) -> np.ndarray:
    """A rotation matrix taking unit vector ``n`` to (0, 0, -1)."""
    target = np.array([0.0, 0.0, -1.0])
    v = np.cross(n, target)
    c = float(np.dot(n, target))
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx * (1.0 / (1.0 + c))


def _point_inside_polygon(poly2: np.ndarray, p: np.ndarray, margin: float) -> bool:
    poly = sg.Polygon(poly2).convex_hull
    pt = sg.Point(p)
    return bool(poly.contains(pt) and poly.exterior.distance(pt) > margin)


def _floor_features(v_track: np.ndarray, mesh: trimesh.Trimesh, tol: float) -> FloorFeatures:
    on = v_track[:, 2] < tol
    tri_on = np.all(on[mesh.faces], axis=1)
    polys = [sg.Polygon(v_track[f, :2]) for f in mesh.faces[tri_on]]
    polys = [p for p in polys if p.area > tol * tol]
    covered = shapely.ops.unary_union(polys) if polys else sg.Polygon()
    covered = covered.buffer(0)
    polygons, holes = [], []
    for g in getattr(covered, "geoms", [covered]):
        if g.is_empty or g.geom_type != "Polygon":
            continue
        g = shapely.geometry.polygon.orient(g.simplify(tol * 0.1), sign=1.0)
        polygons.append(np.asarray(g.exterior.coords)[:-1])
        holes.append(tuple(np.asarray(r.coords)[:-1] for r in g.interiors))
    grow = covered.buffer(tol * 10) if not covered.is_empty else covered
    segments = []
    for a, b in mesh.edges_unique:
        if on[a] and on[b]:
            seg = sg.LineString([v_track[a, :2], v_track[b, :2]])
            if seg.length > tol and (grow.is_empty or not grow.contains(seg)):
                segments.append(np.array([v_track[a, :2], v_track[b, :2]]))
    lines = shapely.ops.unary_union([sg.LineString(s) for s in segments]) if segments else None
    points = []
    seen: list[np.ndarray] = []
    for i in np.nonzero(on)[0]:
        p = v_track[i, :2]
        pt = sg.Point(p)
        if not grow.is_empty and grow.contains(pt):
            continue
        if lines is not None and lines.distance(pt) < tol * 10:
            continue
        if any(np.linalg.norm(p - q) < tol * 10 for q in seen):
            continue
        seen.append(p)
        points.append(p.copy())
    return FloorFeatures(tuple(polygons), tuple(holes), tuple(segments), tuple(points))


def track_poses(part: Part3D) -> list[TrackPose]:
    """Every stable track pose of ``part`` (section 2.1), congruent poses merged.

    Returns:
        Poses sorted by floor face then wall edge, ``id`` = position in the list.
    """
    mesh = part.mesh
    pts = np.asarray(mesh.vertices, dtype=float)
    com = np.asarray(part.com, dtype=float)
    scale = _scale(part)
    tol = PLANE_TOL_REL * scale
    margin = SUPPORT_MARGIN_REL * scale
    poses: list[TrackPose] = []
    signatures: list[np.ndarray] = []
    for fi, (n, _d, idx) in enumerate(hull_faces(mesh)):
        R = _rotation_to_down(n)
        v_rot = pts @ R.T
        c_rot = R @ com
        face2 = v_rot[idx, :2]
        if len(idx) < 3 or not _point_inside_polygon(face2, c_rot[:2], margin):
            continue
        proj = v_rot[:, :2]
        hull2 = ConvexHull(proj)
        ring = proj[hull2.vertices]  # CCW
        c2 = c_rot[:2]
        for k in range(len(ring)):
            a, b = ring[k], ring[(k + 1) % len(ring)]
            e = b - a
            L = float(np.linalg.norm(e))
            s = float(np.dot(c2 - a, e) / (L * L))
            if not (margin / L < s < 1 - margin / L):
                continue
            # rotate about z so the edge direction is +x; CCW ring => part lies on the left => y >= 0
            ang = -np.arctan2(e[1], e[0])
            ca, sa = np.cos(ang), np.sin(ang)
            Rz = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
            Rt = Rz @ R
            v_t = pts @ Rt.T
            c_t = Rt @ com
            shift = np.array([-c_t[0], -float((Rz[:2, :2] @ a)[1]), -float(v_t[:, 2].min())])
            v_t = v_t + shift
            c_t = c_t + shift
            T = np.eye(4)
            T[:3, :3] = Rt
            T[:3, 3] = shift
            sig = np.round(np.vstack([v_t[np.lexsort(np.round(v_t / tol / 100).T[::-1])], c_t]) / (tol * 100))
            dup = next(
                (j for j, s2 in enumerate(signatures) if s2.shape == sig.shape and np.array_equal(s2, sig)), None
            )
            if dup is not None:
                old = poses[dup]
                poses[dup] = TrackPose(
                    old.id,
                    old.floor_normal,
                    old.transform,
                    old.com,
                    old.features,
                    old.wall_edge,
                    old.multiplicity + 1,
                    old.floor_face,
                )
                continue
            wall = np.array([(Rz[:2, :2] @ a), (Rz[:2, :2] @ b)]) + shift[:2]
            feats = _floor_features(v_t, mesh, tol * 10)
            poses.append(TrackPose(len(poses), n.copy(), T, c_t, feats, wall, 1, fi))
            signatures.append(sig)
    return poses


def star_hull(features: FloorFeatures, com_xy: np.ndarray) -> shapely.Geometry:
    """Def. 3: the union of the segments C_i p over all floor-feature points p (shapely geometry)."""
    tris, segs = star_primitives(features, com_xy)
    geoms: list[shapely.Geometry] = [sg.Polygon(t) for t in tris if sg.Polygon(t).area > 0]
    geoms += [sg.LineString(s) for s in segs]
    return shapely.ops.unary_union(geoms)


def star_primitives(features: FloorFeatures, com_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The star-hull as convex pieces: triangles (C, a, b) per boundary edge (a, b) of every floor
    polygon and floor segment, and segments (C, p) per isolated floor point.

    Returns:
        (triangles (T, 3, 2), segments (S, 2, 2)), track frame, metres.
    """
    c = np.asarray(com_xy, dtype=float)
    tris = []
    for poly, hs in zip(features.polygons, features.holes, strict=True):
        for ring in (poly, *hs):
            for k in range(len(ring)):
                tris.append([c, ring[k], ring[(k + 1) % len(ring)]])
    for s in features.segments:
        tris.append([c, s[0], s[1]])
    segs = [[c, p] for p in features.points]
    return np.array(tris, dtype=float).reshape(-1, 3, 2), np.array(segs, dtype=float).reshape(-1, 2, 2)


def gravity_in_track(slope_rad: float, tilt_rad: float) -> np.ndarray:
    """Unit gravity direction in the track frame, (3,).

    The track frame is turned from the world by R_y(-slope) R_x(tilt) (x climbs by the slope, the
    +y side raised by the tilt towards the wall, as :func:`feedsim.bowl.plant.frame_rotation`), so
    gravity has a component down the track (-x) and towards the wall (-y).
    """
    cs, ss = np.cos(slope_rad), np.sin(slope_rad)
    ct, st = np.cos(tilt_rad), np.sin(tilt_rad)
    ry = np.array([[cs, 0, -ss], [0, 1, 0], [ss, 0, cs]])
    rx = np.array([[1, 0, 0], [0, ct, -st], [0, st, ct]])
    return (ry @ rx).T @ np.array([0.0, 0.0, -1.0])


def gravity_projected(pose: TrackPose, slope_rad: float, tilt_rad: float) -> TrackPose:
    """``pose`` with its C_i replaced by the centre of mass projected onto the floor along gravity.

    The paper projects C along the floor normal; on the real track (climbing at ``slope_rad``, tilted
    ``tilt_rad`` towards the wall so that the wall contact is stable) the weight's line of action meets
    the floor at C_xy + h (g_x, g_y) / |g_z| (h = C's height): for a 12.5 mm high C, h tan(tilt) =
    0.22 mm towards the wall on the model's 1-degree tilt (0.65 mm on the earlier 3 degrees) and
    h tan(slope) = 0.4 mm down the track on its 1.8-degree slope.  A part is quasi-statically stable
    iff that point lies in its support, so the design on the tilted track uses it as C_i
    (``docs/bowl.md``, "Design on the tilted track").  The returned pose has the same id, features and
    transform; only ``com``'s x, y move (its height stays).  With zero
    slope and tilt it is ``pose`` itself.
    """
    if slope_rad == 0.0 and tilt_rad == 0.0:
        return pose
    key = ("gravity", float(slope_rad), float(tilt_rad))
    if key in pose._cache:
        return pose._cache[key]
    g = gravity_in_track(slope_rad, tilt_rad)
    h = float(pose.com[2])
    com = pose.com + np.array([h * g[0] / -g[2], h * g[1] / -g[2], 0.0])
    out = TrackPose(
        pose.id,
        pose.floor_normal,
        pose.transform,
        com,
        pose.features,
        pose.wall_edge,
        pose.multiplicity,
        pose.floor_face,
    )
    pose._cache[key] = out
    return out
