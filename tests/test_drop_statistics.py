"""Monte-Carlo: simulated rest-pose frequencies agree with trimesh's stable-pose probabilities.

The quasi-static prediction and the dynamic MuJoCo drops are compared per
stable-pose height class (symmetric faces are indistinguishable).  The bound
is twice the sampling-noise scale 0.5 * sqrt(K / N) of the total-variation
distance for K classes and N drops: a wrong centre of mass or stable set gives
TV > 0.3, measured model error is < 0.06 at N = 200 (benchmarks/bench_drop_statistics.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.parts3d import builtin_names, load_part3d
from feedsim.parts3d.stable import stable_poses
from feedsim.parts3d.statistics import group_by_height, total_variation
from feedsim.runner import run_scenario


def _tv(part: str, drops: int) -> tuple[float, float]:
    poses = stable_poses(load_part3d(part))
    counts = np.zeros(len(poses))
    for seed in range(drops):
        s = run_scenario("drop-test", seed=seed, overrides={"part": part}, record=False)
        counts[s["metrics"]["rest_pose_index"]] += 1
    h = np.array([p.height_m for p in poses])
    _, pred = group_by_height(h, np.array([p.probability for p in poses]))
    _, sim = group_by_height(h, counts / drops)
    bound = 2 * 0.5 * np.sqrt(len(pred) / drops)
    return total_variation(pred, sim), bound


def test_group_by_height_and_tv():
    classes, sums = group_by_height(np.array([0.02, 0.01, 0.02, 0.01]), np.array([0.1, 0.2, 0.3, 0.4]))
    np.testing.assert_allclose(classes, [0.01, 0.02])
    np.testing.assert_allclose(sums, [0.6, 0.4])
    assert total_variation([0.5, 0.5], [1.0, 0.0]) == pytest.approx(0.5)


@pytest.mark.parametrize("part", ["box", "l-block"])
def test_drop_frequencies_small_sample(part):
    tv, bound = _tv(part, 60)
    assert tv <= bound, (tv, bound)


@pytest.mark.slow
@pytest.mark.parametrize("part", builtin_names())
def test_drop_frequencies_full(part):
    tv, bound = _tv(part, 300)
    assert tv <= bound, (tv, bound)
