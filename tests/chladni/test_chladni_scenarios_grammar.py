"""Seeded MuJoCo runs of chladni-grammar and chladni-rectangles (Tables 1-3 and the outcomes).

Default: one short run each (R30's one-operator plan; R10 through S, AB, BA, CD, DC).  The
multi-seed validations (R20's two-operator plan from 20 random poses) are marked ``slow``.
"""

from __future__ import annotations

import pytest

from feedsim.runner import run_scenario


def _run(name, seed, **overrides):
    s = run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, record=False)
    return s["metrics"], {c["name"]: c for c in s["checks"]}, s


def test_grammar_r30_one_operator_reaches_the_unique_pose():
    m, checks, _ = _run("chladni-grammar", 3, part="R30", samples=11)
    assert m["plan_length_operators"] == 1
    assert all(c["passed"] for c in checks.values()), checks
    assert m["final_position_error_m"] < 1e-3 and m["final_orientation_error_rad"] < 0.0175  # the goal


def test_grammar_checks_fail_when_the_rollout_is_cut_short():
    """The checks see a disagreement: with 1 s per field the part cannot settle on the predicted pose."""
    m, checks, _ = _run("chladni-grammar", 3, part="R30", samples=11, max_field_time_s=1.0)
    assert not checks["all_fields_settled"]["passed"]
    assert not (checks["final_position_error_m"]["passed"] and checks["final_orientation_error_rad"]["passed"])


def test_rectangles_r10_tables_1_to_3():
    m, checks, s = _run("chladni-rectangles", 0, part="R10", samples=11)
    assert all(c["passed"] for c in checks.values()), checks
    assert m["table2_max_position_error_m"] < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(20))
def test_grammar_r20_two_operators_from_random_poses(seed):
    m, checks, _ = _run("chladni-grammar", seed, part="R20")
    assert m["plan_length_operators"] == 2
    assert all(c["passed"] for c in checks.values()), checks


@pytest.mark.slow
@pytest.mark.parametrize("part", ["R10", "R20", "R30"])
def test_rectangles_all_parts(part):
    _, checks, _ = _run("chladni-rectangles", 1, part=part)
    assert all(c["passed"] for c in checks.values()), checks


@pytest.mark.slow
@pytest.mark.parametrize("seed", [5, 6])
def test_grammar_fig21_with_f_and_g_poses_the_holed_part(seed):
    """Section 6.2.2: with F and G added the non-convex holed part is posed uniquely, in MuJoCo."""
    m, checks, _ = _run("chladni-grammar", seed, part="fig21", vocabulary="ABCDFG", samples=21)
    assert m["plan_length_operators"] >= 1 and m["predicted_final_equilibria"] == 1
    assert all(c["passed"] for c in checks.values()), checks


def test_rectangles_table2_check_fails_against_wrong_equilibria(monkeypatch):
    """Every predicted equilibrium moved 3 mm along x (> the 1 mm tolerance): the Table 2 check reports it."""
    import dataclasses

    import numpy as np

    from feedsim.chladni.grammar import GrammarPlanner

    original = GrammarPlanner.plan

    def shifted(self, **kw):
        res = original(self, **kw)
        res.equilibria = [dataclasses.replace(e, pose=e.pose + np.array([3e-3, 0.0, 0.0])) for e in res.equilibria]
        return res

    monkeypatch.setattr(GrammarPlanner, "plan", shifted)
    m, checks, _ = _run("chladni-rectangles", 0, part="R10", samples=11)
    assert not checks["table2_max_position_error_m"]["passed"]
    assert abs(m["table2_max_position_error_m"] - 3e-3) < 1e-4  # the shift, less the run's ~1e-8 m residual
    assert checks["max_step_position_error_vs_first_order_m"]["passed"]
