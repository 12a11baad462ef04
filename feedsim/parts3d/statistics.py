"""Compare rest-pose frequencies from simulated drops with the predicted probabilities (pure, no MuJoCo).

The drops themselves are a sweep of drop-test over seeds (``feedsim sweep drop-test
--seeds 0:N --set part=P``); :func:`compare_rest_poses` aggregates its
``metric.rest_pose_index`` column (see :mod:`feedsim.validation.drop_statistics`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def total_variation(p: np.ndarray, q: np.ndarray) -> float:
    """Total-variation distance 0.5 * sum |p - q| between two distributions (same support)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    return 0.5 * float(np.abs(p - q).sum())


def group_by_height(heights: np.ndarray, values: np.ndarray, *, tol_m: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Sum ``values`` over poses of equal centre-of-mass height (symmetric faces).

    Symmetric faces of a part cannot be told apart physically, so frequencies
    are compared per height class.

    Returns:
        (class heights (K,), summed values (K,)), heights ascending.
    """
    heights = np.asarray(heights, float)
    order = np.argsort(heights)
    classes: list[float] = []
    sums: list[float] = []
    for i in order:
        if classes and abs(heights[i] - classes[-1]) <= tol_m:
            sums[-1] += float(values[i])
        else:
            classes.append(float(heights[i]))
            sums.append(float(values[i]))
    return np.array(classes), np.array(sums)


@dataclass(frozen=True)
class RestPoseComparison:
    """Predicted vs simulated rest-pose frequencies of one part, per height class.

    Attributes:
        class_heights_m: (K,) centre-of-mass heights of the classes, ascending, m.
        predicted: (K,) trimesh's quasi-static probabilities summed per class.
        simulated: (K,) fraction of the drops that came to rest in each class.
        drops: number of drops counted.
        tv: total-variation distance between ``predicted`` and ``simulated``.
        noise_scale: 0.5 * sqrt(K / drops), the sampling-noise scale of ``tv``.
    """

    class_heights_m: np.ndarray
    predicted: np.ndarray
    simulated: np.ndarray
    drops: int
    tv: float
    noise_scale: float


def compare_rest_poses(poses, rest_pose_indices) -> RestPoseComparison:
    """Compare the rest poses of ``drops`` simulated drops with the stable-pose prediction.

    Args:
        poses: the part's :class:`~feedsim.parts3d.stable.StablePose` list (``stable_poses``).
        rest_pose_indices: (N,) index into ``poses`` of each drop's rest pose (drop-test's
            ``rest_pose_index`` metric, e.g. a sweep's ``metric.rest_pose_index`` column).
    """
    idx = np.asarray(rest_pose_indices, dtype=int)
    if idx.ndim != 1 or idx.size == 0:
        raise ValueError("rest_pose_indices must be a non-empty 1-D sequence")
    if idx.min() < 0 or idx.max() >= len(poses):
        raise ValueError(f"rest pose indices must be in [0, {len(poses)})")
    counts = np.bincount(idx, minlength=len(poses)).astype(float)
    heights = np.array([p.height_m for p in poses])
    classes, pred = group_by_height(heights, np.array([p.probability for p in poses]))
    _, sim = group_by_height(heights, counts / idx.size)
    return RestPoseComparison(
        class_heights_m=classes,
        predicted=pred,
        simulated=sim,
        drops=int(idx.size),
        tv=total_variation(pred, sim),
        noise_scale=0.5 * float(np.sqrt(len(classes) / idx.size)),
    )
