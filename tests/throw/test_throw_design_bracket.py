"""The bracket's throw design: why no schedule is found (the reported obstruction is a property of the map)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from feedsim.cli import main
from feedsim.throw.design import _try_schedule, domain_grid, run_schedule
from feedsim.throw.part import load_throw_part
from feedsim.throw.throwmap import ThrowSettings, edge_ranges


def test_bracket_funnel_stalls_with_edge_1_behind_edge_4():
    # gather at 140 deg/s (160 throws states off the arm), ramp and hold at 80 deg/s, then the greedy funnel
    # on the 40-radii grid (exact map): it ends with states on edges 1 and 4 only, and the edge-1 states sit
    # too far inside for any rate to flip them while edge 4 jogs (min R_1 / max R_4 below
    # R_flip^1 / R_flip^4 at every funnel rate)
    part = load_throw_part("1jag-bracket")
    h = -0.005
    td_range = (math.radians(20.0), math.radians(160.0))
    args = (part, 4, h, math.radians(140.0), math.radians(80.0), td_range, -2.2, 1.0)
    sched, rec = _try_schedule(*args, 40, 0.002, 0, 0.8)
    assert sched is None and rec["stage"] == "funnel"
    tb = rec["two_band"]
    assert (tb["hub_edge"], tb["other_edge"]) == (4, 1)
    assert tb["ratio"] < tb["r_flip_ratio_min"] <= tb["r_flip_ratio_max"] < 1.0
    # the R_flip ratio checked independently at the slow rate itself (Prop. 4.3's thresholds, edge_ranges)
    er = edge_ranges(part, ThrowSettings(h=h, theta_dot=math.radians(80.0)), n=100)
    ratio80 = er[1].r_flip / er[4].r_flip
    assert tb["r_flip_ratio_min"] - 1e-9 <= ratio80 <= tb["r_flip_ratio_max"] + 1e-9
    # on a sparser grid (15 radii) the same funnel "works" after one throw, but a denser grid finds the
    # states it missed: that is why a schedule is accepted only after the 100-radii verification
    sparse, _ = _try_schedule(*args, 15, 0.002, 0, 0.8)
    assert sparse is not None
    e0, r0 = domain_grid(part, h, 1.0, 100)
    end = run_schedule(part, e0, r0, h, sparse.rates())[0][-1]
    assert 0.9 < np.mean(end == 4) < 1.0 and set(end[end != 4].tolist()) <= {0, 1, 3}


@pytest.mark.slow
def test_cli_bracket_design_reports_none_with_the_reason(capsys):
    assert main(["throw", "design", "1jag-bracket", "--edge", "4", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["kind"] == "none" and p["theta_dot"] is None and p["throws"] is None
    stages = [a["stage"] for a in p["schedule_search"]]
    assert stages[0] == "gather" and "belief_search" in stages
    first = p["schedule_search"][0]
    assert np.isclose(first["gather_theta_dot"], math.radians(160.0)) and "off the arm" in first["why"]
    ob = p["obstruction"]
    assert ob["ratio"] < ob["r_flip_ratio_min"]
    assert "R_flip^1 / R_flip^4" in p["reason"]
