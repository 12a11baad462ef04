"""Squeeze plans (chladni-orient, Goldberg's algorithm on the 2PHASE squeeze function) validated through the
sweep engine from random initial poses: success rate and final pose error against the plan (issue 10's
goal: 100 % success, orientation <= 1 deg, position <= 1 mm).

The plan's final orientation is unique (modulo the part's period); its final *position* along the last
squeeze line is not (section 5.3), so position is checked against the first-order prediction of the same
squeezes from the same start, after every squeeze.

Default: 20 seeds of R20's two-squeeze plan in one worker (~0.6 s CPU a run, ~12 s in all).  ``slow``:
200 seeds on both cores (the figures in docs/chladni.md).
"""

from __future__ import annotations

import math

import pyarrow.parquet as pq
import pytest

from feedsim.validation import run_sweep

THETA_GOAL_RAD = math.radians(1.0)  # issue 10's goal
POS_GOAL_M = 1e-3


def _assert_goal(out, res, n):
    rows = pq.read_table(out).to_pylist()
    assert res.summary["runs"] == n and len(rows) == n
    assert all(r["error"] is None for r in rows), [r["error"] for r in rows if r["error"]]
    assert all(r["passed"] for r in rows), [r["seed"] for r in rows if not r["passed"]]
    assert res.summary["pass_rate"] == 1.0
    th = max(r["metric.final_orientation_error_rad"] for r in rows)
    pos = max(r["metric.max_step_position_error_m"] for r in rows)
    step_th = max(r["metric.max_step_orientation_error_rad"] for r in rows)
    assert th <= THETA_GOAL_RAD and pos <= POS_GOAL_M and step_th <= THETA_GOAL_RAD, (th, pos, step_th)
    assert all(r["metric.squeezes"] == 2 for r in rows)  # R20's plan: two squeezes
    return rows


def test_sweep_orient_r20_20_seeds(tmp_path):
    out = tmp_path / "orient.parquet"
    res = run_sweep("chladni-orient", range(20), out=out, sets={"part": "R20"}, workers=1, progress=False)
    rows = _assert_goal(out, res, 20)
    # the seeds are distinct random starts (not one pose 20 times): the simulated times differ
    assert len({round(r["sim_time_s"], 3) for r in rows}) > 10


@pytest.mark.slow
def test_sweep_orient_r20_200_seeds(tmp_path):
    out = tmp_path / "orient200.parquet"
    res = run_sweep("chladni-orient", range(200), out=out, sets={"part": "R20"}, workers=2, progress=False)
    _assert_goal(out, res, 200)
