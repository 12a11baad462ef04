"""The straight track in MuJoCo: creep, conveying regimes and speed against the theory, trap crossings."""

from __future__ import annotations

import sys

import numpy as np
import pytest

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
    res = bp.measure_conveying(
        [(a_stick, F, PSI, 0.0, MU), (0.96 * t["hop"], F, PSI, 0.0, MU), (1.2 * t["hop"], F, PSI, 0.0, MU)],
        cycles=25,
        measure_cycles=8,
    )
    assert res[0]["motion"] == "stick" and abs(res[0]["speed_m_s"]) < 5e-4
    assert res[1]["motion"] == "slide" and res[1]["max_rise_m"] < 20e-6
    assert res[2]["motion"] == "hop" and res[2]["flight_fraction"] > 0.05


@pytest.mark.parametrize("accel_g", [1.0, 2.0])
def test_sliding_speed_matches_theory(accel_g):
    """Sliding regime: MuJoCo's mean speed within 15 % of the point-mass theory at the realised amplitude
    (the issue's goal; measured 5 % and 1 %)."""
    r = bp.measure_conveying([(accel_g, F, PSI, 0.0, MU)], cycles=30, measure_cycles=10)[0]
    th = cv.steady_state(r["accel_g_measured"], F, PSI, 0.0, MU)
    assert r["motion"] == th.motion == "slide"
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


# --- the helical bowl (bowl-feed) -------------------------------------------------------------------------
BOWL_DRIVE = bp.Drive(2.5, 20.0, np.deg2rad(20.0))  # bowl-feed's default drive (the trap tests' drive)


def _bowl_with_part(pose_id: int, *, wall_half_m: float | None = None, theta_deg: float = 270.0, before_deg=2.0):
    """The bowl (l-block trap T(0.6283, 2.7705) at ``theta_deg``) with one l-block in track pose ``pose_id``
    resting on the helix ``before_deg`` upstream of the trap's zone."""
    from feedsim.bowl import bowl_plant, helix
    from feedsim.bowl.poses import track_poses
    from feedsim.bowl.track import TRACK
    from feedsim.contact.bowl import BOWL_TRACK
    from feedsim.parts3d import load_part3d

    kw = {} if wall_half_m is None else {"wall_half_m": wall_half_m}
    trap = helix.HelixTrap(np.deg2rad(theta_deg), 0.6283, 2.7705, **kw)
    part = load_part3d("l-block")
    pose = track_poses(part)[pose_id]
    root = bp.build_bowl(trap=trap, regime=BOWL_TRACK)
    lo, _ = helix.trap_span(TRACK, trap)
    bowl_plant.add_part_on_helix(root, part, pose, "part0", track=TRACK, theta=lo - np.deg2rad(before_deg))
    plant = bp.HelixBowlPlant.from_root(root, drive=BOWL_DRIVE, track=TRACK)
    plant.start_drive()
    return plant, trap


def _zone_after(plant, trap, seconds: float, stop=("pit", "past_trap", "centre")) -> tuple[str, float]:
    from feedsim.bowl import bowl_plant
    from feedsim.bowl.track import TRACK

    dt = plant.model.opt.timestep
    zone = "?"
    for _ in range(int(round(seconds / 0.25))):
        plant.rollout(plant.controls(int(round(0.25 / dt))))
        zone = bowl_plant.part_zone(plant.data, "part0", TRACK, trap)
        if zone in stop:
            break
    return zone, float(plant.data.time)


def test_round_wall_drops_the_fed_pose():
    """Why the trap needs its straight, leaning wall: on the round vertical wall (R = 0.2 m) the fed pose's
    40 mm wall edge stands ~1 mm off the wall mid-length and, 40 mm tall on the 3-degree floor, leans its top
    on the wall with its foot 2 mm off it, beyond the ~0.7 mm its trap tolerates: it falls through
    (measured: upright on the helix to the apex, in the pit 2.25 s after the start; 3.5 s allowed)."""
    plant, trap = _bowl_with_part(3, wall_half_m=0.0)
    zone, _ = _zone_after(plant, trap, 3.5)
    assert zone == "pit"


def test_rejected_pose_drops_through_the_bowl_trap():
    """A flat l-block (pose 0, overhang 8.5 mm over the trap) falls into the pit (measured at 3.0 s; 4 s
    allowed) and not off the track's inner edge."""
    plant, trap = _bowl_with_part(0)
    zone, _ = _zone_after(plant, trap, 4.0)
    assert zone == "pit"


def test_centre_cone_sheds_a_part():
    """A part near the axis slides off the 30-degree centre cone (steeper than atan(mu) = 21.8 degrees)
    within 1.5 s: on the 6-degree cone alone parts there circled the axis for 40 s (measured)."""
    from feedsim.bowl import bowl_plant
    from feedsim.contact.bowl import BOWL_TRACK
    from feedsim.parts3d import load_part3d
    from feedsim.sim.scene import add_part

    root = bp.build_bowl(regime=BOWL_TRACK)
    add_part(root, load_part3d("l-block"), name="part0", pos=[0.01, 0.0, 0.06])
    plant = bp.HelixBowlPlant.from_root(root, drive=BOWL_DRIVE)
    plant.start_drive()
    plant.rollout(plant.controls(int(round(1.5 / plant.model.opt.timestep))))
    r, _, _ = bowl_plant.part_polar(plant.data, "part0")
    assert r > bp.CENTRE_CONE_RADIUS_M


@pytest.mark.slow
def test_fed_pose_crosses_the_bowl_trap_on_its_straight_wall():
    """The fed pose (3) comes along the round wall, over the lead-in onto the straight insert, hugs it
    across the trap (C 6.8-7.3 mm off it at the apex; its half-width 7.5 mm) and stays on the track
    (measured: past the trap's zone at 9.0 s; 14 s allowed).  Without the lead-in the insert's 16-degree
    kink pushed it 8 mm off the wall and it fell at the apex."""
    plant, trap = _bowl_with_part(3)
    zone, _ = _zone_after(plant, trap, 14.0)
    assert zone == "past_trap"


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


def test_bowl_feed_short_run_accounts_for_every_part():
    """A shortened seeded bowl-feed (4 l-blocks, 3 s): the scenario runs end to end, every part is in
    exactly one zone at the end, and no check fails."""
    s = run_scenario("bowl-feed", seed=0, overrides={"n_parts": "4", "duration_s": "3"}, record=False)
    m = s["metrics"]
    from feedsim.bowl.helix import ZONES

    assert sum(m[f"final_{z}"] for z in ZONES) == 4
    assert all(c["passed"] for c in s["checks"]), s["checks"]
    assert m["delivered_wrong_pose"] == 0


@pytest.mark.slow
def test_bowl_feed_full_run():
    """bowl-feed at its defaults (20 l-blocks, 60 s, seed 0, return chute; ~3 min of wall time on a quiet
    machine, 15-25 min on the loaded one): the climbing speed on the helix within 30 % of the point-mass
    theory (measured -12 % to +25 % over five 60 s runs; on a sloped track MuJoCo's soft friction runs
    fast, +40 % on the straight track at 3 degrees), parts reach the trap (20 passages measured), no
    resolved passage disagrees with its prediction, at least one part delivered in the fed pose (1
    measured) and none in another."""
    s = run_scenario("bowl-feed", seed=0, record=False)
    m = s["metrics"]
    assert m["helix_speed_m_s"] == pytest.approx(m["helix_speed_theory_m_s"], rel=0.30)
    assert m["trap_passages"] >= 10
    assert m["trap_disagreements"] == 0
    assert m["delivered_oriented"] >= 1
    assert m["delivered_wrong_pose"] == 0
    assert all(c["passed"] for c in s["checks"]), s["checks"]
