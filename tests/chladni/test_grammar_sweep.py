"""Grammar plans validated through the sweep engine: success rate and final pose error vs the
predicted unique pose (issue 10's goal: 100 % success, orientation <= 1 deg, position <= 1 mm).

Default: 20 seeds of R30's one-operator plan in one worker.  ``slow``: 200 seeds of R20's two-operator
plan on both cores (the figures in docs/chladni.md).
"""

from __future__ import annotations

import math

import pyarrow.parquet as pq
import pytest

from feedsim.validation import run_sweep


def _table(path):
    return pq.read_table(path).to_pylist()


def _assert_goal(rows, n):
    assert len(rows) == n
    assert all(r["error"] is None for r in rows), [r["error"] for r in rows if r["error"]]
    assert all(r["passed"] for r in rows), [r["seed"] for r in rows if not r["passed"]]
    pos = max(r["metric.final_position_error_m"] for r in rows)
    th = max(r["metric.final_orientation_error_rad"] for r in rows)
    assert pos <= 1e-3 and th <= math.radians(1.0), (pos, th)


def test_sweep_r30_20_seeds(tmp_path):
    out = tmp_path / "r30.parquet"
    res = run_sweep(
        "chladni-grammar", range(20), out=out, sets={"part": "R30", "samples": "11"}, workers=1, progress=False
    )
    assert res.summary["runs"] == 20
    _assert_goal(_table(out), 20)


@pytest.mark.slow
def test_sweep_r20_200_seeds(tmp_path):
    out = tmp_path / "r20.parquet"
    run_sweep("chladni-grammar", range(200), out=out, sets={"part": "R20"}, workers=2, progress=False)
    _assert_goal(_table(out), 200)
