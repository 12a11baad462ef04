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


# -- large meshes, small parts, damaged caches (issue 9) ---------------------------------------
def _trimesh_poses(mesh, com):
    return mesh.compute_stable_poses(center_mass=com, sigma=0.0, n_samples=1)


@pytest.mark.parametrize("name", builtin_names())
def test_vectorised_stable_poses_match_trimesh(name):
    from feedsim.parts3d.stable import _compute_stable_poses

    part = load_part3d(name)
    t_ref, p_ref = _trimesh_poses(part.mesh, part.com)
    t_new, p_new = _compute_stable_poses(part.hull, part.com)
    assert len(p_new) == len(p_ref)
    for t, p in zip(t_ref, p_ref, strict=True):
        # matched by facet normal (ties between symmetric faces may be ordered differently)
        j = int(np.argmin(np.linalg.norm(t_new[:, 2, :3] - t[2, :3], axis=1)))
        # both sum the same solid angles and build the same frames: rounding only (1e-12)
        assert p_new[j] == pytest.approx(p, abs=1e-12)
        np.testing.assert_allclose(t_new[j], t, atol=1e-12)


def test_vectorised_stable_poses_match_trimesh_random_hulls():
    from feedsim.parts3d.stable import _compute_stable_poses

    rng = np.random.default_rng(7)
    for _ in range(6):
        mesh = trimesh.convex.convex_hull(rng.normal(size=(80, 3)) * [0.02, 0.015, 0.01])
        com = mesh.center_mass + rng.normal(size=3) * 0.002
        t_ref, p_ref = _trimesh_poses(mesh, com)
        t_new, p_new = _compute_stable_poses(mesh, com)
        assert sorted(np.round(p_new, 12)) == pytest.approx(sorted(np.round(p_ref, 12)), abs=1e-12)


def test_convex_mesh_is_its_own_hull_nonconvex_is_not():
    cube = load_part3d("cube")
    assert cube.hull is cube.mesh  # convex: no qhull
    lb = load_part3d("l-block")
    assert lb.hull is not lb.mesh and lb.hull.volume > lb.mesh.volume


def test_0402_chip_accepted_0201_refused(tmp_path):
    chip = tmp_path / "c0402.stl"
    trimesh.creation.box(extents=(0.001, 0.0005, 0.00035)).export(chip)
    part = load_part3d(str(chip))
    assert np.linalg.eigvalsh(part.inertia_com)[0] > 1e-15  # above MuJoCo's mjMINVAL
    tiny = tmp_path / "c0201.stl"
    trimesh.creation.box(extents=(0.0006, 0.0003, 0.0003)).export(tiny)
    with pytest.raises(InputError, match="too small to simulate"):
        load_part3d(str(tiny))


def test_nan_mesh_and_directory_messages(tmp_path):
    bad = tmp_path / "nan.obj"
    bad.write_text("v nan nan nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(InputError, match="non-finite vertex coordinates"):
        load_part3d(str(bad))
    (tmp_path / "d.stl").mkdir()
    with pytest.raises(InputError, match="is a directory"):
        load_part3d(str(tmp_path / "d.stl"))


def test_face_limit_read_from_binary_stl_header(tmp_path):
    from feedsim.parts3d.limits import MAX_FACES

    big = tmp_path / "big.stl"
    n = MAX_FACES + 1
    with big.open("wb") as fh:
        fh.write(b"\0" * 80 + n.to_bytes(4, "little"))
        fh.truncate(84 + 50 * n)  # sparse: only the header is read
    with pytest.raises(InputError, match=f"limited to {MAX_FACES} faces"):
        load_part3d(str(big))


@pytest.mark.parametrize(
    "content",
    [b"garbage", b"", b"PK\x03\x04" + b"\0" * 30, "keyless", "bad-index"],
    ids=["garbage", "empty", "truncated", "keyless", "bad-index"],
)
def test_damaged_coacd_cache_entry_is_rebuilt(tmp_path, content):
    from feedsim.parts3d.decompose import DEFAULT_THRESHOLD, _cache_file, _read_cache

    part = load_part3d("l-block")
    path = _cache_file(part, DEFAULT_THRESHOLD, tmp_path)
    path.parent.mkdir(parents=True)
    if content == "keyless":
        np.savez(path, other=np.arange(3))
    elif content == "bad-index":
        np.savez(path, count=np.array(1), v0=np.zeros((4, 3)), f0=np.full((4, 3), 9))
    else:
        path.write_bytes(content)
    with pytest.warns(RuntimeWarning, match=str(path.name)):  # the warning names the file
        pieces = convex_pieces(part, cache_dir=tmp_path)
    assert 1 <= len(pieces) <= 32
    assert len(_read_cache(path)) == len(pieces)  # rewritten valid
    assert (path.stat().st_mode & 0o777) == 0o666 & ~_umask()
    assert not list(path.parent.glob("*.tmp"))


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_coacd_cache_entry_that_is_a_directory(tmp_path):
    from feedsim.parts3d.decompose import DEFAULT_THRESHOLD, _cache_file

    part = load_part3d("l-block")
    path = _cache_file(part, DEFAULT_THRESHOLD, tmp_path)
    path.mkdir(parents=True)
    with pytest.raises(InputError, match="exists and is not a file"):
        convex_pieces(part, cache_dir=tmp_path)


def test_separate_solids_refused_nested_cavity_accepted():
    cube = trimesh.creation.box((0.02, 0.02, 0.02))
    apart = cube.copy()
    apart.apply_translation((0.1, 0.0, 0.0))
    with pytest.raises(InputError, match="2 separate solids"):
        make_part("pair", trimesh.util.concatenate([cube, apart]))
    # A hollow cube (an inward-facing inner shell) is one rigid body: its mass is the shell's.
    outer = trimesh.creation.box((0.04, 0.04, 0.04))
    inner = cube.copy()
    inner.invert()
    part = make_part("hollow", trimesh.util.concatenate([outer, inner]))
    expected_kg = DEFAULT_DENSITY_KG_M3 * (0.04**3 - 0.02**3)
    assert part.mass_kg == pytest.approx(expected_kg, rel=1e-9)  # exact volumes of two boxes: float rounding only
