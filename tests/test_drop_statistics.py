"""Monte-Carlo: simulated rest-pose frequencies agree with trimesh's stable-pose probabilities.

The drops are a sweep of drop-test over seeds (feedsim.validation); the quasi-static
prediction and the dynamic MuJoCo drops are compared per stable-pose height class
(symmetric faces are indistinguishable).  The bound is twice the sampling-noise scale
0.5 * sqrt(K / N) of the total-variation distance for K classes and N drops: a wrong
centre of mass or stable set gives TV > 0.3; at N = 200 released just clear of the plate
every built-in part is within 1.01 x the noise scale (benchmarks/bench_drop_statistics.py).
CI runs 60 seeded drops of two parts from the default height; the full set (every built-in
part, 300 drops, released at 0 mm) is marked slow.
"""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.parts3d import builtin_names, load_part3d
from feedsim.parts3d.stable import stable_poses
from feedsim.parts3d.statistics import compare_rest_poses, group_by_height, total_variation
from feedsim.validation.drop_statistics import drop_rest_pose_study


def test_group_by_height_and_tv():
    classes, sums = group_by_height(np.array([0.02, 0.01, 0.02, 0.01]), np.array([0.1, 0.2, 0.3, 0.4]))
    np.testing.assert_allclose(classes, [0.01, 0.02])
    np.testing.assert_allclose(sums, [0.6, 0.4])
    assert total_variation([0.5, 0.5], [1.0, 0.0]) == pytest.approx(0.5)


def test_compare_rest_poses_counts_per_class():
    poses = stable_poses(load_part3d("box"))  # 6 faces, 3 height classes of 2 faces each
    heights = np.array([p.height_m for p in poses])
    lowest = np.flatnonzero(np.isclose(heights, heights.min()))
    c = compare_rest_poses(poses, [lowest[0]] * 3 + [lowest[1]])  # all four drops on the lowest class
    assert c.drops == 4 and len(c.class_heights_m) == 3
    np.testing.assert_allclose(c.simulated, [1.0, 0.0, 0.0])
    assert c.tv == pytest.approx(1.0 - c.predicted[0])
    with pytest.raises(ValueError):
        compare_rest_poses(poses, [len(poses)])


@pytest.mark.parametrize("part", ["box", "l-block"])
def test_drop_frequencies_small_sample(part, tmp_path):
    c, summary = drop_rest_pose_study(part, range(60), out=tmp_path / f"{part}.parquet")
    assert summary["errors"] == 0 and c.drops == 60
    assert c.tv <= 2 * c.noise_scale, (c.tv, c.noise_scale, c.predicted, c.simulated)


@pytest.mark.slow
@pytest.mark.parametrize("part", builtin_names())
def test_drop_frequencies_full(part, tmp_path):
    # Released just clear of the plate: the quasi-static situation trimesh's probabilities model.
    # From the default 30 mm the wedge and the stepped block land measurably more often in their
    # lowest poses than predicted (TV 1.7 x the noise scale at 200 drops; docs/sweeps.md).
    c, summary = drop_rest_pose_study(part, range(300), drop_height_m=0.0, out=tmp_path / f"{part}.parquet")
    assert summary["errors"] == 0
    assert c.tv <= 2 * c.noise_scale, (c.tv, c.noise_scale, c.predicted, c.simulated)
