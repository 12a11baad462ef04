"""Planar validation at scale: the R-tree crossing finder agrees with all-pairs, memory stays O(n)."""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest

from feedsim.errors import InputError
from feedsim.planar import make_part
from feedsim.planar.validation import _segments_intersect, check_simple


def _brute_force_message(ring: np.ndarray) -> str | None:
    """The first crossing by testing every pair of non-adjacent edges (the former O(n^2) method)."""
    n = len(ring)
    nxt = np.roll(ring, -1, axis=0)
    scale = float(np.max(np.ptp(ring, axis=0)))
    tol = 1e-12 * scale * scale
    i_idx, j_idx = np.triu_indices(n, k=2)
    keep = ~((i_idx == 0) & (j_idx == n - 1))
    i_idx, j_idx = i_idx[keep], j_idx[keep]
    hit = _segments_intersect(ring[i_idx], nxt[i_idx], ring[j_idx], nxt[j_idx], tol)
    if not hit.any():
        return None
    k = int(np.argmax(hit))
    i, j = int(i_idx[k]), int(j_idx[k])
    return f"self-intersecting at vertex {j} (edge {i}-{(i + 1) % n} meets edge {j}-{(j + 1) % n})"


def test_crossing_finder_matches_all_pairs_on_random_polygons():
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(300):
        n = int(rng.integers(4, 14))
        ring = rng.uniform(-0.02, 0.02, size=(n, 2))
        expected = _brute_force_message(ring)
        try:
            check_simple(ring)
            got = None
        except InputError as exc:
            got = str(exc)
        if expected is not None and got is not None and "fold" not in got:
            assert expected in got, (ring.tolist(), expected, got)
            compared += 1
        if expected is None:
            assert got is None or "fold" in got or "zero area" in got or "repeated" in got, got
    assert compared > 100  # most random polygons cross: the comparison is not vacuous


def _circle(n: int) -> np.ndarray:
    t = 2 * math.pi * np.arange(n) / n
    return 0.02 * np.c_[np.cos(t), np.sin(t)]


@pytest.mark.parametrize("cross", [False, True])
def test_10k_vertex_polygon_validates_in_linear_memory(cross):
    ring = _circle(10_000)
    if cross:
        ring[[5000, 5001]] = ring[[5001, 5000]]
    tracemalloc.start()
    try:
        if cross:
            with pytest.raises(InputError, match="self-intersecting at vertex 5001"):
                make_part("c", ring)
        else:
            assert make_part("c", ring).area_m2 == pytest.approx(math.pi * 0.02**2, rel=1e-6)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # An n x n float array alone is 800 MB at n = 10,000; O(n) work stays within a few MB (50 MB bound).
    assert peak < 50e6, peak


def test_many_holes_checked_with_a_tree():
    outer = [[0, 0], [1, 0], [1, 1], [0, 1]]
    holes = [[[x, y], [x + 0.02, y], [x + 0.02, y + 0.02], [x, y + 0.02]]
             for x in np.arange(0.05, 0.95, 0.04) for y in np.arange(0.05, 0.95, 0.04)]
    part = make_part("sieve", outer, holes)
    assert len(part.holes) == len(holes)
    holes.append([[0.06, 0.06], [0.08, 0.06], [0.08, 0.08]])  # inside the first hole's square
    with pytest.raises(InputError, match=f"holes 0 and {len(holes) - 1} overlap"):
        make_part("sieve", outer, holes)
