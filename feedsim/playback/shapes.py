"""Rerun archetypes for MuJoCo geoms: solid shapes, flat-shaded meshes, ghost outlines.

Sizes follow MuJoCo's ``geom_size`` (half-sizes, radius and half-length, metres); every shape is
posed by its entity's transform (the geom frame), so the archetypes here are centred at the origin.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from feedsim.recording.geometry import GeomShape

PLANE_HALF_EXTENT_M = 2.0  # an infinite MuJoCo plane (size 0) is drawn as a 4 m square
# Mesh edges whose two faces meet at more than this angle are drawn in a ghost's outline
# (coplanar triangulation edges are not: a box ghost shows its 12 edges, not its diagonals).
FEATURE_EDGE_ANGLE_RAD = np.deg2rad(20.0)


def rgba8(rgba) -> list[int]:
    """``rgba`` in [0, 1] as four 0-255 integers."""
    return [int(round(255 * float(np.clip(c, 0, 1)))) for c in rgba]


def flat_mesh(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unshared vertices per face, for flat shading.

    Args:
        vertices: (V, 3) positions; faces: (F, 3) vertex indices.

    Returns:
        positions (3F, 3), triangle indices (F, 3) = ``arange(3F)``, normals (3F, 3): each
        corner carries its face's unit normal (right-handed winding), so a flat face is one colour.
    """
    tri = np.asarray(vertices, float)[np.asarray(faces, np.int64)]  # (F, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    positions = tri.reshape(-1, 3)
    return positions, np.arange(len(positions), dtype=np.uint32).reshape(-1, 3), np.repeat(n, 3, axis=0)


def feature_edges(vertices: np.ndarray, faces: np.ndarray, angle_rad: float = FEATURE_EDGE_ANGLE_RAD) -> np.ndarray:
    """Edges of a triangle mesh where the surface folds by more than ``angle_rad`` (or that
    bound one face only), as (E, 2, 3) segment end points."""
    v, f = np.asarray(vertices, float), np.asarray(faces, np.int64)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    owner = np.tile(np.arange(len(f)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, owner = edges[order], owner[order]
    keep = []
    i = 0
    cos_max = np.cos(angle_rad)
    while i < len(edges):
        j = i + 1
        while j < len(edges) and np.array_equal(edges[j], edges[i]):
            j += 1
        normals = n[owner[i:j]]
        if j - i == 1 or np.min(normals @ normals[0]) < cos_max:
            keep.append(edges[i])
        i = j
    if not keep:
        return np.zeros((0, 2, 3))
    return v[np.array(keep)]


def _box_edges(half: np.ndarray) -> np.ndarray:
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) * half
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
    return np.array([[corners[a], corners[b]] for a, b in pairs])


def shape_archetype(s: GeomShape, rgba=None):
    """The solid Rerun archetype for geom ``s`` (its colour, or ``rgba``); None if not drawable."""
    color = rgba8(s.rgba if rgba is None else rgba)
    size = s.size
    if s.type == "box":
        return rr.Boxes3D(half_sizes=[size], colors=[color], fill_mode="solid")
    if s.type == "sphere":
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[color], fill_mode="solid")
    if s.type == "ellipsoid":
        return rr.Ellipsoids3D(half_sizes=[size], colors=[color], fill_mode="solid")
    if s.type == "cylinder":
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color], fill_mode="solid")
    if s.type == "capsule":
        # Rerun's capsule runs from its origin along +z; MuJoCo's is centred.
        return rr.Capsules3D(
            lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]], colors=[color], fill_mode="solid"
        )
    if s.type == "plane":
        hx = size[0] if size[0] > 0 else PLANE_HALF_EXTENT_M
        hy = size[1] if size[1] > 0 else PLANE_HALF_EXTENT_M
        return rr.Boxes3D(half_sizes=[[hx, hy, 5e-5]], colors=[color], fill_mode="solid")
    if s.type == "mesh":
        pos, idx, normals = flat_mesh(s.vertices, s.faces)
        return rr.Mesh3D(vertex_positions=pos, triangle_indices=idx, vertex_normals=normals, albedo_factor=color)
    return None


def outline_archetype(s: GeomShape, rgba, radius_ui: float = 1.5):
    """A wireframe of geom ``s`` (drawn over a translucent ghost so it shows even where the ghost
    coincides with the simulated part); None for shapes without one."""
    color = rgba8(rgba)
    size = s.size
    if s.type == "box":
        segments = _box_edges(size)
    elif s.type == "mesh":
        segments = feature_edges(s.vertices, s.faces)
    elif s.type in ("sphere", "ellipsoid"):
        r = np.full(3, size[0]) if s.type == "sphere" else size
        return rr.Ellipsoids3D(half_sizes=[r], colors=[color], fill_mode="majorwireframe",
                               line_radii=[rr.Radius.ui_points(radius_ui)])
    elif s.type in ("cylinder", "capsule"):
        ang = np.linspace(0, 2 * np.pi, 33)
        ring = np.stack([size[0] * np.cos(ang), size[0] * np.sin(ang), np.zeros_like(ang)], axis=1)
        strips = [ring + [0, 0, -size[1]], ring + [0, 0, size[1]]]
        return rr.LineStrips3D(strips, colors=[color], radii=[rr.Radius.ui_points(radius_ui)])
    else:
        return None
    return rr.LineStrips3D(list(segments), colors=[color], radii=[rr.Radius.ui_points(radius_ui)])
