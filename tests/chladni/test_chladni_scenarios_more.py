"""Seeded MuJoCo runs of chladni-orient, chladni-sort and chladni-pipeline."""

from __future__ import annotations

import pytest

from feedsim.errors import InputError
from feedsim.runner import run_scenario


def _run(name, seed, **overrides):
    s = run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, record=False)
    return s["metrics"], {c["name"]: c for c in s["checks"]}


def test_sort_small_right_large_left():
    m, checks = _run("chladni-sort", 0)
    assert all(c["passed"] for c in checks.values()), checks
    assert m["small_final_x_m"] > 0 > m["large_final_x_m"]


def test_orient_fig21_two_squeezes():
    m, checks = _run("chladni-orient", 0, part="fig21")
    assert m["squeezes"] == 2
    assert all(c["passed"] for c in checks.values()), checks


def test_pipeline_rejects_a_part_gbafg_cannot_pose():
    with pytest.raises(InputError, match="G B A F G"):
        _run("chladni-pipeline", 0, part="R20", samples=11)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_pipeline_two_parts_each_uniquely_posed(seed):
    m, checks = _run("chladni-pipeline", seed)
    assert m["parts_posed"] == 2
    assert all(c["passed"] for c in checks.values()), checks


# -- the checks can fail: a wrong prediction or a wrong intent is reported ----------------------


def _shift_equilibria(monkeypatch, dx_m):
    """Every grammar equilibrium (the scenarios' predicted poses) moved dx_m along x."""
    import dataclasses

    import numpy as np

    from feedsim.chladni.grammar import GrammarPlanner

    original = GrammarPlanner.plan

    def shifted(self, **kw):
        res = original(self, **kw)
        res.equilibria = [dataclasses.replace(e, pose=e.pose + np.array([dx_m, 0.0, 0.0])) for e in res.equilibria]
        return res

    monkeypatch.setattr(GrammarPlanner, "plan", shifted)


def test_orient_check_fails_against_a_wrong_plan_orientation(monkeypatch):
    # the plan's final orientation moved 0.05 rad (2.9 deg > the 1 deg tolerance); MuJoCo and the first-order
    # model are untouched, so only the plan check fails (measured unperturbed: 3.5e-5 rad)
    import dataclasses

    from feedsim.chladni import models

    original = models.plan

    def wrong(part, *a, **kw):
        p = original(part, *a, **kw)
        return dataclasses.replace(p, final_orientations=[t + 0.05 for t in p.final_orientations])

    monkeypatch.setattr(models, "plan", wrong)
    m, checks = _run("chladni-orient", 0)
    assert not checks["final_orientation_error_rad"]["passed"]
    assert abs(m["final_orientation_error_rad"] - 0.05) < 1e-3  # the shift, less the run's 3.5e-5 rad residual
    assert checks["max_step_position_error_vs_first_order_m"]["passed"]


def test_sort_checks_fail_when_the_strip_takes_both_parts(monkeypatch):
    # d = 20 mm: the strip (4 d = 80 mm wide) now passes the 50 mm square too, so both go right. The
    # first-order prediction says so as well: sorted_by_size fails, bins_as_predicted still passes
    m, checks = _run("chladni-sort", 0, strip_half_width_m=0.02)
    assert not checks["sorted_by_size"]["passed"]
    assert checks["bins_as_predicted"]["passed"]
    assert m["small_final_x_m"] > 0 and m["large_final_x_m"] > 0


def test_sort_checks_fail_when_the_rollout_disagrees(monkeypatch):
    # MuJoCo's centring line moved 5 mm along x (the first-order prediction keeps x = 0): the parts end the
    # centring 5 mm from the predicted poses, beyond the 1 mm tolerance (measured unperturbed: 2e-6 m)
    import dataclasses

    from feedsim.chladni import plant as plant_mod
    from feedsim.chladni.fields import SqueezeField

    original = plant_mod.ChladniPlant.run_field

    def moved(self, field, **kw):
        if isinstance(field, SqueezeField):  # the centring field (the filter is a superposition)
            field = dataclasses.replace(field, point=(field.point[0] + 5e-3, field.point[1]))
        return original(self, field, **kw)

    monkeypatch.setattr(plant_mod.ChladniPlant, "run_field", moved)
    _, checks = _run("chladni-sort", 0)
    assert not checks["max_position_error_vs_first_order_m"]["passed"]
    assert checks["max_position_error_vs_first_order_m"]["simulated"] > 4e-3


def test_pipeline_check_fails_against_a_wrong_unique_pose(monkeypatch):
    # one part through G B A F G with every predicted equilibrium moved 3 mm (> the 1 mm tolerance)
    _shift_equilibria(monkeypatch, 3e-3)
    m, checks = _run("chladni-pipeline", 0, n_parts=1)
    assert not checks["max_final_position_error_m"]["passed"]
    assert checks["max_step_position_error_vs_first_order_m"]["passed"]  # MuJoCo vs first order untouched
