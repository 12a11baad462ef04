"""V-trap design: exact solution set against a brute-force placement sweep, and the paper's lemmas."""

from __future__ import annotations

import numpy as np
import pytest
import shapely.geometry as sg
import trimesh
from vtrap_brute import placement_safe, trap_passes

from feedsim.bowl import traps
from feedsim.bowl.poses import FloorFeatures, TrackPose, star_hull, track_poses
from feedsim.parts3d.library import load_part3d
from feedsim.parts3d.part import make_part

W = 0.045


def _poses(name: str):
    return track_poses(load_part3d(name))


def _design(name: str, step_deg: float = 6.0):
    return traps.design(
        _poses(name),
        W,
        (np.deg2rad(20), np.deg2rad(160)),
        (np.deg2rad(20), np.deg2rad(175)),
        alpha_step_rad=np.deg2rad(step_deg),
        all_curves=True,
    )


def test_box_poses():
    poses = _poses("box")
    # 3 face classes x 2 wall-edge classes; each class stands for 2 floor faces x 2 wall edges
    assert len(poses) == 6
    assert [p.multiplicity for p in poses] == [4] * 6
    for p in poses:
        assert len(p.features.polygons) == 1 and len(p.features.polygons[0]) == 4


@pytest.mark.parametrize("name", ["box", "l-block", "wedge", "stepped-block", "chamfered-peg", "tetrahedron"])
def test_poses_rest_on_floor_and_wall(name):
    part = load_part3d(name)
    for p in track_poses(part):
        v = part.mesh.vertices @ p.transform[:3, :3].T + p.transform[:3, 3]
        scale = np.ptp(v, axis=0).max()
        assert v[:, 2].min() == pytest.approx(0, abs=1e-9 * scale)  # floor face on z = 0
        assert v[:, 1].min() == pytest.approx(0, abs=1e-9 * scale)  # wall edge on y = 0
        c = part.com @ p.transform[:3, :3].T + p.transform[:3, 3]
        assert np.allclose(c, p.com, atol=1e-12)
        hull = p.features.geometry().convex_hull
        assert hull.contains(sg.Point(p.com_xy))  # section 2.1: the floor contact supports C


def test_star_hull_is_star_shaped_and_covers_features():
    rng = np.random.default_rng(0)
    for p in _poses("l-block") + _poses("tetrahedron"):
        k = star_hull(p.features, p.com_xy)
        assert k.buffer(1e-12).covers(p.features.geometry())
        lo, hi = np.array(k.bounds[:2]), np.array(k.bounds[2:])
        for q in rng.uniform(lo, hi, size=(40, 2)):
            if k.contains(sg.Point(q)):  # Def. 3: the segment C q lies in K
                assert k.buffer(1e-12).covers(sg.LineString([p.com_xy, q]))


@pytest.mark.parametrize("name", ["box", "l-block", "tetrahedron", "wedge"])
def test_placement_safety_matches_convex_hull_test(name):
    """Lemma 4 plus the fall tests agree with 'C_i in the hull of the supported floor' on random placements."""
    rng = np.random.default_rng(1)
    poses = _poses(name)
    for _ in range(120):
        prep = traps.prepare(poses[rng.integers(len(poses))], W)
        a = rng.uniform(0.3, 2.6)
        b = rng.uniform(a + 0.01, 3.1)
        c = prep.c
        x0 = rng.uniform(c[0] + c[1] / np.tan(b), c[0] + c[1] / np.tan(a))
        exact = traps.placement_state(prep, a, b, x0) == "safe"
        assert exact == placement_safe(prep.features.geometry(), c, a, b, x0), (a, b, x0)


def _brute_force_agreement(name: str, n_each: int, n_placements: int) -> None:
    """Traps in Sigma pass exactly the fed pose on a dense placement sweep; traps outside pass 0 or >= 2.

    Traps are drawn 1e-3 rad away from every critical curve so that the brute-force grid (placements
    across the gap) does not miss an unsafe stretch near a tangency.
    """
    d = _design(name)
    rng = np.random.default_rng(2)
    geo = [(p.pose.id, p.features.geometry(), p.c) for p in d.preps if p.on_track]

    def brute(a, b):
        return [i for i, g, c in geo if trap_passes(g, c, a, b, n_placements)]

    inside = [s for s in d.solutions if s.beta_max - s.beta_min > 4e-3]
    assert inside, "this part has V-trap solutions"
    for s in rng.permutation(np.array(inside, dtype=object))[:n_each]:
        b = rng.uniform(s.beta_min + 1e-3, s.beta_max - 1e-3)
        assert brute(s.alpha, b) == [s.pose]
    tried = 0
    for j in rng.permutation(len(d.alphas)):
        a = d.alphas[j]
        crit = d.critical[:, j]
        b = rng.uniform(a + 0.05, np.deg2rad(175))
        if np.min(np.abs(crit[np.isfinite(crit)] - b)) < 1e-3 or np.sum(crit >= b) == 1:
            continue
        got = brute(a, b)
        assert len(got) != 1
        assert got == [int(i) for i in np.nonzero(crit >= b)[0]]
        tried += 1
        if tried == n_each:
            break
    assert tried == n_each


@pytest.mark.parametrize("name", ["box", "l-block"])
def test_brute_force_agreement(name):
    _brute_force_agreement(name, 2, 600)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["box", "l-block", "tetrahedron", "wedge", "stepped-block", "chamfered-peg"])
def test_brute_force_agreement_full(name):
    _brute_force_agreement(name, 6, 2000)


def test_critical_beta_is_the_safety_boundary():
    """Def. 2: T(alpha, F^c) passes, T(alpha, F^c + 1e-6) rejects (1e-6 >> the 1e-9 bisection bound)."""
    for prep in _design("l-block", 20.0).preps:
        if not prep.on_track:
            continue
        for a in np.deg2rad([30, 70, 110, 150]):
            fc = traps.critical_beta(prep, a)
            assert traps.trap_safe(prep, a, fc)
            if fc < np.deg2rad(175) - 1e-6:
                assert not traps.trap_safe(prep, a, fc + 1e-6)
            assert fc <= traps.fall_forward_beta(prep, a) + 1e-12
            assert fc <= traps.fall_backward_beta(prep, a) + 1e-12


def _points_pose(points, c) -> TrackPose:
    feats = FloorFeatures((), (), (), tuple(np.array(p, float) for p in points))
    return TrackPose(0, np.array([0, 0, -1.0]), np.eye(4), np.array([c[0], c[1], 0.01]), feats, np.zeros((2, 2)))


def test_lemma4_topple_b_constructed():
    """A tripod whose far leg is over the gap: both edges support it, but C_i lies above the chord
    of the two supported legs -> the part rotates away from the wall (|pr_b, pl_b| > pi)."""
    prep = traps.prepare(_points_pose([(-1.0, 0.1), (1.0, 0.1), (0.0, 2.0)], (0.0, 0.8)), 10.0)
    a, b = np.deg2rad(60), np.deg2rad(120)
    assert traps.placement_state(prep, a, b, 0.0) == "topple_b"
    assert not placement_safe(prep.features.geometry(), prep.c, a, b, 0.0)


def test_lemma4_topple_a_constructed():
    """Legs far out on both sides, the near-wall leg over the gap: C_i is below the chord of the two
    supported legs -> the part rotates towards the wall (|pl_a, pr_a| > pi)."""
    prep = traps.prepare(_points_pose([(-1.0, 1.5), (1.0, 1.5), (0.0, 0.05)], (0.0, 0.8)), 10.0)
    a, b = np.deg2rad(60), np.deg2rad(120)
    assert traps.placement_state(prep, a, b, 0.0) == "topple_a"
    assert not placement_safe(prep.features.geometry(), prep.c, a, b, 0.0)
    safe = traps.prepare(_points_pose([(-1.0, 1.5), (1.0, 1.5), (0.6, 0.05)], (0.0, 0.8)), 10.0)
    assert traps.placement_state(safe, a, b, 0.0) == "safe"
    assert placement_safe(safe.features.geometry(), safe.c, a, b, 0.0)


def _ellipse_prism(n_base: int) -> trimesh.Trimesh:
    # unequal spacing on a circle: every base point is a hull vertex, no symmetry merges poses,
    # and every cap edge supports the projected C (its foot is the edge midpoint)
    t = 2 * np.pi * (np.arange(n_base) + 0.3 * np.sin(np.arange(n_base))) / n_base
    base = np.c_[0.02 * np.cos(t), 0.02 * np.sin(t)]
    pts = np.vstack([np.c_[base, np.zeros(n_base)], np.c_[base, np.full(n_base, 0.012)]])
    return trimesh.convex.convex_hull(pts)


@pytest.mark.parametrize("n_base", [6, 12, 24])
def test_lemma1_total_floor_feature_complexity(n_base):
    """Lemma 1: sum_i n_i = O(n^2).  Explicit bound from the proof: each floor contact (a hull face
    with v_f vertices) has at most n wall contacts, and sum_f v_f = 2 E <= 2 (3 n - 6), so
    sum_i n_i <= n (6 n - 12) (congruent poses counted with their multiplicity).  Prisms attain the
    quadratic order: each cap (n/2 vertices) has up to n/2 wall contacts."""
    mesh = _ellipse_prism(n_base)
    n = len(mesh.vertices)
    assert n == 2 * n_base
    poses = track_poses(make_part("prism", mesh))
    total = sum(p.features.vertex_count() * p.multiplicity for p in poses)
    assert total <= n * (6 * n - 12)
    caps = [p for p in poses if p.features.polygons and len(p.features.polygons[0]) == n_base]
    # every cap edge supports the projected C -> 2 caps x n/2 wall contacts x n/2 vertices = n^2 / 2
    assert sum(p.features.vertex_count() for p in caps) == n * n // 2
