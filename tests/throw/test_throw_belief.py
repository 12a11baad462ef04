"""Set-valued throw maps (feedsim/throw/belief.py) and the bracket's design diagnosis."""

from __future__ import annotations

import math

import numpy as np

from feedsim.throw.belief import CellMap, funnel_search, propagate_intervals
from feedsim.throw.design import _try_schedule, domain_grid
from feedsim.throw.part import load_throw_part
from feedsim.throw.throwmap import ThrowSettings, throw_map


def _inside(e, r, belief, tol):
    be, lo, hi = belief
    return np.array([np.any((be == x) & (lo - tol <= y) & (y <= hi + tol)) for x, y in zip(e, r, strict=True)])


def test_interval_belief_contains_every_thrown_state():
    # soundness of the interval image: random states of the belief, thrown by the exact map, land inside
    part = load_throw_part("1jag-bracket")
    h = -0.005
    edges, lo, hi = np.array([0, 1, 4]), np.array([0.30, 0.40, 0.25]), np.array([0.34, 0.45, 0.50])
    rates = np.radians([80.0, 77.0, 95.0])
    rng = np.random.default_rng(4)
    k = rng.integers(0, 3, 400)
    e, r = edges[k], rng.uniform(lo[k], hi[k])
    b = (edges, lo, hi)
    for td in rates:
        b = propagate_intervals(part, *b, h, [td])
        res = throw_map(part, e, r, ThrowSettings(h=h, theta_dot=float(td)))
        e, r = res.edge1, res.r1_m
        # 0.1 mm: the sampling step is 0.5 mm and a branch's image is joined between samples only
        assert np.all(_inside(e, r, b, 1e-4))
    # an interval thrown off the arm is reported as a failure, not clipped (edge 0, R 0.70-0.75 m at 160 deg/s
    # lands at ~0.82 m, beyond the 0.80 m reach)
    assert propagate_intervals(part, [0], [0.70], [0.75], h, [math.radians(160.0)]) is None


def test_cell_successors_hold_noisy_landings():
    # every state of a cell, thrown and then moved by up to the landing error, is in the cell's successors
    part = load_throw_part("1jag-triangle")
    h = -0.005
    rates = np.radians([75.0, 80.0, 85.0])
    cm = CellMap(part, h, rates, cell_m=0.002, noise_m=0.002)
    rng = np.random.default_rng(5)
    cells = rng.integers(0, cm.N, 300)
    e = cm.cell_edge[cells]
    r = cm.cell_lo[cells] + rng.uniform(0, cm.cell_m, 300)
    for q, td in enumerate(rates):
        res = throw_map(part, e, r, ThrowSettings(h=h, theta_dot=float(td)), r_min=cm.rmin)
        for c, ok, e1, r1 in zip(cells, res.valid & (res.r1_m <= 0.8), res.edge1, res.r1_m, strict=True):
            b = np.zeros(cm.N + 1, dtype=bool)
            b[c] = True
            succ = cm.successors(b)[q]
            if not ok:
                assert succ[cm.FAIL]
                continue
            for err in (-0.0019, 0.0, 0.0019):  # within the +-2 mm landing error
                assert succ[cm.cell_of(np.array([e1]), np.array([r1 + err]))[0]]


def test_funnel_search_synchronises_two_clusters_of_the_triangle():
    # two narrow clusters on the triangle's edges 0 and 2 (where its cycle at 80 deg/s puts one throw
    # each): the search finds rates that put both on edge 1, and the exact map agrees on dense samples
    part = load_throw_part("1jag-triangle")
    h = -0.005
    rates = np.radians(np.arange(60.0, 120.01, 2.0))
    cm = CellMap(part, h, rates, cell_m=0.002, noise_m=0.001)
    b0 = cm.from_intervals(np.array([0, 2]), np.array([0.672, 0.652]), np.array([0.676, 0.656]))
    res = funnel_search(cm, b0, 1, max_expansions=300)
    assert res.rates is not None and len(res.rates) >= 1
    e = np.repeat([0, 2], 50)
    r = np.concatenate([np.linspace(0.672, 0.676, 50), np.linspace(0.652, 0.656, 50)])
    for td in res.rates:
        out = throw_map(part, e, r, ThrowSettings(h=h, theta_dot=td))
        assert np.all(out.valid)
        e, r = out.edge1, out.r1_m
    assert np.all(e == 1)


def test_bracket_gather_at_top_rate_throws_states_off_the_arm():
    # the bracket's schedule failed here, on the gather's first throw, not in its funnel: at 160 deg/s the
    # domain's edge-0 states near R 0.70-0.75 m land beyond the arm's 0.80 m reach; 140 deg/s gathers
    part = load_throw_part("1jag-bracket")
    h = -0.005
    td_range = (math.radians(20.0), math.radians(160.0))
    sched, rec = _try_schedule(
        part, 4, h, math.radians(160.0), math.radians(80.0), td_range, -2.2, 1.0, 40, 0.002, 0, 0.8
    )
    assert sched is None and rec["stage"] == "gather" and "throw 1 " in rec["why"]
    e0, r0 = domain_grid(part, h, 1.0, 40)
    res = throw_map(part, e0, r0, ThrowSettings(h=h, theta_dot=math.radians(160.0)))
    off = res.valid & (res.r1_m > 0.8)
    assert off.any() and set(e0[off].tolist()) == {0}
    assert 0.69 < r0[off].min() and r0[off].max() < 0.76
