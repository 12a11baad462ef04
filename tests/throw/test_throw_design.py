"""§6 throw design: the search's verdict and its contract fields."""

from __future__ import annotations

import numpy as np

from feedsim.throw.design import _evaluate, design_throw
from feedsim.throw.part import load_throw_part
from feedsim.throw.throwmap import ThrowSettings


def test_no_single_edge_limit_set_for_the_triangle_in_a_small_grid():
    part = load_throw_part("1jag-triangle")
    d = design_throw(part, 1, theta_dot_range=(1.0, 2.0), h_range=(-0.004, 0.0), n_theta_dot=2, n_h=2)
    p = d.as_payload()
    for key in ("part", "edge", "theta_dot", "h", "throws", "converged_fraction"):
        assert key in p
    assert p["theta_dot"] is None and "reason" in p and p["settings_tried"] == 4
    assert d.reason and "edge 1" in d.reason
    assert 0.0 < d.closest["edge_share"] < 1.0  # the cycle visits edge 1, but not only edge 1


def test_evaluation_share_matches_the_iterated_map():
    # the closest setting's share of throws on the edge equals a direct count over the same iteration
    part = load_throw_part("1jag-triangle")
    s = ThrowSettings()
    ok, share, throws, conv = _evaluate(part, 1, s, 3, 250, 100)
    assert not ok and throws is None and conv == 0.0
    from feedsim.throw.throwmap import edge_ranges, initial_grid, iterate

    r_hi = max(er.r_max for er in edge_ranges(part, s, n=60).values())
    e0, r0 = initial_grid(part, s, 3, r_hi=r_hi)
    tr = iterate(part, e0, r0, s, 250)
    assert share == float(np.mean(tr.edges[-100:] == 1))
