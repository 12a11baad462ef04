"""Section 4: hopping parts escape traps whose unsafe stretch they can jump."""

from __future__ import annotations

import numpy as np
import pytest
from vtrap_brute import placement_safe

from feedsim.bowl import hopping, traps
from feedsim.bowl.poses import track_poses
from feedsim.parts3d.library import load_part3d

W = 0.045


def _design():
    poses = track_poses(load_part3d("l-block"))
    return traps.design(
        poses, W, (np.deg2rad(40), np.deg2rad(60)), (np.deg2rad(20), np.deg2rad(175)), alpha_step_rad=np.deg2rad(10)
    )


def test_merge_false_safety():
    iv = [(0.0, 1.0), (1.2, 2.0), (3.0, 3.5)]
    assert hopping.merge_false_safety(iv, 0.3) == [(0.0, 2.0), (3.0, 3.5)]
    assert hopping.merge_false_safety(iv, 0.1) == iv
    assert hopping.longest_unsafe(hopping.merge_false_safety(iv, 1.5)) == 3.5


def test_jump_longer_than_unsafe_stretch_escapes():
    d = _design()
    sol = d.solutions[0]
    quasi = hopping.check_solution(d, sol, 0.0, 0.0)
    assert quasi.jump_valid  # d_j = 0: the quasi-static design
    lengths = quasi.longest_unsafe_m
    shortest = min(lengths, key=lengths.get)
    # a jump just shorter than every unsafe stretch: still feeds
    assert hopping.check_solution(d, sol, 0.99 * lengths[shortest], 0.0).jump_valid
    # a jump longer than the shortest stretch: that pose escapes, the trap no longer feeds
    chk = hopping.check_solution(d, sol, 1.01 * lengths[shortest], 0.0)
    assert not chk.jump_valid and shortest in chk.escapes
    assert set(chk.escapes) == {i for i, L in lengths.items() if L <= 1.01 * lengths[shortest]}


def test_unsafe_stretch_length_matches_brute_force():
    """The exact unsafe x0 length equals a dense brute-force count (to 2 grid steps)."""
    d = _design()
    sol = d.solutions[0]
    for prep in d.preps:
        if prep.pose.id == sol.pose or not prep.on_track:
            continue
        iv = traps.unsafe_intervals(prep, sol.alpha, sol.beta_max)
        c = prep.c
        xs = np.linspace(c[0] + c[1] / np.tan(sol.beta_max), c[0] + c[1] / np.tan(sol.alpha), 1500)
        step = xs[1] - xs[0]
        bad = np.array([not placement_safe(prep.features.geometry(), c, sol.alpha, sol.beta_max, x) for x in xs])
        assert abs(bad.sum() * step - sum(b - a for a, b, _ in iv)) <= 2 * step * max(1, len(iv))
        break


def test_wall_gap_sensitivity_of_the_fed_pose():
    """A V-trap's apex is on the wall, and wall points are never over the gap: a pose that hugs the wall
    keeps its wall edge supported.  0.5 mm off the wall the l-block's fed pose loses that: at alpha 0.4756
    its critical beta falls from 2.848 to about 1.55 rad (the trap then rejects it), at alpha 1.0 only to
    2.826 (measured here; MuJoCo rejected the fed pose 3/20 with the first, 0/20 with the second)."""
    poses = track_poses(load_part3d("l-block"))
    fed = poses[3]
    far = hopping.perturbed_pose(fed, wall_gap_m=0.0005)
    assert min(np.min(q[:, 1]) for q in far.features.polygons) == pytest.approx(0.0005)
    small, big = 0.4756, 1.0
    c0 = traps.critical_beta(traps.prepare(fed, W), small)
    c1 = traps.critical_beta(traps.prepare(far, W), small)
    assert c0 - c1 > 1.0  # rad: the wall edge carried the fed pose over the whole gap
    d0 = traps.critical_beta(traps.prepare(fed, W), big)
    d1 = traps.critical_beta(traps.prepare(far, W), big)
    assert 0 < d0 - d1 < 0.05  # a gentle loss at the steeper left edge


def test_wall_gap_moves_the_wall_contact_not_the_floor_face():
    """The chamfered peg lying along the track (pose 1) touches the wall with the octagon facet beside its
    floor facet, which begins 3.25 mm out.  Off the wall by 0.5 mm its floor facet begins 3.75 mm out (an
    earlier version put the floor facet's edge at 0.5 mm, i.e. pushed the peg 2.75 mm into the wall, and
    its "perturbed" critical beta rose from 2.682 to 2.92 rad: the designed trap then sat 0.004 rad under
    the real one and the fed pose fell in 19 of 20 MuJoCo runs, docs/bowl.md).  Turned about C against
    the wall it pivots about an end of its wall edge; both must lower the critical beta."""
    fed = track_poses(load_part3d("chamfered-peg"))[1]
    far = hopping.perturbed_pose(fed, wall_gap_m=0.0005)
    y0 = min(np.min(q[:, 1]) for q in fed.features.polygons)
    assert y0 > 0.003  # the floor facet does not reach the wall
    assert min(np.min(q[:, 1]) for q in far.features.polygons) == pytest.approx(y0 + 0.0005, abs=1e-12)
    alpha = 0.7810
    c0 = traps.critical_beta(traps.prepare(fed, W), alpha)
    assert traps.critical_beta(traps.prepare(far, W), alpha) < c0 - 0.03  # rad: measured 2.682 -> 2.613
    for yaw in (-1.0, 1.0):
        turned = hopping.perturbed_pose(fed, yaw_rad=np.deg2rad(yaw))
        assert np.min(turned.wall_edge[:, 1]) == pytest.approx(0.0, abs=1e-12)  # one end stays on the wall
        assert traps.critical_beta(traps.prepare(turned, W), alpha) < c0 - 0.02  # measured 2.650, 2.636


def test_per_pose_jump_distances():
    """Measured d_j per pose (a mapping): only the pose whose own d_j reaches its stretch escapes."""
    d = _design()
    sol = d.solutions[0]
    lengths = hopping.check_solution(d, sol, 0.0, 0.0).longest_unsafe_m
    pid = min(lengths, key=lengths.get)
    other = max(lengths, key=lengths.get)
    chk = hopping.check_solution(d, sol, {pid: 1.01 * lengths[pid]}, {})
    assert chk.escapes == (pid,)
    # the same d_j given to another pose (whose stretch is longer) lets nothing escape
    assert hopping.check_solution(d, sol, {other: 1.01 * lengths[pid]}, {}).jump_valid


def test_most_robust_is_hop_aware():
    """most_robust with d_j = 0 is the quasi-static choice; with d_j above every stretch none is jump-valid;
    with a d_j below the chosen trap's smallest stretch the margin is that stretch minus d_j."""
    d = _design()
    s0, c0 = hopping.most_robust(d)
    s1, c1 = hopping.most_robust(d, jump_m={}, slide_m={})
    assert (s0.alpha, c0.beta) == (s1.alpha, c1.beta)
    assert hopping.most_robust(d, jump_m=1.0) is None  # 1 m: longer than any unsafe stretch
    smallest = min(c0.longest_unsafe_m.values())
    s2, c2 = hopping.most_robust(d, jump_m=0.5 * smallest)
    assert c2.jump_valid and min(c2.longest_unsafe_m.values()) > 0.5 * smallest


def test_overhang_depth_separates_shallow_topples():
    """docs/bowl.md: in the wedge's trap T(0.9076, 2.8453) pose 3 is topple-unsafe with C_i only ~0.08 mm
    outside its support (it crossed 19/20 in MuJoCo), pose 2 by ~9 mm (always fell); the fed pose 1: 0."""
    poses = track_poses(load_part3d("wedge"))
    a, b = 0.9076, 2.8453
    depth = {p.pose.id: hopping.overhang_depth(p, a, b) for p in (traps.prepare(poses[i], W) for i in (1, 2, 3))}
    assert depth[1] == 0.0
    assert 0.0 < depth[3] < 0.5e-3  # shallow: tenths of a mm (grid of 41 placements per interval)
    assert depth[2] > 2e-3
    # the largest distance is a real placement's: C_i is outside the hull of the remaining support there
    rows = {r["id"]: r for r in traps.check(poses, W, a, b)}
    assert rows[3]["overhang_depth_m"] == pytest.approx(depth[3], rel=1e-12)


def test_jump_valid_set_locates_beta_min_to_the_stated_tolerance():
    """A^s with a jump that raises beta_min: each row's beta_min is jump-valid and beta_min - 2 tol is
    not (the bracket [beta_min - tol, beta_min] holds the end; 2 tol: outside it by a full tolerance);
    rows are a subset of the quasi-static solutions with the same beta_max."""
    d = _design()
    sol = d.solutions[0]
    chk = hopping.check_solution(d, sol, 0.0, 0.0)
    jump = 0.5 * min(chk.longest_unsafe_m.values())
    rows = hopping.jump_valid_set(d, jump, 0.0)
    assert rows, "half the shortest stretch still feeds at F^s"
    quasi = {s.alpha: s for s in d.solutions}
    tol = traps.BETA_TOL_RAD
    raised = 0
    for r in rows:
        q = quasi[r.alpha]
        assert r.pose == q.pose and r.beta_max == q.beta_max and q.beta_min <= r.beta_min <= r.beta_max
        assert hopping.check_solution(d, q, jump, 0.0, beta=r.beta_min).jump_valid
        assert r.beta_tolerance_rad <= tol
        if r.beta_min > q.beta_min:
            raised += 1
            below = r.beta_min - 2 * tol
            assert below < q.beta_min or not hopping.check_solution(d, q, jump, 0.0, beta=below).jump_valid
    assert raised, "the jump must raise some beta_min, or the bisection is not exercised"
    with pytest.raises(ValueError):
        hopping.jump_valid_set(d, float("nan"), 0.0)
