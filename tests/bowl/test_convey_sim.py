"""feedsim.bowl.convey_sim: a conveying measurement on the straight segment is valid or says why not.

The repro cases of issue 12 item 6 (the part fell off the 0.6 m track at 50 g and 15 g; 1 Hz; 10 steps
per period at 1000 Hz) get a valid measurement or a clear refusal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.bowl import convey_sim as cs
from feedsim.bowl import conveying as cv
from feedsim.bowl.track import TRACK
from feedsim.errors import InputError

PSI, MU = math.radians(20.0), 0.4
GOAL_REL = 0.15  # the speed goal where the theory's assumptions hold


# -- planning (pure: no MuJoCo step) --------------------------------------------------------------------
def test_one_hertz_is_refused_with_the_travel():
    """1 Hz, 2 g: the part would travel tens of metres in 40 periods; refused, saying so (an InputError:
    the CLI prints one ``error:`` line and exits 2)."""
    with pytest.raises(cs.ConveyRefused, match=r"would travel about .* m relative to the track") as exc:
        cs.plan_conveying(2.0, 1.0, PSI, 0.0, MU)
    assert isinstance(exc.value, InputError)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("slope_deg", "mu", "why"), [(25.0, 0.4, "steeper than the friction angle"), (0.0, 0.0, "mu = 0")]
)
def test_no_steady_state_is_refused(slope_deg, mu, why):
    with pytest.raises(cs.ConveyRefused, match=why):
        cs.plan_conveying(2.0, 30.0, PSI, math.radians(slope_deg), mu)


def test_a_coarse_timestep_is_refused():
    """The old regime's 1e-4 s step at 1000 Hz is 10 steps per period (the repro's 3.26 vs 0.89 mm/s)."""
    with pytest.raises(cs.ConveyRefused, match=r"10 timesteps of 0.0001 s per 1000 Hz period"):
        cs.plan_conveying(10.0, 1000.0, PSI, 0.0, MU, timestep_s=1e-4)


@pytest.mark.parametrize("freq_hz", [5.0, 20.0, 30.0, 60.0, 117.0, 1000.0])
def test_timestep_and_contact_follow_the_frequency(freq_hz):
    """Chosen from the frequency: a whole number of steps per period, at least MIN_STEPS_PER_PERIOD;
    the contact time constant at most T/128 and 1 ms, and at least 2 steps (MuJoCo's refsafe)."""
    p = cs.plan_conveying(1.0, freq_hz, PSI, 0.0, MU, cycles=20, measure_cycles=5)
    period = 1.0 / freq_hz
    assert p.steps_per_period >= cs.MIN_STEPS_PER_PERIOD
    assert p.steps_per_period * p.timestep_s == pytest.approx(period, rel=1e-12)
    assert p.timeconst_s <= min(1e-3, period / cs.PERIOD_PER_TIMECONST) * (1 + 1e-12)
    assert p.timeconst_s >= 2 * p.timestep_s
    assert p.steps == p.cycles * p.steps_per_period


def test_track_holds_the_theory_excursion():
    """3.6 g, 30 Hz (hopping): the floor holds the theory's whole excursion from the start (Coulomb and
    smooth landings, the transient included) with the safety factor and the end margins."""
    p = cs.plan_conveying(3.6, 30.0, PSI, 0.0, MU)
    free = cs.END_MARGIN_M + cs.COUPON_HALF_M[0]
    for impact in ("coulomb", "smooth"):
        r = cv.steady_state(3.6, 30.0, PSI, 0.0, MU, steps_per_cycle=cs.SPEED_SIZING_STEPS, impact=impact)
        end = float(r.disp_end_m) + float(r.speed_m_s) * (p.cycles - r.cycles_run) / 30.0
        for d in (float(r.disp_min_m), float(r.disp_max_m), end):
            assert abs(p.start_x_m + cs.TRAVEL_SAFETY * d) <= p.track_length_m / 2 - free + 1e-12


# -- the validity check (synthetic trajectories) -----------------------------------------------------------
def _traj(n=100):
    pos = np.tile([0.0, 0.011, cs.COUPON_HALF_M[2]], (n, 1))
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    return pos, quat


def test_on_track_is_valid():
    pos, quat = _traj()
    assert cs.off_track_reason(pos, quat, 1e-4, TRACK, 0.6) is None


@pytest.mark.parametrize(
    ("edit", "why"),
    [
        (lambda p, q: p.__setitem__((slice(60, None), 0), 0.31), "passed the end of the 0.60 m track"),
        (lambda p, q: p.__setitem__((slice(60, None), 1), TRACK.width_m + 0.001), "left the 45 mm floor sideways"),
        (lambda p, q: p.__setitem__((slice(60, None), 2), -0.5), "it fell"),
        (
            lambda p, q: q.__setitem__(slice(60, None), [math.cos(0.4), math.sin(0.4), 0.0, 0.0]),
            "tipped over",
        ),
    ],
)
def test_leaving_the_track_is_named_with_its_time(edit, why):
    """Each way off the track is detected at its first sample (t = 60 steps x 1e-4 s = 0.006 s)."""
    pos, quat = _traj()
    edit(pos, quat)
    reason = cs.off_track_reason(pos, quat, 1e-4, TRACK, 0.6)
    assert reason is not None and why in reason and "t = 0.006 s" in reason


def test_rocking_below_the_tip_limit_is_not_off_track():
    pos, quat = _traj()
    half = 0.5 * math.radians(30.0)  # 30 deg about x: less than TIP_LIMIT_RAD
    quat[50:] = [math.cos(half), math.sin(half), 0.0, 0.0]
    assert cs.off_track_reason(pos, quat, 1e-4, TRACK, 0.6) is None


# -- MuJoCo ----------------------------------------------------------------------------------------------
def test_sliding_speed_at_2g_30hz():
    """2 g, 30 Hz, level: valid, steady, sliding, speed within the goal of the theory (measured -1.2 %)."""
    m = cs.measure_conveying([(2.0, 30.0, PSI, 0.0, MU)], cycles=20, measure_cycles=10)[0]
    th = cv.steady_state(m["accel_g_measured"], 30.0, PSI, 0.0, MU, steps_per_cycle=500)
    assert m["valid"] and m["reason"] is None and m["steady"]
    assert m["motion"] == str(th.motion) == "slide"
    assert m["speed_m_s"] == pytest.approx(float(th.speed_m_s), rel=GOAL_REL)
    assert m["steps_per_period"] >= cs.MIN_STEPS_PER_PERIOD


def test_refusal_marked_in_a_study():
    """``on_refused='mark'``: the refused setting's row says why, the others are measured."""
    rows = cs.measure_conveying([(2.0, 1.0, PSI, 0.0, MU), (0.3, 30.0, PSI, 0.0, MU)], on_refused="mark", cycles=10)
    assert rows[0]["valid"] is False and "would travel" in rows[0]["reason"] and rows[0]["speed_m_s"] is None
    assert rows[1]["valid"] and rows[1]["motion"] == "stick"


def _valid_or_says_why(m: dict, theory_motion: str) -> None:
    """The contract: a valid row stayed on the track and is steady; an invalid row names why."""
    if m["valid"]:
        assert m["reason"] is None and m["steady"]
        assert m["motion"] == theory_motion or theory_motion == "hop"
    else:
        assert isinstance(m["reason"], str) and m["reason"]


@pytest.mark.slow
@pytest.mark.parametrize("accel_g", [15.0, 50.0])
def test_violent_drives_at_30hz(accel_g):
    """The repro: at 50 g and 15 g the part fell off the old 0.6 m track and the sim reported a slide.
    Now the track is sized to the travel; the run is valid, or invalid saying why, never a silent
    measurement of a fallen part."""
    m = cs.measure_conveying([(accel_g, 30.0, PSI, 0.0, MU)])[0]
    th = cv.steady_state(accel_g, 30.0, PSI, 0.0, MU, steps_per_cycle=cs.SPEED_SIZING_STEPS)
    assert m["track_length_m"] > 0.6  # sized beyond the old segment (the travel is metres)
    _valid_or_says_why(m, str(th.motion))
    if m["valid"]:
        assert m["motion"] == "hop"


@pytest.mark.slow
def test_1000hz_has_enough_steps_and_matches():
    """10 g at 1000 Hz: the old regime had 10 steps per period; now 1280, and the speed within the goal
    (measured -4.5 %).  The theory's flights there are 10 nm long, under MuJoCo's 20 um flight threshold:
    the motion form is not compared."""
    m = cs.measure_conveying([(10.0, 1000.0, PSI, 0.0, MU)])[0]
    th = cv.steady_state(m["accel_g_measured"], 1000.0, PSI, 0.0, MU)
    assert m["steps_per_period"] >= cs.MIN_STEPS_PER_PERIOD and m["valid"]
    assert m["speed_m_s"] == pytest.approx(float(th.speed_m_s), rel=GOAL_REL)
