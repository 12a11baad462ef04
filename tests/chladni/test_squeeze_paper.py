"""Results of the source paper (section 5.3, Table 1, Fig. 11) reproduced from the exact analysis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.chladni import models
from feedsim.chladni.equilibria import find_equilibria
from feedsim.planar import load_part, make_part

PI = math.pi
TABLE1 = {  # radians as printed in Table 1 (two decimals, or multiples of pi)
    "R10": ([0.97, 2.18, 4.11, 5.32], [0, PI / 2, PI, 3 * PI / 2]),
    "R20": ([1.29, 1.85, 4.43, 4.99], [0, PI / 2, PI, 3 * PI / 2]),
    "R30": ([PI / 2, 3 * PI / 2], [0, PI]),
}


@pytest.mark.parametrize("name", sorted(TABLE1))
def test_table1(name):
    stable, unstable = TABLE1[name]
    eq = find_equilibria(load_part(name))
    # Table 1 prints two decimals: +-0.005 is the rounding of the printed values
    assert eq.stable == pytest.approx(stable, abs=0.005)
    assert eq.unstable == pytest.approx(unstable, abs=0.005)


def _circular_close(a, b, tol):
    a = np.sort(np.mod(a, 2 * PI))
    b = np.sort(np.mod(b, 2 * PI))
    if a.size != b.size:
        return False
    d = np.abs(a - b)
    return bool(np.all(np.minimum(d, 2 * PI - d) <= tol))


C_SWEEP = [1.02, 1.05, 1.1, 1.15, 1.2, 1.22, 1.23, 1.25, 1.3, 1.5, 2.0, 3.0]


@pytest.mark.parametrize("c", C_SWEEP)
def test_rectangle_closed_form(c):
    """Section 5.3: c <= sqrt(3/2) gives stable pi/2 +- arctan(sqrt(3/c^2 - 2)) (mod pi), else pi/2."""
    b = 0.02
    part = make_part("rect", [[-c * b / 2, -b / 2], [c * b / 2, -b / 2], [c * b / 2, b / 2], [-c * b / 2, b / 2]])
    eq = find_equilibria(part)
    if c <= math.sqrt(1.5):
        d = math.atan(math.sqrt(3 / c**2 - 2))
        base = [PI / 2 - d, PI / 2 + d]
        unstable = [0, PI / 2]
    else:
        base = [PI / 2]
        unstable = [0]
    expect = [x + k * PI for x in base for k in (0, 1)]
    expect_u = [x + k * PI for x in unstable for k in (0, 1)]
    # closed form vs root finder at 1e-9 rad (the contract's accuracy; near c = sqrt(3/2) the roots
    # are still simple for the c sampled)
    assert _circular_close(eq.stable, expect, 1e-9), (eq.stable, expect)
    assert _circular_close(eq.unstable, expect_u, 1e-9), (eq.unstable, expect_u)


def test_rectangle_plans_one_and_two_squeezes():
    # Section 5.3: R30 is oriented by one squeeze, R10 and R20 by two
    assert len(models.plan(load_part("R30")).angles) == 1
    for name in ("R10", "R20"):
        plan = models.plan(load_part(name))
        assert len(plan.angles) == 2
        # the second squeeze is about 45 degrees from the first (section 6.2.1), in the middle of its range
        rel = math.remainder(plan.angles[1] - plan.angles[0], PI)
        assert abs(abs(rel) - PI / 4) < 0.01, rel
        assert plan.margins[1] > 0.1


def test_r10_second_squeeze_at_60_degrees_fails():
    # Section 6.2.1: for R10 the two squeezes may not be 60 degrees apart
    from feedsim.chladni.squeeze import arc_span, compose

    sq = models.squeeze_function(load_part("R10"))
    th = np.linspace(0, 2 * PI, 5000, endpoint=False)
    ok = compose(sq, [PI / 2, PI / 2 + PI / 4], th)
    bad = compose(sq, [PI / 2, PI / 2 + PI / 3], th)
    assert arc_span(ok, PI) < 1e-9
    assert arc_span(bad, PI) > 0.1


def test_square_gripper_and_field_are_reversed():
    """Fig. 11: for a square the gripper's stable orientations are the field's unstable ones."""
    sq = load_part("square")
    field = models.equilibria(sq, "field")
    grip = models.equilibria(sq, "gripper")
    assert _circular_close(field.stable, grip.unstable, 1e-12)
    assert _circular_close(field.unstable, grip.stable, 1e-12)
    assert _circular_close(field.stable, [PI / 4 + k * PI / 2 for k in range(4)], 1e-12)


@pytest.mark.parametrize("name", ["R10", "R20", "R30", "square", "triangle", "trapezoid", "L", "T", "fig21"])
@pytest.mark.parametrize("model", ["field", "gripper"])
def test_builtin_plans_verify(name, model):
    from feedsim.chladni.planner import verify_plan

    part = load_part(name)
    plan = models.plan(part, model, samples=4000)
    sq = models.squeeze_function(part, model)
    verify_plan(sq, plan.angles, samples=4000)
    finals = np.asarray(plan.final_orientations)
    # every final orientation is one orientation modulo the period (part and field symmetry)
    assert np.ptp(np.mod(finals + 1e-6, plan.period)) < 1e-6
    assert all(0 <= a < PI for a in plan.angles)
