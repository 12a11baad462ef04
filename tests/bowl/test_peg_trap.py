"""The chamfered peg's two feedable poses are one shift apart (issue 12): the proven overhang bound,
the trade-off between the fed pose's cap and the mirror's stretch, the drive, and (MuJoCo) the slower
drive at which a V-trap separates them.  docs/bowl.md, "The chamfered peg"."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from feedsim.bowl import hopping, traps
from feedsim.bowl.poses import track_poses
from feedsim.bowl.track import TRACK
from feedsim.parts3d.library import load_part3d

W = TRACK.width_m
SLOW = 1.5  # g: the slower trap drive of the peg's validation (20 Hz; every pose still conveys, docs/bowl.md)
# `vtrap design chamfered-peg --accel-g 1.5` with the fed pose capped 0.1 mm off the wall, turned 0.25 deg,
# its centre of mass kept 1.8 mm inside its support (--fed-margin): docs/bowl.md's validated slow-drive design
SLOW_CAP = ("0.0001", "0.004363")
SLOW_MARGIN = "0.0018"
SLOW_TRAP = (1.3744467859455345, 2.747423050841559)  # its dynamic_trap (alpha, beta), rad (the slow test checks)


def _peg():
    part = load_part3d("chamfered-peg")
    return part, track_poses(part)


def test_peg_mirror_poses_are_one_shift_apart():
    """Poses 1 and 3 (lying along the track, chamfer first / last) have the same floor facet seen from C,
    shifted by the difference of the facet's ends: found, and only where it is so."""
    _, poses = _peg()
    preps = [traps.prepare(p, W) for p in poses]
    pairs = traps.translated_pairs(preps)
    assert [tp.poses for tp in pairs] == [(1, 3)]
    f1, f3 = (np.vstack(poses[i].features.polygons) for i in (1, 3))
    assert pairs[0].offset_m == pytest.approx(f3[:, 0].min() - f1[:, 0].min(), abs=1e-9)  # m: the tolerance
    assert pairs[0].offset_m == pytest.approx(f3[:, 0].max() - f1[:, 0].max(), abs=1e-9)
    assert pairs[0].bound_holds_when_fed(1) and pairs[0].bound_holds_when_fed(3) and pairs[0].same_height
    for name in ("box", "tetrahedron", "hex-prism"):  # every pose of these differs in shape
        assert traps.translated_pairs([traps.prepare(p, W) for p in track_poses(load_part3d(name))]) == []


@pytest.mark.parametrize("name", ["chamfered-peg", "l-block"])
def test_translated_overhang_bound_holds_at_random_traps(name):
    """At every trap that passes one pose of a shifted pair, the other's centre of mass lies at most |d|
    outside its remaining support (shapely's overhang depth, not the event sweep), both ways."""
    poses = track_poses(load_part3d(name))
    preps = [traps.prepare(p, W) for p in poses]
    tp = traps.translated_pairs(preps)[0]
    rng = np.random.default_rng(12)
    for fed, other in (tp.poses, tp.poses[::-1]):
        depths = []
        for _ in range(1500):
            a = rng.uniform(0.35, 2.8)
            b = rng.uniform(a + 0.05, 3.1)
            if traps.trap_safe(preps[fed], a, b) and not traps.trap_safe(preps[other], a, b):
                depths.append(hopping.overhang_depth(preps[other], a, b))
        assert len(depths) >= 5, "the sample must reach traps that reject the other pose"
        assert max(depths) <= tp.overhang_bound_m * (1 + 1e-6)  # relative: shapely's round-off
        assert max(depths) > 0.1 * tp.overhang_bound_m  # the sample probes the bound, not only shallow cases


def test_fed_cap_trades_the_fed_margin_for_the_mirror(capsys):
    """The design's cap on the fed pose (0.5 mm off the wall, turned 1 deg by default) leaves the mirror a
    0.1 mm stretch; a smaller cap (the slower drive's) buys a longer stretch, and the chosen trap still
    passes the fed pose perturbed by the smaller cap (and not by the default one)."""
    from feedsim.cli import main

    base = [
        "vtrap",
        "design",
        "chamfered-peg",
        "--alpha-range",
        "1.2,1.6",
        "--alpha-step",
        "0.008",
        "--dynamic-alphas",
        "4",
        "--json",
    ]
    rc = main([*base, "--accel-g", str(SLOW)])
    wide = json.loads(capsys.readouterr().out)["dynamic_trap"]
    rc2 = main([*base, "--accel-g", str(SLOW), "--fed-wall-gap", SLOW_CAP[0], "--fed-yaw", SLOW_CAP[1]])
    narrow = json.loads(capsys.readouterr().out)["dynamic_trap"]
    assert rc == rc2 == 0
    assert wide["fed_wall_gap_m"] == 0.0005 and wide["fed_yaw_rad"] == pytest.approx(math.radians(1.0))
    assert narrow["fed_wall_gap_m"] == float(SLOW_CAP[0]) and narrow["drive"]["accel_g"] == SLOW
    s_wide, s_narrow = (t["rejections"]["3"]["stretch_m"] for t in (wide, narrow))
    assert s_narrow > 5 * s_wide
    _, poses = _peg()
    fed = poses[narrow["pose"]]

    def passes(gap, yaw):
        return all(
            traps.trap_safe(
                traps.prepare(hopping.perturbed_pose(fed, wall_gap_m=gap, yaw_rad=y), W),
                narrow["alpha"],
                narrow["beta"],
            )
            for y in (-yaw, 0.0, yaw)
        )

    assert passes(float(SLOW_CAP[0]), float(SLOW_CAP[1]))
    assert not passes(0.0005, math.radians(1.0))
    for t in (wide, narrow):  # the mirror is named, with its proven bound
        (m,) = t["translated_unreliable"]
        assert m["pose"] == 3 and m["overhang_m"] <= m["overhang_bound_m"]


def test_fed_margin_floor_is_kept():
    """``min_fed_stability_m`` (``vtrap design --fed-margin``): the chosen trap keeps the fed pose's centre
    of mass at least that far inside its support; without it the small cap picks a trap below it."""
    part, poses = _peg()
    d = traps.design(poses, W, (1.1, 1.7), (math.radians(20), math.radians(175)), alpha_step_rad=math.radians(0.5))
    kw = dict(
        speed_m_s=0.0195,  # m/s: the conveying theory's at 1.5 g, 20 Hz (test_slower_drive_... below)
        drive=(SLOW, 20.0, math.radians(20.0)),
        slope_rad=TRACK.slope_rad,
        tilt_rad=TRACK.tilt_rad,
        wall_gap_m=1e-4,
        yaw_rad=math.radians(0.25),
        alphas=6,
    )
    free = hopping.robust_dynamic(d, part, **kw)
    floor = free.fed_stability_m + 1e-4  # m: above what the free choice keeps
    held = hopping.robust_dynamic(d, part, min_fed_stability_m=floor, **kw)
    assert held is not None and held.pose == free.pose == 1
    assert held.fed_stability_m >= floor > free.fed_stability_m


def test_slower_drive_gives_the_mirror_more_time():
    """The dynamic criterion at one trap: at 1.5 g (conveying theory 19.5 mm/s) the mirror dwells longer
    over its stretch than at the 2.5 g trap drive (34.8 mm/s), so its tip ratio is larger."""
    part, poses = _peg()
    a, b = 1.3963, 2.7473
    fast = hopping.dynamic_check(part, poses, W, a, b)[3]
    slow = hopping.dynamic_check(part, poses, W, a, b, drive=(SLOW, 20.0, math.radians(20.0)))[3]
    assert slow["tip_ratio"] > 2 * fast["tip_ratio"] > 0


def test_classify_pose_tells_the_mirror_apart():
    """A part's resting orientation names its pose: turned by pi about the vertical the peg's poses 1 and
    3 (and 0 and 2) swap; turned about its own axis onto another octagon facet it stays in its pose."""
    pytest.importorskip("mujoco")
    from feedsim.bowl.plant import classify_pose

    part, poses = _peg()

    def rz(t):
        return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])

    swap = {0: 2, 2: 0, 1: 3, 3: 1, 4: 4, 5: 5}
    for p in poses:
        R = p.transform[:3, :3]
        assert classify_pose(part, poses, R) == p.id
        assert classify_pose(part, poses, rz(math.pi) @ R) == swap[p.id]
        assert classify_pose(part, poses, rz(0.3) @ R @ rz(math.pi / 4)) == p.id  # the peg's axis: part z
    assert classify_pose(part, poses, np.eye(3) @ rz(0.1) @ poses[1].transform[:3, :3] @ _tip(0.4)) is None


def _tip(t: float) -> np.ndarray:
    return np.array([[1, 0, 0], [0, math.cos(t), -math.sin(t)], [0, math.sin(t), math.cos(t)]])


def test_bowl_trap_drive_and_width_defaults_are_the_trap_drive():
    """The scenario's new drive and width parameters default to the straight track's trap drive and the
    model's width, so every earlier sweep (docs/bowl.md) is unchanged by them."""
    pytest.importorskip("mujoco")
    from feedsim.bowl.plant import TRAP_DRIVE
    from feedsim.registry import get_scenario

    d = {p.name: p.default for p in get_scenario("bowl-trap").params}
    assert (d["accel_g"], d["freq_hz"], d["width_m"]) == (TRAP_DRIVE.accel_g, TRAP_DRIVE.freq_hz, TRACK.width_m)


def test_peg_slow_drive_sample():
    """CI sample (4 seeded crossings, ~3 s): at the slow-drive trap, 1.5 g, the mirror falls (2 seeds) and
    the fed pose passes (2 seeds).  The 20-runs-per-pose validation is the slow test below."""
    pytest.importorskip("mujoco")
    from feedsim.bowl import plant as bp

    part, poses = _peg()
    trap = bp.Trap(*SLOW_TRAP, 0.0)
    slow = bp.Drive(SLOW, 20.0, bp.TRAP_DRIVE.angle_rad)
    mirror = [bp.cross_trap(part, poses[3], trap, seed=k, drive=slow)["fate"] for k in range(2)]
    fed = [bp.cross_trap(part, poses[1], trap, seed=k, drive=slow)["fate"] for k in range(2)]
    assert mirror == ["rejected"] * 2 and fed == ["passed"] * 2, (mirror, fed)


@pytest.mark.slow
@pytest.mark.parametrize("accel,freq", [(SLOW, 20.0), (2.5, 40.0)])
def test_peg_slow_drive_20_runs_per_pose(capsys, tmp_path, accel, freq):
    """Issue 12's goal for the peg, on the model's track at a slower conveying drive (1.5 g at 20 Hz, or
    the trap drive's 2.5 g at 40 Hz): `vtrap design chamfered-peg --accel-g A --freq F --fed-wall-gap
    0.0001 --fed-yaw 0.004363 --fed-margin 0.0018` gives SLOW_TRAP at both; 20 seeded crossings per pose
    at that drive through the sweep engine (`vtrap check --sim`).  Asserted: the fed pose passes >= 19/20
    (measured 20/20 at both; 39/40 and 40/40 over seeds 0-39), the mirror is rejected 20/20 (40/40 at
    both; at the default drive and cap it crossed 20/20), and no other pose passes in its start pose or
    hangs: each falls, or (the peg standing on its chamfered end, which topples on the flat vibrating
    track too) stays on the track only in the fed pose (measured 15 and 3 of 40, the rest fell)."""
    pytest.importorskip("mujoco")
    from feedsim.cli import main

    drive = ["--accel-g", str(accel), "--freq", str(freq)]
    cap = ["--fed-wall-gap", SLOW_CAP[0], "--fed-yaw", SLOW_CAP[1], "--fed-margin", SLOW_MARGIN]
    rc = main(["vtrap", "design", "chamfered-peg", *drive, *cap, "--json"])
    t = json.loads(capsys.readouterr().out)["dynamic_trap"]
    assert rc == 0 and (t["alpha"], t["beta"]) == pytest.approx(SLOW_TRAP, abs=1e-9)  # rad: deterministic design
    assert t["fed_stability_margin_m"] >= float(SLOW_MARGIN) and t["unreliable_poses"] == [3]
    argv = ["vtrap", "check", "chamfered-peg", "--alpha", repr(t["alpha"]), "--beta", repr(t["beta"]), *drive, "--sim"]
    rc = main([*argv, "--runs", "20", "--out", str(tmp_path / "s.parquet"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and (out["drive"]["accel_g"], out["drive"]["freq_hz"]) == (accel, freq)
    assert out["fed_pose"] == t["pose"] == 1
    for r in out["poses"]:
        s = r["sim"]
        if r["id"] == t["pose"]:
            assert s["passed"] >= 19, r
            continue
        assert s["passed"] == 0 and s["stuck"] == 0 and s["errors"] == 0, r
        assert set(s.get("reoriented_into", {})) <= {str(t["pose"])}, r  # never left on the track misfed
        if r["id"] == 3:
            assert s["rejected"] == 20, r
