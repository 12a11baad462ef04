"""drop-test: the MuJoCo rest pose is one of the predicted stable poses."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.parts3d import builtin_names
from feedsim.parts3d.stable import StablePose
from feedsim.runner import run_scenario


@pytest.mark.parametrize("part", builtin_names())
@pytest.mark.parametrize("seed", [0, 11])
def test_rest_pose_matches_prediction(part, seed):
    s = run_scenario("drop-test", seed=seed, overrides={"part": part}, record=False)
    failed = [c for c in s["checks"] if not c["passed"]]
    assert not failed, failed


def test_user_mesh_with_com_override(tmp_path):
    from feedsim.parts3d import load_part3d

    path = tmp_path / "prism.ply"
    load_part3d("tri-prism").mesh.export(path)
    s = run_scenario("drop-test", seed=3, overrides={"part": str(path), "com": "0,0,0.01"}, record=False)
    assert s["passed"], s["checks"]


def test_checks_fail_when_prediction_is_wrong(monkeypatch):
    """The checks are live: a predictor that is off by 1 mm in height is caught."""
    import sys

    from feedsim.registry import get_scenario

    get_scenario("drop-test")  # the registry imports the script as feedsim_scenarios.drop_test
    drop = sys.modules["feedsim_scenarios.drop_test"]

    real = drop.stable_poses

    def biased(part):
        return [StablePose(p.normal, p.height_m + 1e-3, p.probability, p.transform) for p in real(part)]

    monkeypatch.setattr(drop, "stable_poses", biased)
    s = run_scenario("drop-test", seed=0, record=False)
    by_name = {c["name"]: c for c in s["checks"]}
    assert not by_name["rest_com_height_m"]["passed"]


def test_different_seeds_give_different_orientations():
    a = run_scenario("drop-test", seed=1, record=False)
    b = run_scenario("drop-test", seed=2, record=False)
    assert a["metrics"]["settle_time_s"] != b["metrics"]["settle_time_s"] or not np.isclose(
        a["metrics"]["com_height_error_m"], b["metrics"]["com_height_error_m"], rtol=0, atol=1e-12
    )
