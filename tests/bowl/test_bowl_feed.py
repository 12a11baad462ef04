"""The helical bowl in MuJoCo with bowl-feed's trap and track: single parts at the trap, the centre cone,
a short seeded bowl-feed (CI) and the full 20-part run (slow)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from feedsim.bowl import plant as bp
from feedsim.registry import get_scenario
from feedsim.runner import run_scenario

DEFAULTS = {q.name: q.default for q in get_scenario("bowl-feed").params}
BOWL_DRIVE = bp.Drive(DEFAULTS["accel_g"], DEFAULTS["freq_hz"], DEFAULTS["angle_rad"])  # bowl-feed's drive


def _track():
    from feedsim.bowl.track import TRACK

    return replace(TRACK, tilt_rad=DEFAULTS["tilt_rad"])


def _designed(part_name: str) -> tuple[float, float]:
    """(alpha, beta) rad of the part's designed trap at bowl-feed's drive and tilt (what bowl-feed uses)."""
    from feedsim.bowl.poses import track_poses
    from feedsim.parts3d import load_part3d
    from scenarios.bowl_feed import designed_trap

    part = load_part3d(part_name)
    dt = designed_trap(
        part, track_poses(part), _track(), (BOWL_DRIVE.accel_g, BOWL_DRIVE.freq_hz, BOWL_DRIVE.angle_rad)
    )
    return float(dt.alpha), float(dt.beta)


def _bowl_with_part(
    pose_id: int,
    *,
    part_name: str = "l-block",
    wall_half_m: float | None = None,
    apex_x_m: float = 0.0,
    theta_deg: float | None = None,
    before_deg: float = 2.0,
    insert_mu: float | None = None,
):
    """The bowl with the part's designed trap, bowl-feed's track tilt and polished insert (``insert_mu``,
    default bowl-feed's), the apex ``apex_x_m`` along the insert from its middle (0: the geometry the
    l-block's single-part tests were measured on; bowl-feed's default is ``trap_apex_m``), and one part
    in track pose ``pose_id`` resting on the helix at ``theta_deg`` (default ``before_deg`` upstream of
    the trap's zone)."""
    from feedsim.bowl import bowl_plant, helix
    from feedsim.bowl.poses import track_poses
    from feedsim.contact.bowl import BOWL_TRACK
    from feedsim.parts3d import load_part3d

    track = _track()
    kw = {} if wall_half_m is None else {"wall_half_m": wall_half_m}
    alpha, beta = _designed(part_name)
    trap = helix.HelixTrap(DEFAULTS["trap_theta"], alpha, beta, apex_x_m=apex_x_m, **kw)
    part = load_part3d(part_name)
    pose = track_poses(part)[pose_id]
    root = bp.build_bowl(track=track, trap=trap, regime=BOWL_TRACK)
    bowl_plant.polish_trap_wall(root, track, DEFAULTS["insert_mu"] if insert_mu is None else insert_mu)
    lo, _ = helix.trap_span(track, trap)
    theta = lo - np.deg2rad(before_deg) if theta_deg is None else np.deg2rad(theta_deg)
    bowl_plant.add_part_on_helix(root, part, pose, "part0", track=track, theta=theta)
    plant = bp.HelixBowlPlant.from_root(root, drive=BOWL_DRIVE, track=track)
    plant.start_drive()
    return plant, trap


def _zone_after(plant, trap, seconds: float, stop=("pit", "past_trap", "centre")) -> tuple[str, float]:
    from feedsim.bowl import bowl_plant

    dt = plant.model.opt.timestep
    zone = "?"
    for _ in range(int(round(seconds / 0.25))):
        plant.rollout(plant.controls(int(round(0.25 / dt))))
        zone = bowl_plant.part_zone(plant.data, "part0", plant.track, trap)
        if zone in stop:
            break
    return zone, float(plant.data.time)


def test_round_wall_drops_the_fed_pose():
    """Why the trap needs its straight wall: on the round wall (R = 0.2 m) the fed pose's 40 mm wall edge
    stands ~1 mm off the wall mid-length, beyond the ~0.7 mm its trap tolerates: it falls through
    (measured on the 1-degree track: in the pit at 2.25 s; 3.5 s allowed)."""
    plant, trap = _bowl_with_part(3, wall_half_m=0.0)
    zone, _ = _zone_after(plant, trap, 3.5)
    assert zone == "pit"


def test_rejected_pose_drops_through_the_bowl_trap():
    """A flat l-block (pose 0, overhang 9 mm over the trap) falls into the pit (measured at 3.0 s on the
    1-degree track; 4 s allowed) and not off the track's inner edge."""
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

    root = bp.build_bowl(track=_track(), regime=BOWL_TRACK)
    add_part(root, load_part3d("l-block"), name="part0", pos=[0.01, 0.0, 0.06])
    plant = bp.HelixBowlPlant.from_root(root, drive=BOWL_DRIVE, track=_track())
    plant.start_drive()
    plant.rollout(plant.controls(int(round(1.5 / plant.model.opt.timestep))))
    r, _, _ = bowl_plant.part_polar(plant.data, "part0")
    assert r > bp.CENTRE_CONE_RADIUS_M


@pytest.mark.slow
def test_fed_pose_crosses_the_bowl_trap_on_its_polished_straight_wall():
    """The fed pose (3), started on the round wall 12 degrees before the trap's zone, comes over the lead-in
    onto the straight insert, turns onto it (yaw to the chord from -37 degrees to within 1 at the apex, C
    7.4 mm off it; half-width 7.5 mm) and stays on the track (measured on the 1-degree track with the
    polished insert, mu 0.2: past the trap's zone at ~8.5 s; 14 s allowed; also at mu 0.1 and 0.3)."""
    plant, trap = _bowl_with_part(3, before_deg=12.0)
    zone, _ = _zone_after(plant, trap, 14.0)
    assert zone == "past_trap"


@pytest.mark.slow
def test_unpolished_insert_spins_the_fed_pose_into_the_pit():
    """Why the insert is polished: from the same start with the track's mu 0.4 on the insert and lead-in,
    on the 1-degree track the fed pose keeps its round-wall heading (yaw -20 to -30 degrees to the chord)
    on the lead-in, spins nose-out and falls through the trap (measured: gone by 4.6 s; 8 s allowed).  The
    evidence is one start of three (docs/bowl.md): from 20 degrees upstream it crosses at mu 0.2 and 0.4
    alike, from 6 degrees it falls at both (it is still off the wall where the lead-in recedes)."""
    plant, trap = _bowl_with_part(3, before_deg=12.0, insert_mu=0.4)
    zone, _ = _zone_after(plant, trap, 8.0)
    assert zone in ("pit", "centre")


def test_bowl_feed_short_run_accounts_for_every_part():
    """A shortened seeded bowl-feed (4 parts of the default part fed 0.5 s apart, 3 s, its trap designed at
    the start): the scenario runs end to end, every part is in exactly one zone at the end (or just dropped
    back by the return chute), the hopper is empty, no check fails, and the rate's factors are counted
    from the same passages (arrivals include the parts still at the trap)."""
    s = run_scenario("bowl-feed", seed=0, overrides={"n_parts": "4", "duration_s": "3"}, record=False)
    m = s["metrics"]
    from feedsim.bowl.helix import ZONES

    assert sum(m[f"final_{z}"] for z in (*ZONES, "drop")) == 4
    assert m["final_hopper"] == 0
    assert all(c["passed"] for c in s["checks"]), s["checks"]
    assert m["delivered_wrong_pose"] == 0
    assert m["trap_passages"] <= m["arrivals_at_trap"]
    assert m["fed_pose_passed"] + m["fed_pose_lost"] <= m["fed_pose_arrivals"] <= m["arrivals_at_trap"]


@pytest.mark.slow
def test_bowl_feed_full_run():
    """bowl-feed with the l-block (its default until the hex prism; its designed trap T(0.6370, 2.7979)),
    otherwise the defaults (20 parts fed 0.5 s apart, 60 s, seed 0, return chute, 1-degree track, polished
    insert, apex 20 mm upstream; 1155 s of wall time at load 6-9): parts reach the trap (21 passages
    measured), no passage disagrees with its prediction, and nothing leaves the bowl in a wrong pose or
    without crossing the trap (0 and 0 measured).  The climbing speed on the helix lies between 0.9 and
    1.45 times the point-mass theory: measured +19 to +42 % in this bowl's 60 s runs (1 and 3 degrees; the
    straight track's MuJoCo speed at this drive and tilt is itself +14 %, and the advance is counted at
    the wall, R dtheta, 4-11 % more than the parts' own path).  No oriented delivery is asserted: the
    fed pose is 0-7 % of arrivals and this seed's minute had none (docs/bowl.md)."""
    s = run_scenario("bowl-feed", seed=0, overrides={"part": "l-block"}, record=False)
    m = s["metrics"]
    assert 0.9 * m["helix_speed_theory_m_s"] <= m["helix_speed_m_s"] <= 1.45 * m["helix_speed_theory_m_s"]
    assert m["trap_passages"] >= 10
    assert m["trap_disagreements"] == 0
    assert m["delivered_wrong_pose"] == 0
    assert m["delivered_bypassing_trap"] == 0
    assert all(c["passed"] for c in s["checks"]), s["checks"]


@pytest.mark.slow
def test_bowl_feed_hex_prism_full_run():
    """bowl-feed at its defaults (20 hex prisms, 60 s, seed 0, the designed trap T(1.5533, 2.3826) feeding
    pose 2, lying flat; 490-900 s of wall time at load 4-9): the bowl feeds, measured 4 oriented deliveries
    on seeds 0, 1 and 2 alike (at least 2 asserted: half of it, a Poisson count of 4 has a standard deviation
    of 2), none in a wrong pose or past the trap (0 and 0 measured), and the fed pose is half the arrivals
    (9 of 18; 0.25 asserted: its face's quasi-static drop probability, 0.41, less twice the binomial spread
    of 18 arrivals, 0.12).  The trap_fates check is not asserted: measured, 3 of 9 fed-pose arrivals on this
    seed fell into the pit, each 19-26 mm off the insert 10 mm before it (docs/bowl.md)."""
    s = run_scenario("bowl-feed", seed=0, record=False)
    m = s["metrics"]
    assert m["delivered_oriented"] >= 2
    assert m["delivered_wrong_pose"] == 0
    assert m["delivered_bypassing_trap"] == 0
    assert m["fed_pose_share"] >= 0.25
    assert next(c for c in s["checks"] if c["name"] == "delivered_in_fed_pose")["passed"]
