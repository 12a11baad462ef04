"""Must reproduce: Proposition 4.3's structure and the §5 limit cycles on the built-in parts."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from feedsim.throw.part import load_throw_part
from feedsim.throw.throwmap import (
    GRID_MARGIN_M,
    ThrowSettings,
    edge_ranges,
    find_cycle,
    limit_set,
    r_grasp_all,
    r_min_all,
    throw_map,
)

S = ThrowSettings()  # §5: g = -2.2 m/s^2, h = -0.0025 m, theta_dot = 80 deg/s


@pytest.mark.parametrize("name", ["1jag-triangle", "1jag-bracket"])
def test_proposition_4_3_structure(name):
    part = load_throw_part(name)
    ranges = edge_ranges(part, S)
    rmin = r_min_all(part, S)
    rg = r_grasp_all(part, S)
    assert sorted(ranges) == part.stable_edges
    for i, er in ranges.items():
        # Prop. 4.3 with Prop. 3.3's R_grasp itself (not the domain's lower end max(R_grasp, R_clear))
        assert er.r_grasp == rg[i] and er.r_min == rmin[i]
        assert er.r_grasp < er.r_flip < er.r_max
        assert er.r_min < er.r_flip  # the flip threshold lies inside the map's domain
        # (i) jogs from [R_grasp, R_flip) move outward and stay below R_max
        rj = np.linspace(rmin[i] + GRID_MARGIN_M, er.r_flip, 200, endpoint=False)
        res = throw_map(part, np.full(len(rj), i), rj, S)
        assert res.valid.all() and res.jog.all()
        assert np.all(res.r1_m > rj)
        assert np.all(res.r1_m <= er.r_max + 1e-9)
        # (ii) flips from [R_flip, R_max] move inward, to another edge's [R_min, R_max]
        rf = np.linspace(er.r_flip, er.r_max, 100)
        res = throw_map(part, np.full(len(rf), i), rf, S)
        assert res.valid.all() and not res.jog.any()
        assert np.all(res.r1_m < rf)
        for j, r1 in zip(res.edge1, res.r1_m, strict=True):
            assert rmin[j] <= r1 <= ranges[int(j)].r_max + 1e-9


def test_triangle_cycle_jogs_on_one_edge_flips_through_the_others():
    part = load_throw_part("1jag-triangle")
    ls = limit_set(part, S, n_r=10)
    assert ls.cycle == (1, 0, 2)  # Fig. 5: jogs on 1, flip to 0, flip to 2, flip back to 1
    assert ls.converged_fraction == 1.0  # from every initial state of the grid (Fig. 6)
    assert 6.0 <= ls.throws_per_cycle <= 11.0  # "about 8 throws" (paper's triangle differs in size)
    # jogs only on edge 1 in the cycle: edges 0 and 2 are visited for one throw each
    tr = ls.trajectory
    for k in range(len(ls.r0_m)):
        e = tr.edges[-100:, k]
        runs = [len(list(g)) for key, g in itertools.groupby(e) if key in (0, 2)]
        assert max(runs[1:-1] or [1]) == 1


def test_bracket_longer_cycle_skips_the_unstable_edge():
    part = load_throw_part("1jag-bracket")
    assert part.stable_edges == [0, 1, 3, 4]  # edge 2 unstable, as in Fig. 4
    ls = limit_set(part, S, n_r=10)
    assert ls.cycle == (4, 3, 1, 0)  # Fig. 7: 4 -> 3 -> 1 -> 0 -> 4
    assert ls.converged_fraction == 1.0
    assert 20.0 <= ls.throws_per_cycle <= 30.0  # "about 25 throws"


def test_find_cycle_on_a_constructed_sequence():
    # visits 1 (3 throws), 0 (1), 2 (1), repeated: period (1, 0, 2), 5 throws per cycle
    pattern = [1, 1, 1, 0, 2]
    edges = np.array(pattern * 20 + [1])
    flip = np.array([edges[t + 1] != edges[t] for t in range(len(edges) - 1)])
    r = np.linspace(0.1, 0.2, len(edges))
    c = find_cycle(edges, r, flip, tail=60)
    assert c.edges == (1, 0, 2)
    assert c.throws_per_cycle == pytest.approx(5.0)
