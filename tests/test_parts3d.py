"""3-D parts: validation, mass properties, stable poses, convex decomposition cache."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from feedsim.errors import InputError
from feedsim.parts3d import builtin_names, load_part3d
from feedsim.parts3d.decompose import convex_pieces
from feedsim.parts3d.part import DEFAULT_DENSITY_KG_M3, make_part
from feedsim.parts3d.stable import match_rest_pose, stable_poses


@pytest.mark.parametrize("name", builtin_names())
def test_builtins_are_valid_solids(name):
    part = load_part3d(name)
    assert part.mesh.is_watertight
    assert part.mass_kg > 0
    # Inertia about the COM must be symmetric positive definite (a physical rigid body).
    eig = np.linalg.eigvalsh(part.inertia_com)
    assert np.all(eig > 0)
    probs = [p.probability for p in stable_poses(part)]
    assert abs(sum(probs) - 1.0) < 1e-9  # trimesh normalises the probabilities exactly
    for p in stable_poses(part):
        assert p.height_m > 0


def test_box_mass_properties_closed_form():
    part = load_part3d("box")  # 40 x 30 x 20 mm
    a, b, c = 0.04, 0.03, 0.02
    m = DEFAULT_DENSITY_KG_M3 * a * b * c
    assert part.mass_kg == pytest.approx(m, rel=1e-12)
    expected = m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(part.inertia_com, expected, rtol=1e-9, atol=1e-15)


def test_box_stable_poses_are_its_six_faces():
    poses = stable_poses(load_part3d("box"))
    assert len(poses) == 6
    heights = sorted(round(p.height_m, 12) for p in poses)
    assert heights == pytest.approx([0.01, 0.01, 0.015, 0.015, 0.02, 0.02], abs=1e-12)
    # Flattest faces (lowest COM) are the most probable.
    assert poses[0].height_m == pytest.approx(0.01, abs=1e-12)


def test_offset_com_shifts_stability():
    # COM pushed towards the +z face of the box: that face (normal +z) becomes most probable.
    part = load_part3d("box", com=np.array([0.0, 0.0, 0.008]))
    best = stable_poses(part)[0]
    np.testing.assert_allclose(best.normal, [0, 0, 1], atol=1e-9)
    assert best.height_m == pytest.approx(0.002, abs=1e-12)


def test_match_rest_pose_picks_nearest_normal():
    poses = stable_poses(load_part3d("cube"))
    i, angle = match_rest_pose(poses, np.array([0.0, 0.0, -1.0]))
    np.testing.assert_allclose(poses[i].normal, [0, 0, -1], atol=1e-9)
    assert angle < 1e-9


def test_open_mesh_rejected():
    mesh = trimesh.creation.box()
    mesh.update_faces(np.arange(len(mesh.faces) - 1))
    with pytest.raises(InputError, match="not closed"):
        make_part("open", mesh)


def test_com_outside_hull_rejected():
    with pytest.raises(InputError, match="outside"):
        load_part3d("cube", com=np.array([0.1, 0.0, 0.0]))


def test_unknown_part_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="unknown part 'nope'"):
        load_part3d("nope")
    with pytest.raises(InputError, match="no such file"):
        load_part3d(str(tmp_path / "missing.stl"))
    bad = tmp_path / "bad.stl"
    bad.write_text("this is not an STL file")
    with pytest.raises(InputError, match="bad.stl"):
        load_part3d(str(bad))


def test_mesh_file_roundtrip(tmp_path):
    path = tmp_path / "wedge.stl"
    load_part3d("wedge").mesh.export(path)
    part = load_part3d(str(path))
    assert part.name == "wedge"
    assert part.mass_kg == pytest.approx(load_part3d("wedge").mass_kg, rel=1e-6)  # STL stores float32


def test_convex_decomposition_is_cached_and_covers_part(tmp_path):
    part = load_part3d("l-block")
    assert not part.is_convex
    pieces = convex_pieces(part, cache_dir=tmp_path)
    assert len(pieces) >= 2
    assert list((tmp_path / "coacd").glob("*.npz"))
    again = convex_pieces(part, cache_dir=tmp_path)
    assert [len(p.vertices) for p in again] == [len(p.vertices) for p in pieces]
    # The union of convex pieces covers the part: their volumes add up to at least its volume
    # (less 2 %: coacd's hull vertices lie on the voxelised surface).
    assert sum(p.volume for p in pieces) >= 0.98 * part.mesh.volume
    # ...and do not bloat it much (each piece deviates < 5 % of the bounding diagonal).
    assert sum(p.volume for p in pieces) <= 1.25 * part.mesh.volume
