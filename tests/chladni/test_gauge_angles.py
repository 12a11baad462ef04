"""The averaged-field gauge (MuJoCo, resolved hopping contact) against Appendix A's -grad(W^2).

The design (feedsim/chladni/gauge_survey.py, docs/chladni-modes.md): set-up 1 at 60 Hz, drive 2.3 x
the default, gauge points chosen *before* any run from the forced response - peak acceleration ratio
Gamma inside the bouncing window (2.5, 3.4) and quadrature ratio q <= 0.05.  CI runs a seeded five of
them and three points of the drift-vs-Gamma curve; the full set and the curve are slow tests.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from feedsim.chladni import gauge_survey as gs
from feedsim.chladni.gauge_plant import GAUGE_HOPPING, GaugePlant, measure_local
from feedsim.chladni.gauge_theory import locking_orbit

CURVE_POINT = (0.24, 0.20)  # on the mirror line: grad W along x, no quadrature slope across it


@pytest.fixture(scope="module")
def plant():
    return GaugePlant.build()


@pytest.fixture(scope="module")
def goal_candidates():
    return [c for c in gs.candidates() if c.in_window and c.standing]


def _along(r) -> float:
    """Drift component along -grad|W|^2 (m/s): > 0 towards the node."""
    return float(np.dot(r.measured, r.predicted) / np.linalg.norm(r.predicted))


def _check_goal_rows(rows):
    for row in rows:
        r = row.result
        where = row.candidate.point
        # the goal
        assert math.degrees(r.angle_error_rad) <= gs.ANGLE_GOAL_DEG, where
        # the mechanism: the drift follows the slope at the measured landing phases; the survey measured
        # <= 0.9 deg at these points, 3 deg allows for the 2.5 s velocity fit
        assert math.degrees(r.phase_law_error_rad) <= 3.0, where
        # the design assumption, measured: one landing per cycle, with the surface above its rest position
        assert 0.95 <= r.landings_per_cycle <= 1.05 and r.landing_height > 0.0, where
        # the servo + feed-forward patch follows the plate within 1 % of the amplitude despite the impacts
        assert r.tracking_error_m <= 0.01 * r.amplitude_m, where


def test_design_picks_at_least_12_points_before_any_run(goal_candidates):
    assert len(goal_candidates) >= 12
    lo, hi = gs.GAMMA_WINDOW
    assert all(lo <= c.gamma <= hi and c.quadrature <= gs.QUADRATURE_MAX for c in goal_candidates)
    # they span both bands of the window (around the antinode and at the free end) and off-axis directions
    xs = [c.point[0] for c in goal_candidates]
    assert min(xs) < 0.3 and max(xs) > 0.45


def test_seeded_subset_drifts_along_minus_grad_w2(plant, goal_candidates):
    rng = np.random.default_rng(0)
    pick = [goal_candidates[i] for i in sorted(rng.choice(len(goal_candidates), 5, replace=False))]
    rows = gs.survey(pick, plant=plant)
    _check_goal_rows(rows)
    ratios = [row.result.speed_ratio for row in rows]
    # relative magnitude: speed proportional to |grad W^2| within the full set's measured spread (1.63x)
    assert max(ratios) / min(ratios) <= 2.0, ratios


def test_drift_reverses_in_the_locking_band(plant):
    # Gamma 0.8: the ball never leaves the surface; 1.8: it locks (lands once a cycle while the surface is
    # low, sticks, is thrown) and drifts AWAY from the node; 2.8: it bounces and lands above rest: towards
    none, lock, bounce = gs.gamma_curve(CURVE_POINT, np.array([0.8, 1.8, 2.8]), plant=plant)
    assert none.landings_per_cycle == 0.0
    assert abs(_along(none)) < 0.05 * _along(bounce)  # no hops: a second-order creep only
    assert _along(lock) < 0.0 and lock.landing_height < -0.5 and lock.landing_spread_rad < 0.1
    assert _along(bounce) > 0.0 and bounce.landing_height > 0.0
    assert math.degrees(lock.angle_error_rad) > 170.0 and math.degrees(bounce.angle_error_rad) < 1.0
    # the locking orbit is the completely inelastic ball's (pure model): same landing height; 0.06 allows
    # the soft contact's ~0.2 ms take-off delay (0.07 rad of phase)
    assert abs(lock.landing_height - locking_orbit(1.8).landing_height) <= 0.06


def test_inelastic_ball_flies_one_cycle_at_sqrt_1_plus_pi_squared():
    # closed form: thrown at cos psi = 1/Gamma with speed a omega sqrt(1 - 1/Gamma^2), the ball is back at
    # the same surface height after one period when sqrt(Gamma^2 - 1) = pi
    o = locking_orbit(math.sqrt(1.0 + math.pi**2))
    assert o.flight_cycles == pytest.approx(1.0, abs=1e-9)
    assert o.landing_phase - 2 * math.pi == pytest.approx(o.takeoff_phase, abs=1e-8)
    assert locking_orbit(1.0001).flight_cycles < 0.02  # just above Gamma = 1 the hops are tiny
    with pytest.raises(ValueError):
        locking_orbit(0.9)


def test_flat_patch_gives_no_drift_and_the_drift_flips_with_the_phase(plant):
    # no slope: nothing to drift along; W -> -W reverses -W grad W and so must the drift
    a, s = 0.2e-3, 2e-3
    res = measure_local([a, a, -a], [0, s, s], [0, 0, 0], 60.0, duration_s=2.0, plant=plant)
    flat, pos, neg = (g.measured for g in res)
    assert np.linalg.norm(flat) < 0.1 * np.linalg.norm(pos)  # rounding-level drift vs the sloped one
    assert pos[0] < 0 < neg[0]
    assert abs(pos[1]) < 0.05 * abs(pos[0]) and abs(neg[1]) < 0.05 * abs(neg[0])


@pytest.mark.slow
def test_full_gauge_set_matches_minus_grad_w2(plant):
    rows = gs.survey(plant=plant)  # every window point, goal points flagged
    goal = [row for row in rows if row.goal_point]
    assert len(goal) >= 12
    _check_goal_rows(goal)
    fit = gs.magnitude_fit([row.result for row in goal])
    # |drift| = c |grad W^2|^p: p = 1 is Appendix A's proportionality; measured 0.98
    assert 0.8 <= fit.exponent <= 1.2, fit
    assert fit.ratio_max / fit.ratio_min <= 2.0, fit
    # outside the standing-wave condition the drift still follows the landing slope (it is the law that errs)
    for row in rows:
        assert math.degrees(row.result.phase_law_error_rad) <= 8.0, row.candidate.point


@pytest.mark.slow
def test_mirror_point_drifts_mirrored(plant, goal_candidates):
    c = next(c for c in goal_candidates if c.point[1] < 0.05)
    mirror = dataclasses.replace(c, point=(c.point[0], round(0.4 - c.point[1], 6)))
    a, b = (row.result.measured for row in gs.survey([c, mirror], plant=plant))
    a = a * [1.0, -1.0]  # set-up 1 is mirror-symmetric about y = 0.2 m
    # the landings are not strictly periodic (phase spread ~0.3 rad), so the mirror run is an independent
    # realisation: measured 0.1 deg and 5 % apart; 1 deg and 10 % bound that sampling spread
    assert math.degrees(math.acos(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))) < 1.0
    assert abs(np.linalg.norm(a) / np.linalg.norm(b) - 1.0) < 0.10


@pytest.mark.slow
def test_curve_sign_follows_the_landing_height(plant):
    gam = np.round(np.arange(1.4, 3.81, 0.1), 2)
    for g, r in zip(gam, gs.gamma_curve(CURVE_POINT, gam, plant=plant), strict=True):
        if g <= 2.2:
            assert _along(r) < 0 and r.landing_height < 0, g  # locking band: away from the node
            assert abs(r.landing_height - locking_orbit(g).landing_height) <= 0.06, g  # the inelastic ball
        elif g >= 2.4:
            assert _along(r) > 0 and r.landing_height > 0, g  # bouncing band: towards it


def _variant(**contact):
    c = GAUGE_HOPPING.contacts[0]
    return dataclasses.replace(GAUGE_HOPPING, contacts=(dataclasses.replace(c, **contact),))


@pytest.mark.slow
@pytest.mark.parametrize(
    "regime",
    [
        GAUGE_HOPPING.with_solver(timestep_s=5e-5),
        _variant(solref=(1e-3, 1.0)),
        dataclasses.replace(
            _variant(solref=(2.5e-4, 1.0)),
            solver=GAUGE_HOPPING.solver.__class__(**{**dataclasses.asdict(GAUGE_HOPPING.solver), "timestep_s": 5e-5}),
        ),
        GAUGE_HOPPING.with_solver(impratio=10.0),
        _variant(friction=(1.0, 0.005, 1e-4)),
    ],
    ids=["dt-half", "solref-1ms", "solref-0.25ms-dt-half", "impratio-10", "mu-1"],
)
def test_reversal_and_bouncing_band_are_not_numerical(regime):
    # the same physics with the timestep halved, the contact time constant doubled or halved, impratio 10
    # or friction 1.0: the locking band still drifts away, the window still towards the node
    p = GaugePlant.build(regime)
    lock, lo, hi = gs.gamma_curve(CURVE_POINT, np.array([1.8, gs.GAMMA_WINDOW[0], gs.GAMMA_WINDOW[1]]), plant=p)
    assert _along(lock) < 0 and _along(lo) > 0 and _along(hi) > 0
