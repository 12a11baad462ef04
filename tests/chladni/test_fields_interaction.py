"""Field values and part-field interaction (eqs. 1-2): exact kernel vs closed forms and shapely."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.chladni import interaction
from feedsim.chladni.fields import FieldSequence, SqueezeField, SumField, paper_vocabulary
from feedsim.planar import builtin_part


def _wrench(field, part, poses):
    fp = interaction.footprints_of([part])
    fp = interaction.tiled(fp, len(poses))
    p0, p1, c = interaction.place(fp, poses)
    return field.wrench(p0, p1, fp.owner, c)


def test_squeeze_field_value_points_to_the_line():
    f = SqueezeField(math.radians(60), (0.01, -0.02), name="C")
    pts = np.array([[0.1, 0.0], [-0.1, 0.0], [0.01, -0.02]])
    v = f.value(pts)
    d = f.distance(pts)
    # unit magnitude, antiparallel to the signed distance's normal
    np.testing.assert_allclose(np.hypot(v[:2, 0], v[:2, 1]), 1.0, rtol=1e-15)
    assert np.all(np.sign(v[:2] @ f.normal) == -np.sign(d[:2]))
    np.testing.assert_array_equal(v[2], [0.0, 0.0])  # on the line


def test_rectangle_moment_closed_form_fig13():
    """Line through the centre meeting the right edge at (a/2, lam): M = a b (c_lam . (a/2, lam)) / |(a/2, lam)|
    with c_lam = (a lam / 3b, -b/4 + lam^2 / 3b) (paper section 5.3), and zero force (a bisector)."""
    part = builtin_part("R10")
    a, b = 0.022, 0.02
    lams = np.linspace(-0.0099, 0.0099, 23)
    for lam in lams:
        phi = math.atan2(lam, a / 2)
        field = SqueezeField(phi, (0.0, 0.0))
        force, moment = _wrench(field, part, np.array([[0.0, 0.0, 0.0]]))
        c = np.array([a * lam / (3 * b), -b / 4 + lam**2 / (3 * b)])
        m_exp = a * b * (c @ np.array([a / 2, lam])) / math.hypot(a / 2, lam)
        # tolerance: rounding of sums of m^3-sized products (1e-6 m^3 scale)
        assert moment[0] == pytest.approx(m_exp, abs=1e-18)
        np.testing.assert_allclose(force[0], 0.0, atol=1e-18)
    # the paper's roots: lam = 0 and lam = +-(b/2) sqrt(3 - 2 c^2)
    lam = 0.5 * b * math.sqrt(3 - 2 * 1.1**2)
    _, m = _wrench(SqueezeField(math.atan2(lam, a / 2), (0, 0)), part, np.array([[0.0, 0.0, 0.0]]))
    assert abs(m[0]) < 1e-20


def test_offset_and_far_field_closed_forms():
    part = builtin_part("R20")  # 0.024 x 0.02
    a, b = 0.024, 0.02
    f = SqueezeField(math.pi / 2, (0.0, 0.0), magnitude=2.5)  # vertical line x = 0, field -2.5 sign(x) x_hat... n = -x
    # centre at x0: area right of the line b (a/2 + x0) pushed left, rest pushed right
    for x0 in (-0.02, -0.005, 0.0, 0.003, 0.03):
        force, moment = _wrench(f, part, np.array([[x0, 0.01, 0.0]]))
        right = b * min(max(a / 2 + x0, 0.0), a)
        fx = 2.5 * ((a * b - right) - right)
        assert force[0, 0] == pytest.approx(fx, abs=1e-15)
        assert force[0, 1] == pytest.approx(0.0, abs=1e-15)
        assert moment[0] == pytest.approx(0.0, abs=1e-18)  # symmetric about the x axis through c


def test_kernel_matches_shapely_clipping_fig21_with_holes():
    part = builtin_part("fig21")
    rng = np.random.default_rng(7)
    field = paper_vocabulary()["C"] + paper_vocabulary()["B"]  # superposition, 4 constant pieces
    poses = np.column_stack([rng.uniform(-0.03, 0.09, 40), rng.uniform(-0.04, 0.06, 40), rng.uniform(0, 6.3, 40)])
    force, moment = _wrench(field, part, poses)
    regions = field.regions(1.0)
    for k, pose in enumerate(poses):
        poly = interaction.placed_polygon(part, pose)
        fr, mr = interaction.piecewise_wrench(poly, pose[:2], regions)
        # tolerance: shapely's clipping in double precision, relative to area (1e-3 m^2) and moment (1e-5 N m)
        np.testing.assert_allclose(force[k], fr, atol=1e-15)
        assert moment[k] == pytest.approx(mr, abs=1e-17)
    assert np.abs(force).max() > 1e-4  # the sample is not trivial


def test_superposition_and_sequence_algebra():
    v = paper_vocabulary()
    s = v["A"] + v["B"]
    assert isinstance(s, SumField) and s.name == "A+B"
    pts = np.array([[0.1, 0.1], [-0.05, 0.2]])
    np.testing.assert_allclose(s.value(pts), v["A"].value(pts) + v["B"].value(pts))
    seq = v["A"] * v["B"] * v["C"]
    assert isinstance(seq, FieldSequence) and seq.name == "ABC" and len(seq) == 3
    assert (seq * (v["D"] * v["A"])).name == "ABCDA"
    with pytest.raises(ValueError):
        SqueezeField(float("nan"), (0, 0))


def test_paper_vocabulary_geometry():
    v = paper_vocabulary()
    np.testing.assert_allclose(v["A"].line_intersection(v["B"]), [0.06, 0.04], atol=1e-15)
    np.testing.assert_allclose(v["C"].line_intersection(v["D"]), [0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(v["F"].line_intersection(v["G"]), [-0.06, -0.04], atol=1e-15)
    with pytest.raises(ValueError, match="parallel"):
        v["B"].line_intersection(v["F"])


def test_body_frame_fast_path_equals_placed_footprints():
    part = builtin_part("fig21")
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-0.05, 0.05, 30), rng.uniform(-0.05, 0.05, 30), rng.uniform(-7, 7, 30)])
    fp = interaction.tiled(interaction.footprints_of([part]), len(poses))
    p0, p1, c = interaction.place(fp, poses)
    for f in (paper_vocabulary()["D"], paper_vocabulary()["A"] + paper_vocabulary()["F"]):
        f1, m1 = f.wrench(p0, p1, fp.owner, c)
        f2, m2 = f.wrench_at_poses(fp, poses)
        # tolerance: rounding (the two paths sum the same terms in different frames)
        np.testing.assert_allclose(f2, f1, atol=1e-17)
        np.testing.assert_allclose(m2, m1, atol=1e-19)


def test_scalar_kernel_equals_numpy_kernel():
    """The few-edges scalar path (used by the MuJoCo hook) computes the same sums as the numpy path."""
    part = builtin_part("fig21")
    rng = np.random.default_rng(5)
    poses = np.column_stack([rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.05, 0.05, 3), rng.uniform(-7, 7, 3)])
    fp = interaction.tiled(interaction.footprints_of([part]), 3)
    assert len(fp.owner) <= interaction.SMALL_EDGES
    f = paper_vocabulary()["C"]
    f1, m1 = interaction.squeeze_wrench_small(fp, poses, f.point, f.normal, 2.0)
    p0, p1, c = interaction.place(fp, poses)
    f2, m2 = interaction.squeeze_wrench(p0, p1, fp.owner, c, np.asarray(f.point), f.normal, 2.0)
    np.testing.assert_allclose(f1, f2, atol=1e-17)  # rounding only
    np.testing.assert_allclose(m1, m2, atol=1e-19)


def test_scalar_kernel_superposition_equals_sum_of_terms():
    part = builtin_part("L")
    fp = interaction.tiled(interaction.footprints_of([part]), 2)
    poses = np.array([[0.05, 0.03, 0.4], [-0.02, 0.05, 2.9]])
    v = paper_vocabulary()
    s = v["A"] + v["F"] + SqueezeField(0.3, (0.01, 0.0), -1.0)
    f1, m1 = s.wrench_at_poses(fp, poses)  # one scalar pass over the three lines
    p0, p1, c = interaction.place(fp, poses)
    f2 = sum(t.wrench(p0, p1, fp.owner, c)[0] for t in s.terms)
    m2 = sum(t.wrench(p0, p1, fp.owner, c)[1] for t in s.terms)
    np.testing.assert_allclose(f1, f2, atol=1e-17)  # rounding only
    np.testing.assert_allclose(m1, m2, atol=1e-19)


def test_pure_modules_import_no_mujoco():
    """Fields, interaction, first-order simulator and grammar planner are pure (no MuJoCo)."""
    import subprocess
    import sys

    code = (
        "import sys; import feedsim.chladni.fields, feedsim.chladni.interaction, feedsim.chladni.firstorder, "
        "feedsim.chladni.grammar, feedsim.chladni.grammar_graph, feedsim.sim.force_fields; "
        "print('mujoco' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
