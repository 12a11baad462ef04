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


# A part at rest on a facet tilts only by contact-penetration differences across the facet
# (< 0.1 mm over >= 10 mm): 0.02 rad, the scenario's own ANGLE_TOLERANCE_RAD.
REST_TILT_TOLERANCE_RAD = 0.02


def _rotation(q_wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = q_wxyz / np.linalg.norm(q_wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.mark.parametrize("part", ["box", "l-block"])
def test_recording_is_deterministic_and_rests_in_the_predicted_pose(part, tmp_path):
    from feedsim.parts3d import load_part3d
    from feedsim.parts3d.stable import stable_poses
    from feedsim.recording.reader import read_recording

    over = {"part": part}
    a = run_scenario("drop-test", seed=4, overrides=over, out=tmp_path / "a.mcap")
    run_scenario("drop-test", seed=4, overrides=over, out=tmp_path / "b.mcap")
    c = run_scenario("drop-test", seed=5, overrides=over, out=tmp_path / "c.mcap")
    bytes_a = (tmp_path / "a.mcap").read_bytes()
    assert bytes_a == (tmp_path / "b.mcap").read_bytes()  # same seed: byte-identical recording
    assert bytes_a != (tmp_path / "c.mcap").read_bytes()

    rec_a, rec_c = read_recording(tmp_path / "a.mcap"), read_recording(tmp_path / "c.mcap")
    i = rec_a.frame_names.index("part")
    # Another seed releases the part in another orientation (first frame), > 0.1 rad apart.
    q0a, q0c = rec_a.quaternions_wxyz[0, i], rec_c.quaternions_wxyz[0, i]
    assert 2 * np.arccos(min(1.0, abs(float(np.dot(q0a, q0c))))) > 0.1
    released = next(e for e in rec_a.events if e.get("kind") == "released")
    np.testing.assert_allclose(q0a, released["data"]["quat_wxyz"], atol=1e-12)  # the first frame is the release

    # The final recorded orientation is one of trimesh's stable poses up to a turn about world z:
    # R_sim @ T_i^T maps z to z (T_i: trimesh's part-to-world rotation resting on that facet).
    poses = stable_poses(load_part3d(part))
    for rec, summary in ((rec_a, a), (rec_c, c)):
        R = _rotation(rec.quaternions_wxyz[-1, i])
        T = poses[summary["metrics"]["rest_pose_index"]].transform[:3, :3]
        z_after = (R @ T.T) @ np.array([0.0, 0.0, 1.0])
        tilt = float(np.arccos(np.clip(z_after[2], -1.0, 1.0)))
        assert tilt <= REST_TILT_TOLERANCE_RAD, (part, summary["seed"], tilt)
        # ... and no other stable pose fits as well: the index names the pose the part is in.
        tilts = [np.arccos(np.clip(((R @ p.transform[:3, :3].T) @ [0, 0, 1])[2], -1, 1)) for p in poses]
        assert int(np.argmin(tilts)) == summary["metrics"]["rest_pose_index"] or min(tilts) == tilt
