"""Stable resting poses of a rigid part on a horizontal plane.

A part at rest on a plane lies on a facet of its convex hull; the pose is
statically stable when the centre of mass projects strictly inside that facet.
trimesh's ``compute_stable_poses`` finds these facets and estimates the
probability of each from the hull geometry (a quasi-static drop model).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from feedsim.parts3d.part import Part3D


@dataclass(frozen=True)
class StablePose:
    """One stable pose.

    Attributes:
        normal: outward unit normal of the supporting hull facet, part frame, shape (3,).
        height_m: distance from the centre of mass to the facet plane (m): the COM
            height above the supporting plane at rest.
        probability: trimesh's quasi-static estimate of landing in this pose.
        transform: (4, 4) part-to-world transform resting on z = 0 (trimesh's).
    """

    normal: np.ndarray
    height_m: float
    probability: float
    transform: np.ndarray


def _static_probabilities(tri: np.ndarray, com: np.ndarray) -> np.ndarray:
    """Solid angle of each hull triangle seen from the COM over 4 pi (L'Huilier), shape (F,)."""
    sv = tri - com[None, None, :]
    sv /= np.linalg.norm(sv, axis=2, keepdims=True)

    def ang(i: int, j: int) -> np.ndarray:
        return np.arccos(np.clip(np.einsum("ij,ij->i", sv[:, i], sv[:, j]), -1.0, 1.0))

    a, b, c = ang(0, 1), ang(1, 2), ang(2, 0)
    s = (a + b + c) / 2.0
    prod = np.tan(s / 2) * np.tan((s - a) / 2) * np.tan((s - b) / 2) * np.tan((s - c) / 2)
    return np.arctan(np.sqrt(np.clip(prod, 0.0, None))) / np.pi


def _orient(pa: np.ndarray, pb: np.ndarray, pc: np.ndarray, pd: np.ndarray) -> np.ndarray:
    """trimesh's ``_orient3dfast`` for rows of points, shape (..., 3) each."""
    return np.einsum("...i,...i->...", pa - pd, np.cross(pb - pd, pc - pd))


def _compute_stable_poses(hull: trimesh.Trimesh, com: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's ``compute_stable_poses`` (sigma 0, one sample) on a convex hull, vectorised.

    Same model and same result (tests compare them): every hull triangle gets the solid-angle
    probability of being hit first; a triangle onto which the COM does not project topples
    across the edge whose wedge (from the triangle's centroid) holds the projection; the
    probabilities flow to the triangles they end on (pointer jumping, O(F log F), instead of
    trimesh's per-face Python loops and its breadth-first walk, which grow like F^2 on
    finely tessellated parts) and are summed per normal rounded to 1e-3.
    """
    faces = np.asarray(hull.faces)
    nf = len(faces)
    tri = np.asarray(hull.triangles)
    # Own unit normals: trimesh zeroes those of triangles below its absolute area tolerance, and
    # fine hulls of millimetre parts have many valid slivers that small.
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = cross / length  # NaN for an exactly degenerate triangle: unstable below
    centroid = np.asarray(hull.triangles_center)
    prob = _static_probabilities(tri, com)
    dist = np.einsum("ij,ij->i", normals, com - tri[:, 0])
    proj = com - dist[:, None] * normals
    bary = trimesh.triangles.points_to_barycentric(tri, proj)
    unstable = ~np.all(bary >= 0, axis=1)  # NaN (a zero-area sliver) counts as unstable, never a rest face

    pairs = np.asarray(hull.face_adjacency)
    edges = np.asarray(hull.face_adjacency_edges)
    rows = np.arange(len(pairs))
    owner = np.concatenate([pairs[:, 0], pairs[:, 1]])
    nb = np.concatenate([pairs[:, 1], pairs[:, 0]])
    ev = np.concatenate([edges, edges])
    order = np.lexsort((np.concatenate([rows, rows]), owner))  # trimesh visits neighbours in adjacency order
    owner, nb, ev = owner[order], nb[order], ev[order]
    nxt = np.arange(nf)
    if len(owner) == 3 * nf and np.all(owner.reshape(nf, 3) == np.arange(nf)[:, None]):
        nb3 = nb.reshape(nf, 3)
        v1 = hull.vertices[ev[:, 0]].reshape(nf, 3, 3)
        v2 = hull.vertices[ev[:, 1]].reshape(nf, 3, 3)
        c = centroid[:, None, :]
        n = normals[:, None, :]
        flip = np.einsum("fki,fki->fk", np.cross(v1 - c, v2 - c), np.broadcast_to(n, v1.shape)) < 0
        v1, v2 = np.where(flip[..., None], v2, v1), np.where(flip[..., None], v1, v2)
        p = proj[:, None, :]
        c3 = np.broadcast_to(c, v1.shape)
        ok = (_orient(c3, v1, v1 + n, p) >= 0) & (_orient(c3, v2 + n, v2, p) >= 0)
        first = np.where(ok.any(axis=1), np.argmax(ok, axis=1), 2)  # trimesh: the last neighbour if none matched
        nxt = np.where(unstable, nb3[np.arange(nf), first], nxt)
    else:  # not a closed manifold triangulation: trimesh's own graph code handles it
        return hull.compute_stable_poses(center_mass=com, sigma=0.0, n_samples=1)
    for _ in range(max(1, int(np.ceil(np.log2(max(nf, 2))))) + 1):
        nxt = nxt[nxt]
    sink_prob = np.bincount(nxt, weights=prob, minlength=nf)
    sinks = np.nonzero(sink_prob > 0.0)[0]
    keys = np.around(normals[sinks], decimals=3) + 0.0  # + 0.0: -0.0 and 0.0 are one key
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = np.asarray(inverse).reshape(-1)
    probs = np.bincount(inverse, weights=sink_prob[sinks])
    normal = normals[sinks[first]]  # the first triangle of each group, like trimesh
    z = -normal
    x = np.stack([-z[:, 1], z[:, 0], np.zeros(len(z))], axis=1)
    xn = np.linalg.norm(x, axis=1)
    x = np.where(xn[:, None] == 0.0, np.array([1.0, 0.0, 0.0]), x / np.where(xn == 0.0, 1.0, xn)[:, None])
    y = np.cross(z, x)
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    transforms = np.zeros((len(z), 4, 4))
    transforms[:, :3, :3] = np.stack([x, y, z], axis=1)
    transforms[:, 3, 3] = 1.0
    # Resting on z = 0: the lowest hull point along z is the supporting facet's plane.
    transforms[:, 2, 3] = np.einsum("ij,ij->i", normal, tri[sinks[first], 0])
    # Most probable first; ties (symmetric parts) ordered by normal, so the order is reproducible.
    inds = np.lexsort((normal[:, 2], normal[:, 1], normal[:, 0], -np.round(probs, 12)))
    return transforms[inds], probs[inds]


def stable_poses(part: Part3D) -> list[StablePose]:
    """The stable poses of ``part`` on a horizontal plane, most probable first.

    Computed on the part's convex hull (:attr:`Part3D.hull`), O(F log F) in its faces.
    """
    transforms, probs = _compute_stable_poses(part.hull, np.asarray(part.com, dtype=float))
    # T maps the part frame to a world frame where the facet lies on z = 0, so world -z
    # expressed in the part frame (minus T's third rotation row) is the facet's outward normal.
    normals = -transforms[:, 2, :3]
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    heights = transforms[:, 2, :3] @ np.asarray(part.com, dtype=float) + transforms[:, 2, 3]
    # already most probable first (ties by normal)
    return list(map(StablePose, list(normals), heights.tolist(), probs.tolist(), list(transforms)))


def match_rest_pose(poses: list[StablePose], down_in_part: np.ndarray) -> tuple[int, float]:
    """The stable pose whose facet normal is nearest the measured down direction.

    Args:
        poses: from :func:`stable_poses`.
        down_in_part: world -z expressed in the part frame (unit), shape (3,).

    Returns:
        (index into ``poses``, angle between the two directions in radians).
    """
    d = np.asarray(down_in_part, dtype=float)
    d = d / np.linalg.norm(d)
    cosines = np.array([float(np.clip(np.dot(p.normal, d), -1.0, 1.0)) for p in poses])
    i = int(np.argmax(cosines))
    return i, float(np.arccos(cosines[i]))
