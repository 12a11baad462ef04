"""The rate-schedule design on the MuJoCo arm: random initial states end on the designed edge."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.cli import main
from feedsim.throw.design import design_throw
from feedsim.throw.plant import confirm_design
from feedsim.throw.plots import plot_design


def test_one_random_state_through_the_schedule_on_the_arm(triangle_schedule):
    # a small seeded sample in CI (one state, every throw of the schedule); the full 50 run slow below
    part, d = triangle_schedule
    sim = confirm_design(part, 1, d.schedule.h, d.schedule.rates(), n_states=1, seed=3)
    assert sim["throws"] == d.throws
    assert sim["predicted_success_rate"] == 1.0
    assert sim["success_rate"] == 1.0, sim["disagreements"]
    assert sim["same_edge_fraction"] >= 0.95  # the scenario goal: >= 95 % same landing edge
    assert sim["median_abs_dr1_m"] < 0.003  # the comparison goal: median |dR1| <= 3 mm


def test_design_plot_is_written(triangle_schedule, tmp_path):
    part, d = triangle_schedule
    fixed = design_throw(
        part, 1, theta_dot_range=(1.0, 2.0), h_range=(-0.004, 0.0), n_theta_dot=2, n_h=2, n_throws=120, tail=50
    )
    out = plot_design(part, 1, fixed, d.schedule.h, d.schedule.rates(), tmp_path / "d.png", n_states=6)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000  # two panels, not an empty canvas


@pytest.mark.slow
def test_cli_design_confirmed_from_50_random_states(capsys):
    assert main(["throw", "design", "1jag-triangle", "--edge", "1", "--sim", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["kind"] == "rate_schedule" and p["theta_dot"] is None and p["throws"] == p["schedule"]["throws"]
    sim = p["sim"]
    assert sim["states"] == 50 and sim["predicted_success_rate"] == 1.0
    # >= 48/50: every miss must be traced to a throw where MuJoCo and the map disagree
    assert sim["success_rate"] >= 0.96, sim["disagreements"]
    assert all(d["first_disagreeing_throw"] is not None for d in sim["disagreements"])
    assert sim["same_edge_fraction"] >= 0.95 and sim["median_abs_dr1_m"] < 0.003
    assert np.isclose(p["sim_success_rate"], sim["success_rate"])
