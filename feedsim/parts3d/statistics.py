"""Compare rest-pose frequencies from simulated drops with the predicted probabilities."""

from __future__ import annotations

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
