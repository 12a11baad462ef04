"""The dynamic topple criterion and the robust (dynamic) trap choice: pure parts, a small seeded
MuJoCo sample through the sweep engine, and (slow) the 20-runs-per-pose validation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from feedsim.bowl import hopping, traps
from feedsim.bowl.poses import gravity_in_track, gravity_projected, track_poses
from feedsim.bowl.track import TRACK
from feedsim.parts3d.library import load_part3d

W = 0.045
V = 0.035  # m/s, the conveying theory's speed at the trap drive (2.5 g, 20 Hz, 20 deg, mu 0.4)


def test_gravity_projection_matches_the_frame_rotation():
    s, t = 0.05, 0.08
    g = gravity_in_track(s, t)
    assert np.linalg.norm(g) == pytest.approx(1.0, abs=1e-12)
    # R = R_y(-s) R_x(t): g_track = (-sin s, -cos s sin t, -cos s cos t), derived by hand
    assert g == pytest.approx([-math.sin(s), -math.cos(s) * math.sin(t), -math.cos(s) * math.cos(t)], abs=1e-12)
    pose = track_poses(load_part3d("box"))[0]
    moved = gravity_projected(pose, s, t)
    h = pose.com[2]
    shift = moved.com - pose.com
    assert shift == pytest.approx([-h * math.tan(s) / math.cos(t), -h * math.tan(t), 0.0], abs=1e-12)
    assert moved.features is pose.features and moved.id == pose.id
    assert gravity_projected(pose, 0.0, 0.0) is pose


def test_integrate_tilt_constant_overhang_is_the_inverted_pendulum():
    """Constant e, constant g: phi = (e/h)(cosh(t/tau) - 1), so t_tip = tau acosh(1 + phi_c h / e)."""
    tau = 0.045
    for eps in (0.001, 0.01, 0.1):
        t_tip, _ = hopping.integrate_tilt(np.full(50, eps), 2.0, lambda t: np.full_like(t, 1 / tau**2), 4 * tau, 4)
        expect = tau * math.acosh(1 + hopping.TIP_ANGLE_RAD / eps)
        dt = min(4 * tau / 40, 2.0 / 50)
        assert np.all(np.abs(t_tip - expect) <= dt)  # reported at the end of the step that crosses phi_c
    # C inside the support (e < 0): the support holds it, it never tips
    t_tip, phi = hopping.integrate_tilt(np.full(20, -0.01), 1.0, lambda t: np.full_like(t, 1 / tau**2), 4 * tau, 4)
    assert np.all(np.isinf(t_tip)) and np.all(phi == 0.0)


def test_tip_ratio_separates_shallow_from_deep_topples():
    """Wedge at its quasi-static robust trap: pose 3 (0.08 mm overhang, crossed 19/20 in MuJoCo) is not a
    reliable rejection, pose 2 (9 mm, always rejected) is; slower conveying helps the shallow one."""
    part = load_part3d("wedge")
    poses = track_poses(part)
    a, b = 0.9076, 2.8453
    shallow, deep = (traps.prepare(poses[i], W) for i in (3, 2))
    g3, g2 = hopping.gyration_track(part, poses[3]), hopping.gyration_track(part, poses[2])
    t3 = hopping.tip_check(shallow, a, b, g3, V, hopping.TRAP_DRIVE)
    t2 = hopping.tip_check(deep, a, b, g2, V, hopping.TRAP_DRIVE)
    assert t3.overhang_m < 2e-4 and not t3.reliable
    assert t2.reliable and t2.tip_ratio > 5 * hopping.TIP_SAFETY
    slow = hopping.tip_check(shallow, a, b, g3, V / 2, hopping.TRAP_DRIVE)
    assert slow.tip_ratio > t3.tip_ratio  # twice the dwell over the same tipping time
    # tau: a rigid body of these proportions pivoting about a floor edge tips with tau ~ 40-50 ms
    assert 0.03 < t3.tau_s < 0.06
    # on the 3-degree track where it crossed (docs/bowl.md) the pose passes with C projected along gravity
    tilted = traps.prepare(gravity_projected(poses[3], TRACK.slope_rad, np.deg2rad(3.0)), W)
    assert traps.trap_safe(tilted, a, b)
    assert hopping.tip_check(tilted, a, b, g3, V, hopping.TRAP_DRIVE).tip_ratio == 0.0


def test_dynamic_trap_lies_in_sigma_and_reports_consistent_margins():
    part = load_part3d("l-block")
    poses = track_poses(part)
    d = traps.design(poses, W, (0.6, 1.2), (np.deg2rad(20), np.deg2rad(175)), alpha_step_rad=np.deg2rad(0.5))
    r = hopping.robust_dynamic(
        d, part, speed_m_s=V, drive=hopping.TRAP_DRIVE, slope_rad=TRACK.slope_rad, tilt_rad=TRACK.tilt_rad, alphas=4
    )
    assert r is not None and r.candidates > 0
    rows = traps.check(poses, W, r.alpha, r.beta)
    assert [x["id"] for x in rows if x["passes"]] == [r.pose]  # in Sigma: exactly the fed pose passes
    assert r.beta <= r.beta_cap + 1e-12 and r.beta_margin_rad >= 0
    assert r.min_tip_ratio == min(t.tip_ratio for t in r.tips.values())
    assert r.reliable == (not r.unreliable)
    assert set(r.unreliable) == {pid for pid, t in r.tips.items() if t.tip_ratio < hopping.TIP_SAFETY}
    assert r.fed_stability_m > 0  # the fed pose's C stays inside its support (both projections)
    out = json.loads(json.dumps(r.as_dict(), allow_nan=True))
    assert {"min_tip_ratio", "beta_margin_rad", "alpha_margin_rad", "rejections", "unreliable_poses"} <= set(out)


def test_trap_drive_matches_the_plant():
    plant = pytest.importorskip("feedsim.bowl.plant")
    d = plant.TRAP_DRIVE
    assert hopping.TRAP_DRIVE == pytest.approx((d.accel_g, d.freq_hz, d.angle_rad), abs=1e-15)


def _check_sim(capsys, part, runs, tmp_path, tilt=None):
    from feedsim.cli import main

    tilt_args = [] if tilt is None else ["--tilt", repr(tilt)]
    rc = main(["vtrap", "design", part, *tilt_args, "--json"])
    t = json.loads(capsys.readouterr().out)["dynamic_trap"]
    assert rc == 0 and t is not None
    argv = ["vtrap", "check", part, "--alpha", repr(t["alpha"]), "--beta", repr(t["beta"]), *tilt_args, "--sim"]
    rc = main([*argv, "--runs", str(runs), "--out", str(tmp_path / "s.parquet"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    return t, out


def test_check_sim_sample_through_the_sweep(capsys, tmp_path):
    """CI sample: one seeded crossing per pose of the box's dynamic trap, run by the sweep engine."""
    pytest.importorskip("mujoco")
    t, out = _check_sim(capsys, "box", 1, tmp_path)
    assert out["sweep"]["runs"] == len(out["poses"]) and out["sweep"]["errors"] == 0
    for r in out["poses"]:
        s = r["sim"]
        assert s["runs"] == 1
        if r["id"] == t["pose"]:
            assert s["passed"] == 1
        elif r["rejection_reliable"]:
            assert s["rejected"] == 1  # a reliable rejection never crossed in any validation run


def _fed_cap(pose, alpha: float) -> float:
    """The fed pose's critical beta 0.5 mm off the wall and turned 0, +-1 degree (the design's cap)."""
    return min(
        traps.critical_beta(
            traps.prepare(hopping.perturbed_pose(pose, wall_gap_m=5e-4, yaw_rad=np.deg2rad(y)), W), alpha
        )
        for y in (-1.0, 0.0, 1.0)
    )


def test_peg_fed_pose_falls_above_its_wall_contact_cap():
    """The chamfered peg lying along the track (pose 1) rests on an octagon facet that starts 3.25 mm off
    the wall.  Its earlier designed trap T(0.7810, 2.6781) passes it quasi-statically (critical beta
    2.682) but lies above its critical beta 0.5 mm off the wall or turned 1 degree about an end of its wall
    edge (2.545): MuJoCo drops it (19 of 20 runs, C tipping in as it crosses the left edge, 0.1-0.8 mm off
    the wall, turned -0.9 to +3.3 degrees).  The design with the corrected cap, T(1.6406, 2.7438), keeps
    beta under the cap and the pose passes (20 of 20).  Sample: 3 seeded crossings each (~3 s)."""
    pytest.importorskip("mujoco")
    from feedsim.bowl import plant as bp

    part = load_part3d("chamfered-peg")
    fed = track_poses(part)[1]
    old, new = (0.7810, 2.6781), (1.6406, 2.7438)
    for a, b in (old, new):
        assert traps.trap_safe(traps.prepare(fed, W), a, b)  # both pass the exact pose
    assert old[1] > _fed_cap(fed, old[0]) + 0.1  # rad: far above the perturbed pose's critical beta
    assert new[1] <= _fed_cap(fed, new[0])
    fates = {t: [bp.cross_trap(part, fed, bp.Trap(*t, 0.0), seed=k)["fate"] for k in range(3)] for t in (old, new)}
    assert fates[old] == ["rejected"] * 3, fates
    assert fates[new] == ["passed"] * 3, fates


GOAL_PARTS = ["box", "l-block", "wedge", "tetrahedron", "stepped-block", "tri-prism", "hex-prism", "cube"]


@pytest.mark.slow
@pytest.mark.parametrize("part", GOAL_PARTS)
def test_dynamic_trap_20_runs_per_pose(capsys, tmp_path, part):
    """The issue's goal on the model's track (1-degree tilt): 20 seeded crossings per stable pose of the
    designed (dynamic) trap through the sweep engine (``vtrap check --sim``); the fed pose passes >= 19/20
    (95 %) and every other pose is rejected 20/20 (fell through; reoriented or passed would fail it).
    Measured for all eight built-ins (docs/bowl.md); at 3 degrees the wedge, tetrahedron, stepped block and
    hex prism missed it (shallow poses riding across on the tilt's load)."""
    pytest.importorskip("mujoco")
    t, out = _check_sim(capsys, part, 20, tmp_path)
    assert t["tilt_rad"] == pytest.approx(TRACK.tilt_rad)
    for r in out["poses"]:
        s = r["sim"]
        assert s["passed"] >= 19 if r["id"] == t["pose"] else s["rejected"] == 20, r


@pytest.mark.slow
def test_peg_designed_trap_20_runs_per_pose(capsys, tmp_path):
    """The chamfered peg misses the goal, as its design says: Sigma feeds only its two lying-along poses 1
    and 3, mirror images whose floor facets differ by the 2 mm chamfer, and under the fed pose's
    wall-contact cap no trap rejects the mirror reliably (``reliable: false``, unreliable pose 3, a 0.12 mm
    stretch).  Asserted: the fed pose passes >= 19/20 (measured 20/20), no pose the criterion calls a
    reliable rejection ever passes in its start pose (some stay on the track reoriented or hang in the
    trap: the paper's second idealisation), and the one unreliable pose is the mirror (it crossed 20/20)."""
    pytest.importorskip("mujoco")
    t, out = _check_sim(capsys, "chamfered-peg", 20, tmp_path)
    assert not t["reliable"] and t["unreliable_poses"] == [3]
    for r in out["poses"]:
        s = r["sim"]
        if r["id"] == t["pose"]:
            assert s["passed"] >= 19, r
        elif r["rejection_reliable"]:
            assert s["passed"] == 0 and s["errors"] == 0, r  # fell, or stayed on the track in another pose


def test_trap_space_plot_marks_the_designed_trap(tmp_path):
    """The figure's artists, not only its file: the mark at the designed (alpha, beta) in degrees, inside
    the axes; one critical curve per pose with a finite F_i^c; one Sigma legend entry per fed pose."""
    from matplotlib.collections import Collection
    from matplotlib.lines import Line2D

    from feedsim.bowl.plots import plot_trap_space

    poses = track_poses(load_part3d("box"))
    d = traps.design(poses, W, (0.6, 0.9), (np.deg2rad(20), np.deg2rad(175)), alpha_step_rad=0.05, all_curves=True)
    s = d.solutions[len(d.solutions) // 2]
    a, b = s.alpha, 0.5 * (s.beta_min + s.beta_max)
    out = tmp_path / "ts.png"
    fig = plot_trap_space(d, out, "box", {"dynamic_trap": (a, b)})
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (ax,) = fig.axes
    marks = [ln for ln in ax.get_lines() if ln.get_gid() == "mark:dynamic_trap"]
    assert len(marks) == 1 and marks[0].get_label() == "dynamic_trap"
    x, y = marks[0].get_xydata()[0]
    # rad -> deg is the only arithmetic between the design's numbers and the artist: round-off only
    assert x == pytest.approx(math.degrees(a), rel=1e-12) and y == pytest.approx(math.degrees(b), rel=1e-12)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= x <= x1 and y0 <= y <= y1  # drawn where it can be seen
    labels = {h.get_label() for h in ax.get_legend().legend_handles}
    assert "dynamic_trap" in labels
    curves = {ln.get_label() for ln in ax.get_lines() if isinstance(ln, Line2D)}
    finite = {f"F{i}c" for i in range(d.critical.shape[0]) if np.any(np.isfinite(d.critical[i]))}
    assert finite and finite <= curves
    cells = {c.get_label() for c in ax.collections if isinstance(c, Collection)}
    assert {f"Sigma: feeds pose {p}" for p in {q.pose for q in d.solutions}} <= cells
