"""§6 throw design: the fixed-setting verdict, the release-rate schedule, and their contract fields."""

from __future__ import annotations

import math

import numpy as np

from feedsim.throw.design import (
    ARM_REACH_M,
    _evaluate,
    design_throw,
    domain_grid,
    random_states,
    run_schedule,
)
from feedsim.throw.part import load_throw_part
from feedsim.throw.throwmap import ThrowSettings, edge_ranges, initial_grid, iterate


def test_no_single_edge_limit_set_for_the_triangle_in_a_small_grid():
    part = load_throw_part("1jag-triangle")
    d = design_throw(part, 1, theta_dot_range=(1.0, 2.0), h_range=(-0.004, 0.0), n_theta_dot=2, n_h=2)
    p = d.as_payload()
    for key in ("part", "edge", "theta_dot", "h", "throws", "converged_fraction"):
        assert key in p
    assert p["theta_dot"] is None and "reason" in p and p["settings_tried"] == 4
    assert d.reason and "edge 1" in d.reason
    assert 0.0 < d.closest["edge_share"] < 1.0  # the cycle visits edge 1, but not only edge 1
    assert len(d.scan) == 4
    # the finite horizon: on a dense grid no throw n has every state on edge 1 (docs/throw.md: the
    # invariance argument); this is a measured property of the map, not built into the check
    assert d.closest["finite_horizon_share"] < 1.0


def test_evaluation_share_matches_the_iterated_map():
    # the closest setting's shares equal direct counts over the same iteration
    part = load_throw_part("1jag-triangle")
    s = ThrowSettings()
    ok, share, throws, conv, (fh_share, fh_n) = _evaluate(part, 1, s, 3, 250, 100)
    assert not ok and throws is None and conv == 0.0
    r_hi = max(er.r_max for er in edge_ranges(part, s, n=60).values())
    e0, r0 = initial_grid(part, s, 3, r_hi=r_hi)
    tr = iterate(part, e0, r0, s, 250)
    assert share == float(np.mean(tr.edges[-100:] == 1))
    # finite horizon: no single throw n of the tail has the whole grid on edge 1 (the cycle's
    # states keep their phases), and the best n is the one counted
    assert fh_share == float(np.mean(tr.edges[fh_n] == 1)) < 1.0


def test_rate_schedule_ends_every_initial_state_on_edge_1(triangle_schedule):
    part, d = triangle_schedule
    assert d is not None
    sch = d.schedule
    assert [p.purpose for p in sch.phases][:3] == ["gather", "ramp", "hold"]
    rates = sch.rates()
    assert len(rates) == d.throws == sch.throws
    lo, hi = math.radians(20.0), math.radians(160.0)  # the default actuator bounds, rad/s
    assert np.all((rates >= lo - 1e-12) & (rates <= hi + 1e-12))
    # states the search never saw: 100 random initial states over the whole domain, exact map
    e0, r0 = random_states(part, sch.h, 1.0, 100, seed=7)
    edges, radii = run_schedule(part, e0, r0, sch.h, rates)
    assert np.all(edges[-1] == 1)
    assert np.all(radii <= ARM_REACH_M)  # nothing runs off the arm on the way
    # and with +-2 mm random landing errors after every throw (other seeds than the search's)
    for seed in (11, 12):
        assert np.all(run_schedule(part, e0, r0, sch.h, rates, noise_m=0.002, seed=seed)[0][-1] == 1)


def test_the_funnel_throws_do_the_collapse(triangle_schedule):
    # without its funnel throws the same schedule leaves states on the other edges of the cycle, and
    # holding the slow rate instead of funnelling does not synchronise them either
    part, d = triangle_schedule
    sch = d.schedule
    n_funnel = sum(1 for p in sch.phases if p.window is not None)
    assert n_funnel >= 1
    e0, r0 = domain_grid(part, sch.h, 1.0, 30)
    rates = sch.rates()
    before = run_schedule(part, e0, r0, sch.h, rates[:-n_funnel])[0][-1]
    assert np.mean(before == 1) < 0.95
    slow = rates[len(rates) - n_funnel - 1]
    held = run_schedule(part, e0, r0, sch.h, np.concatenate([rates[:-n_funnel], np.full(n_funnel, slow)]))[0][-1]
    assert np.mean(held == 1) < 1.0


def test_funnel_windows_contain_their_rates(triangle_schedule):
    _, d = triangle_schedule
    for p in d.schedule.phases:
        if p.window is not None:
            assert p.window[0] <= p.theta_dot_start <= p.window[1]
    assert 0.0 <= d.rate_margin < 0.1


def test_payload_fields(triangle_schedule):
    _, d = triangle_schedule
    p = d.as_payload()
    assert p["throws"] == d.throws and len(p["theta_dot_per_throw"]) == d.throws
    assert p["converged_fraction"] == 1.0 and p["robust_fraction"] == 1.0
    assert set(p["rate_error_fraction"]) == {"0.990", "0.974"}
