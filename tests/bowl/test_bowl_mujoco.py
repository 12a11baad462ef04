"""The straight track in MuJoCo: creep, conveying regimes and speed against the theory, trap crossings."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from feedsim.bowl import convey_sim as cs
from feedsim.bowl import conveying as cv
from feedsim.bowl import plant as bp
from feedsim.runner import run_scenario

PSI, F, MU = np.deg2rad(20.0), 30.0, 0.4
TILT_3_DEG = repr(float(np.deg2rad(3.0)))  # the track's tilt before it became 1 degree (earlier validations)


def test_creep_on_tilted_track():
    """A resting part on the still, sloped (1.8 deg) and tilted (the model's 1 deg) track, regime BOWL_TRACK:
    Coulomb says it never moves (tan of both < mu).  Measured creep must stay below 20 um/s, i.e.
    < 0.2 % of the 10-60 mm/s conveying speeds it would bias."""
    c = bp.measure_creep(duration_s=1.0)
    assert abs(c["along_m_s"]) < 20e-6
    assert abs(c["across_m_s"]) < 20e-6


def test_regime_boundaries_in_mujoco():
    """Below A_f the part sticks (speed < 0.5 mm/s: creep-level); at 0.96 A_n it never rises 20 um
    off the floor (no flight while A sin psi < g); at 1.2 A_n it flies."""
    t = cv.thresholds_g(PSI, 0.0, MU)
    a_stick = 0.8 * min(t["forward_slide"], t["backward_slide"])
    res = cs.measure_conveying(
        [(a_stick, F, PSI, 0.0, MU), (0.96 * t["hop"], F, PSI, 0.0, MU), (1.2 * t["hop"], F, PSI, 0.0, MU)],
        cycles=25,
        measure_cycles=8,
    )
    assert all(r["valid"] for r in res), [r["reason"] for r in res]
    assert res[0]["motion"] == "stick" and abs(res[0]["speed_m_s"]) < 5e-4
    assert res[1]["motion"] == "slide" and res[1]["max_rise_m"] < 20e-6
    assert res[2]["motion"] == "hop" and res[2]["flight_fraction"] > 0.05


@pytest.mark.parametrize("accel_g", [1.0, 2.0])
def test_sliding_speed_matches_theory(accel_g):
    """Sliding regime: MuJoCo's mean speed within 15 % of the point-mass theory at the realised amplitude
    (the issue's goal; measured 5 % and 1 %)."""
    r = cs.measure_conveying([(accel_g, F, PSI, 0.0, MU)], cycles=30, measure_cycles=10)[0]
    th = cv.steady_state(r["accel_g_measured"], F, PSI, 0.0, MU)
    assert r["valid"] and r["motion"] == th.motion == "slide"
    assert r["speed_m_s"] == pytest.approx(float(th.speed_m_s), rel=0.15)


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_bowl_trap_scenario_fates(seed):
    """The l-block's most robust designed trap (alpha 0.6283, beta 2.7705): pose seed mod 9 meets its predicted fate."""
    s = run_scenario("bowl-trap", seed=seed, record=False)
    assert all(c["passed"] for c in s["checks"]), s["checks"]


def test_bowl_trap_check_fails_when_prediction_is_wrong():
    """The fate check is live: inverting the predicted fates makes it fail."""
    from feedsim.registry import get_scenario

    get_scenario("bowl-trap")
    mod = sys.modules["feedsim_scenarios.bowl_trap"]
    real = mod.setup

    def wrong(p):
        s = real(p)
        return mod.TrapSetup(s.part, s.poses, [not x for x in s.passes], s.unsafe, s.speed_m_s)

    sc = get_scenario("bowl-trap")
    object.__setattr__(sc, "setup", wrong)  # Scenario is frozen; restored below
    try:
        s = run_scenario("bowl-trap", seed=3, record=False)
    finally:
        object.__setattr__(sc, "setup", real)
    assert not s["checks"][0]["passed"]


def test_peg_hop_distances_predict_the_escape():
    """Section 4 with MuJoCo-measured d_j (docs/bowl.md): the chamfered peg's pose 1 slides forward
    ~3.9 mm per cycle at the trap drive, longer than its 1.0 mm unsafe stretch in the quasi-static
    robust trap T(0.3491, 1.3567), so the hop model says the trap cannot hold it; MuJoCo agrees (it
    crossed 17 of 20 seeded runs).  Sample: 3 seeds; the quasi-static design predicts 0 crossings."""
    from feedsim.bowl.poses import track_poses
    from feedsim.parts3d import load_part3d

    part = load_part3d("chamfered-peg")
    poses = track_poses(part)
    m = bp.measure_hop_distances(part, [poses[1]])[1]
    assert m["forward_m"] >= m["advance_m"] > 0.0  # forward-backward slides: the excursion covers the advance
    assert m["jump_eff_m"] > 0.0010  # > the 1.0 mm stretch (measured 3.9 mm; the threshold is the stretch)
    # on the 3-degree track of that validation (docs/bowl.md); on the model's 1-degree track it crossed 2-6 of 10
    over = {"part": "chamfered-peg", "alpha": "0.3491", "beta": "1.3567", "pose": "1", "max_time_s": "4"}
    over["tilt_rad"] = TILT_3_DEG
    fates = [run_scenario("bowl-trap", seed=k, overrides=over, record=False)["checks"][0] for k in range(3)]
    assert all(f["predicted"] == "rejected" for f in fates)  # the quasi-static prediction
    assert any(f["simulated"] == "passed" for f in fates), fates


@pytest.mark.slow
@pytest.mark.parametrize(
    "part,alpha,beta,n_poses", [("box", "0.6283", "2.5827", 6), ("l-block", "0.6283", "2.7705", 9)]
)
def test_bowl_trap_every_pose_20_runs(part, alpha, beta, n_poses):
    """The issue's goal with the quasi-static robust traps on the earlier 3-degree track (docs/bowl.md, "Traps:
    designed vs MuJoCo"): 20 seeded crossings per pose; every non-fed pose rejected, the fed pose >= 95 %."""
    fates: dict[int, list[bool]] = {}
    fed: dict[int, bool] = {}
    over = {"part": part, "alpha": alpha, "beta": beta, "tilt_rad": TILT_3_DEG}
    for seed in range(20 * n_poses):
        s = run_scenario("bowl-trap", seed=seed, overrides=over, record=False)
        fates.setdefault(s["metrics"]["pose"], []).append(s["checks"][0]["passed"])
        fed[s["metrics"]["pose"]] = s["metrics"]["predicted_passes"]
    for pose, ok in fates.items():
        need = 19 if fed[pose] else 20  # fed pose passes >= 95 %; every other pose rejected 100 %
        assert sum(ok) >= need, (pose, ok)


@pytest.mark.slow
@pytest.mark.parametrize(
    "part,alpha,beta",
    [("wedge", "0.9076", "2.8453"), ("tetrahedron", "1.6755", "2.7317"), ("chamfered-peg", "0.3491", "1.3567")],
)
def test_trap_20_runs_deep_poses_never_cross(part, alpha, beta):
    """The parts that miss the issue's goal (docs/bowl.md): 20 seeded crossings per pose.  The fed pose
    passes >= 95 %; every rejected pose whose worst overhang is >= 2 mm never crosses in its start pose
    (it falls, or, for the peg, sometimes rides on in another pose: the paper's second idealisation).
    Poses with a shallow topple (< 0.5 mm) or a stretch shorter than their measured d_j are known to
    cross and are not asserted (reported in the docs).  On the 3-degree track of those measurements."""
    from feedsim.bowl.poses import track_poses
    from feedsim.bowl.traps import check
    from feedsim.parts3d import load_part3d

    poses = track_poses(load_part3d(part))
    rows = check(poses, 0.045, float(alpha), float(beta))
    fates: dict[int, list[str]] = {}
    over = {"part": part, "alpha": alpha, "beta": beta, "tilt_rad": TILT_3_DEG}
    for seed in range(20 * len(poses)):
        s = run_scenario("bowl-trap", seed=seed, overrides=over, record=False)
        fates.setdefault(s["metrics"]["pose"], []).append(s["checks"][0]["simulated"])
    for r in rows:
        got = fates[r["id"]]
        if r["passes"]:
            assert got.count("passed") >= 19, (r["id"], got)
        elif r["on_track"] and (r["overhang_depth_m"] is None or r["overhang_depth_m"] >= 2e-3):
            assert "passed" not in got, (r["id"], got)
