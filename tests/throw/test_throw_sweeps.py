"""Issue 11 item 4 through the sweep engine: the map-comparison grid (``1jag-map``) and the basin (``1jag-basin``).

CI runs a small seeded sample of each through :func:`feedsim.validation.engine.run_sweep`; the full
grid (36 triangle + 48 bracket throws) and the 50-state basin are ``slow``.
"""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.validation.engine import run_sweep

# issue 11, item 4's goals
SAME_EDGE_GOAL = 0.95  # >= 95 % of the throws land on the same edge
MEDIAN_DR1_GOAL_M = 0.003  # median |dR1| <= 3 mm


def _sweep(tmp_path, scenario: str, seeds: range, sets: dict | None = None, workers: int = 1):
    res = run_sweep(scenario, seeds, out=tmp_path / f"{scenario}.parquet", sets=sets or {}, workers=workers)
    assert res.summary["errors"] == 0
    assert [r["seed"] for r in res.rows] == list(seeds)
    return res


def _map_goals(res, states: int) -> None:
    rows = res.rows
    assert {r["metric.grid_states"] for r in rows} == {states}
    same = np.array([r["check.landing_edge.passed"] for r in rows])
    assert np.mean(same) >= SAME_EDGE_GOAL
    dr = np.array([r["metric.abs_dr1_m"] for r in rows if r["check.landing_edge.passed"]], dtype=float)
    assert np.median(dr) <= MEDIAN_DR1_GOAL_M
    # the sweep's own statistics are those of the rows: median |predicted - simulated| of r1_m
    assert res.summary["checks"]["r1_m"]["abs_error_median"] == pytest.approx(np.median(dr), abs=1e-12)


def test_map_grid_sample_through_the_sweep_engine(tmp_path):
    # grid states 0, 9, 18, 27 of the triangle's 36 (12 radii per edge): small and large R on edges 0, 1, 2
    res = _sweep(tmp_path, "1jag-map", range(0, 36, 9))
    _map_goals(res, 36)
    assert [r["metric.initial_edge"] for r in res.rows] == [0, 0, 1, 2]
    kinds = {r["check.jog_or_flip.simulated"] for r in res.rows}
    assert kinds == {'"jog"', '"flip"'}  # the sample throws both a jog and a flip (JSON text cells)
    assert all(r["check.jog_or_flip.passed"] for r in res.rows)


def test_basin_sample_through_the_sweep_engine(tmp_path):
    # seeds 21 and 27 of `feedsim sweep 1jag-basin --seeds 0:50`: (1, 0.719 m) and (2, 0.604 m), two of the
    # shortest runs (79 throws: a short transient plus 8 cycles); the slow test runs all 50
    res = _sweep(tmp_path, "1jag-basin", range(21, 28, 6))
    assert [(r["metric.initial_edge"], round(r["metric.initial_r_m"], 3)) for r in res.rows] == [(1, 0.719), (2, 0.604)]
    for r in res.rows:
        assert r["check.cycle_edge_sequence.passed"]  # the MuJoCo arm reaches the analytic cycle 1 -> 0 -> 2
        assert r["check.throws_per_cycle.passed"]  # throws per cycle within 1 of the analytic value
        assert r["metric.same_edge_fraction"] >= SAME_EDGE_GOAL
        assert r["metric.median_abs_dr1_m"] <= MEDIAN_DR1_GOAL_M


@pytest.mark.slow
@pytest.mark.parametrize(("part", "states"), [("1jag-triangle", 36), ("1jag-bracket", 48)])
def test_map_full_grid_through_the_sweep_engine(tmp_path, part, states):
    res = _sweep(tmp_path, "1jag-map", range(states), {"part": part}, workers=2)
    _map_goals(res, states)


@pytest.mark.slow
def test_basin_fifty_states_reach_the_analytic_cycle(tmp_path):
    res = _sweep(tmp_path, "1jag-basin", range(50), workers=2)
    starts = {(r["metric.initial_edge"], r["metric.initial_r_m"]) for r in res.rows}
    assert len(starts) == 50  # 50 distinct initial states (the seeds index a shuffle of the grid)
    # >= 50 initial states converge to the analytic cycle on the MuJoCo arm (Figs. 6-7)
    assert all(r["check.cycle_edge_sequence.passed"] for r in res.rows)
    assert all(r["metric.same_edge_fraction"] >= SAME_EDGE_GOAL for r in res.rows)
