"""Stable resting poses of a rigid part on a horizontal plane.

A part at rest on a plane lies on a facet of its convex hull; the pose is
statically stable when the centre of mass projects strictly inside that facet.
trimesh's ``compute_stable_poses`` finds these facets and estimates the
probability of each from the hull geometry (a quasi-static drop model).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


def stable_poses(part: Part3D) -> list[StablePose]:
    """The stable poses of ``part`` on a horizontal plane, most probable first."""
    transforms, probs = part.mesh.compute_stable_poses(center_mass=part.com, sigma=0.0, n_samples=1)
    poses = []
    for T, p in zip(transforms, probs, strict=True):
        # T maps the part frame to a world frame where the facet lies on z = 0, so
        # world -z expressed in the part frame is the facet's outward normal.
        normal = -T[:3, :3].T @ np.array([0.0, 0.0, 1.0])
        height = float((T[:3, :3] @ part.com + T[:3, 3])[2])
        unit = normal / np.linalg.norm(normal)
        poses.append(StablePose(normal=unit, height_m=height, probability=float(p), transform=T))
    poses.sort(key=lambda s: -s.probability)
    return poses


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
