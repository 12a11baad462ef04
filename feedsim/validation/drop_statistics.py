"""drop-test's rest-pose statistics as a sweep over seeds plus an aggregate.

A sweep of ``drop-test`` over ``seeds`` for one part gives one rest pose per seed
(``metric.rest_pose_index``); :func:`feedsim.parts3d.statistics.compare_rest_poses`
compares their frequencies per height class with trimesh's quasi-static probabilities.
"""

from __future__ import annotations

from pathlib import Path

from feedsim.parts3d import load_part3d
from feedsim.parts3d.stable import stable_poses
from feedsim.parts3d.statistics import RestPoseComparison, compare_rest_poses
from feedsim.validation.engine import run_sweep


def drop_rest_pose_study(
    part: str,
    seeds: range,
    *,
    out: Path | str,
    drop_height_m: float | None = None,
    workers: int | None = None,
    executor: str = "local",
) -> tuple[RestPoseComparison, dict]:
    """Sweep drop-test for ``part`` over ``seeds`` and compare its rest poses with the prediction.

    Args:
        drop_height_m: release clearance (None: the scenario default).
        out: the sweep's Parquet file (resumable like any sweep).

    Returns:
        (the comparison, the sweep's summary).  Runs that raised are left out of the
        frequencies (the summary's ``errors`` counts them).
    """
    sets = {"part": part}
    if drop_height_m is not None:
        sets["drop_height_m"] = repr(float(drop_height_m))
    res = run_sweep("drop-test", seeds, sets=sets, out=out, workers=workers, executor=executor)
    indices = [r["metric.rest_pose_index"] for r in res.rows if r["error"] is None]
    return compare_rest_poses(stable_poses(load_part3d(part)), indices), res.summary
