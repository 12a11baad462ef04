"""The recorder's setup path, made cheaper, gives what it gave before.

- ``geometry.drawable_geoms`` (each model array read once) and ``foxglove.scene_update`` /
  ``_add_shape`` (primitives filled in place) against the implementations they replaced (kept
  here as references): the same shapes (dtypes, shapes and bytes of every array) and the same
  serialised ``/scene`` and prediction-ghost messages, for every drawn geom type.
- ``outputs.begin`` (the temporary file made at once, the folder's checks only when that fails)
  against what it did before (``check_writable(probe=False)``, then ``PendingFile``): the same
  ``InputError`` message, or the same kind of temporary file, for every way a target can be wrong.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import mujoco
import numpy as np
import pytest
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

from feedsim import outputs
from feedsim.errors import InputError
from feedsim.paths import MODELS_DIR
from feedsim.recording import foxglove, geometry
from feedsim.recording.geometry import GROUND_RGBA, VISUAL_GROUP_MAX, GeomShape, body_name, geom_mesh

# Every drawn type; materials with and without MuJoCo's default rgba; bodies drawn with their
# visual geoms and a body with none (drawn with its collision geoms); unnamed bodies and geoms;
# an infinite and a finite plane; -0.0 in a position.
XML = """
<mujoco>
  <asset>
    <material name="red" rgba="1 0 0 1"/>
    <material name="blue" rgba="0 0 1 0.5"/>
    <mesh name="tet" vertex="0 0 0  1 0 0  0 1 0  0 0 1"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" material="red"/>
    <geom type="plane" size="2 3 1" pos="0 0 -1"/>
    <body name="a" pos="0 0 1">
      <freejoint/>
      <geom type="box" size="0.1 0.2 0.3" material="blue"/>
      <geom type="box" size="0.1 0.2 0.3" material="blue" rgba="0.5 0.5 0.5 1"/>
      <geom type="box" size="0.1 0.2 0.3" material="blue" rgba="0.5 0.5 0.5000001 1"/>
      <geom name="cap" type="capsule" size="0.05 0.2" quat="0.9 0.1 0.3 -0.2" pos="0.1 -0.0 0"/>
      <geom type="cylinder" size="0.05 0.1" euler="30 20 10" rgba="0.2 0.3 0.4 0.9"/>
      <geom type="ellipsoid" size="0.1 0.2 0.05" group="2"/>
      <geom type="sphere" size="0.07" pos="0 0 0.5" group="1"/>
      <geom type="sphere" size="0.07" group="3"/>
    </body>
    <body pos="1 0 0">
      <geom type="mesh" mesh="tet" group="3" material="red"/>
      <geom type="sphere" size="0.01" group="4"/>
      <body name="c">
        <geom type="capsule" fromto="0 0 0 0 0.3 0.1" size="0.02"/>
      </body>
    </body>
    <body name="empty" pos="0 1 0"/>
  </worldbody>
</mujoco>
"""


def _models() -> list[mujoco.MjModel]:
    found = [mujoco.MjModel.from_xml_string(XML)]
    found += [mujoco.MjModel.from_xml_path(str(p)) for p in sorted(MODELS_DIR.glob("*/scene.xml"))]
    return found


# -- the implementations replaced (feedsim before the setup-cost work) -------------------------
def _reference_geom_rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    mat = model.geom_matid[g]
    rgba = model.geom_rgba[g].copy()
    if mat >= 0 and np.allclose(rgba, [0.5, 0.5, 0.5, 1.0]):
        rgba = model.mat_rgba[mat].copy()
    return rgba


def _reference_drawable_geoms(model: mujoco.MjModel) -> list[GeomShape]:
    by_body: dict[int, list[int]] = {}
    for g in range(model.ngeom):
        by_body.setdefault(int(model.geom_bodyid[g]), []).append(g)
    shapes = []
    type_names = {int(v): k.removeprefix("mjGEOM_").lower() for k, v in mujoco.mjtGeom.__members__.items()}
    for b, geoms in sorted(by_body.items()):
        visual = [g for g in geoms if model.geom_group[g] <= VISUAL_GROUP_MAX]
        for g in visual or geoms:
            gtype = type_names.get(int(model.geom_type[g]), "unknown")
            if gtype not in ("box", "sphere", "capsule", "cylinder", "ellipsoid", "plane", "mesh"):
                continue
            verts, faces = geom_mesh(model, g) if gtype == "mesh" else (None, None)  # (unchanged by the rework)
            shapes.append(
                GeomShape(
                    body=body_name(model, b),
                    name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}",
                    type=gtype,
                    size=model.geom_size[g].copy(),
                    pos=model.geom_pos[g].copy(),
                    quat_wxyz=model.geom_quat[g].copy(),
                    rgba=GROUND_RGBA.copy() if gtype == "plane" else _reference_geom_rgba(model, g),
                    vertices=verts,
                    faces=faces,
                )
            )
    return shapes


def _reference_add_shape(entity: SceneEntity, s: GeomShape) -> None:
    color, pose, size = foxglove._color(s.rgba), foxglove._pose(s), s.size
    if s.type == "box":
        extent = Vector3(x=2 * size[0], y=2 * size[1], z=2 * size[2])
        entity.cubes.append(CubePrimitive(pose=pose, size=extent, color=color))
    elif s.type in ("sphere", "ellipsoid"):
        r = size if s.type == "ellipsoid" else np.full(3, size[0])
        entity.spheres.append(SpherePrimitive(pose=pose, size=Vector3(x=2 * r[0], y=2 * r[1], z=2 * r[2]), color=color))
    elif s.type in ("cylinder", "capsule"):
        d, length = 2 * size[0], 2 * size[1]
        entity.cylinders.append(
            CylinderPrimitive(pose=pose, size=Vector3(x=d, y=d, z=length), bottom_scale=1, top_scale=1, color=color)
        )
        if s.type == "capsule":
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, s.quat_wxyz)
            axis = rot.reshape(3, 3)[:, 2]
            for sign in (-1.0, 1.0):
                c = s.pos + sign * size[1] * axis
                entity.spheres.append(
                    SpherePrimitive(
                        pose=Pose(position=Vector3(x=c[0], y=c[1], z=c[2]), orientation=Quaternion(w=1.0)),
                        size=Vector3(x=d, y=d, z=d),
                        color=color,
                    )
                )
    elif s.type == "plane":
        hx = size[0] if size[0] > 0 else foxglove.PLANE_HALF_EXTENT_M
        hy = size[1] if size[1] > 0 else foxglove.PLANE_HALF_EXTENT_M
        entity.cubes.append(CubePrimitive(pose=pose, size=Vector3(x=2 * hx, y=2 * hy, z=1e-4), color=color))
    elif s.type == "mesh":
        prim = entity.triangles.add(pose=pose, color=color)
        prim.MergeFromString(foxglove._points_field(s.vertices[s.faces.reshape(-1)]))


def _reference_scene_update(shapes: list[GeomShape], t_ns: int) -> SceneUpdate:
    entities: dict[str, SceneEntity] = {}
    for s in shapes:
        frame = foxglove.WORLD_FRAME if s.body == "world" else s.body
        ent = entities.get(frame)
        if ent is None:
            ent = SceneEntity(timestamp=foxglove.timestamp(t_ns), frame_id=frame, id=frame, frame_locked=True)
            entities[frame] = ent
        _reference_add_shape(ent, s)
    return SceneUpdate(entities=list(entities.values()))


# -- geometry and /scene -----------------------------------------------------------------------
def _assert_same_shapes(got: list[GeomShape], ref: list[GeomShape]) -> None:
    assert [(s.body, s.name, s.type) for s in got] == [(s.body, s.name, s.type) for s in ref]
    for a, b in zip(got, ref, strict=True):
        for field in ("size", "pos", "quat_wxyz", "rgba", "vertices", "faces"):
            u, v = getattr(a, field), getattr(b, field)
            if v is None:
                assert u is None
                continue
            # exact: the same values copied out of the same model arrays
            assert (u.dtype, u.shape, u.tobytes()) == (v.dtype, v.shape, v.tobytes()), (a.name, field)
            assert u.flags.owndata  # a copy, not a view of the model


def test_drawable_geoms_as_before():
    for model in _models():
        _assert_same_shapes(geometry.drawable_geoms(model), _reference_drawable_geoms(model))
    shapes = geometry.drawable_geoms(mujoco.MjModel.from_xml_string(XML))
    assert {s.type for s in shapes} == {"box", "sphere", "capsule", "cylinder", "ellipsoid", "plane", "mesh"}


def test_default_rgba_test_is_numpy_allclose():
    """The material's colour replaces a geom's rgba exactly where np.allclose called it MuJoCo's default."""
    rng = np.random.default_rng(7)
    cases = [[0.5, 0.5, 0.5, 1.0], [0.5, 0.5, 0.5, 1.00001], [0.5, 0.5, 0.5, 1.0000101], [0.5000051, 0.5, 0.5, 1.0],
             [np.nan, 0.5, 0.5, 1.0], [np.inf, 0.5, 0.5, 1.0], [0.5, 0.5, 0.5, -1.0]]  # fmt: skip
    cases += (0.5 + rng.normal(scale=1e-5, size=(200, 4)) * [1, 1, 1, 2] + [0, 0, 0, 0.5]).tolist()
    for rgba in cases:
        for dtype in (np.float32, np.float64):
            a = np.asarray(rgba, dtype)
            assert geometry._is_default_rgba(a.tolist()) == np.allclose(a, [0.5, 0.5, 0.5, 1.0]), rgba


@pytest.mark.parametrize("t_ns", [0, 1, 999_999_999, 1_500_000_001, 3_000_000_000])
def test_scene_update_bytes_as_before(t_ns):
    for model in _models():
        shapes = geometry.drawable_geoms(model)
        ref = _reference_scene_update(shapes, t_ns).SerializeToString()
        assert foxglove.scene_update(model, t_ns, shapes=shapes).SerializeToString() == ref
        assert foxglove.scene_update(model, t_ns).SerializeToString() == ref


def test_prediction_ghosts_as_before():
    """Ghosts (/feedsim/predictions/scene) go through the same _add_shape: every type, moved and translucent."""
    shapes = geometry.drawable_geoms(mujoco.MjModel.from_xml_string(XML))
    q = np.array([0.7, 0.1, -0.7, 0.1]) / np.linalg.norm([0.7, 0.1, -0.7, 0.1])
    for s in shapes:
        for ghost in foxglove.ghost_shapes([s], np.array([0.1, -0.0, 0.3]), q):
            got, ref = SceneEntity(), SceneEntity()
            foxglove._add_shape(got, ghost)
            _reference_add_shape(ref, ghost)
            assert got.SerializeToString() == ref.SerializeToString(), s.type
    pred = {"t_s": 0.5, "name": "a", "kind": "pose", "label": "g", "pos_m": [0.1, 0.0, 0.3],
            "quat_xyzw": [0.1, -0.7, 0.1, 0.7]}  # fmt: skip
    msg = foxglove.prediction_scene_update(pred, shapes)
    ref = SceneEntity()
    for ghost in foxglove.ghost_shapes(shapes, np.array(pred["pos_m"]), np.array([0.7, 0.1, -0.7, 0.1])):
        _reference_add_shape(ref, ghost)
    (ent,) = msg.entities
    assert [len(getattr(ent, f)) for f in ("cubes", "spheres", "cylinders", "triangles")] == [
        len(getattr(ref, f)) for f in ("cubes", "spheres", "cylinders", "triangles")
    ]
    for field in ("cubes", "spheres", "cylinders", "triangles"):
        assert [p.SerializeToString() for p in getattr(ent, field)] == [
            p.SerializeToString() for p in getattr(ref, field)
        ]


# -- outputs.begin ---------------------------------------------------------------------------------
def _reference_begin(path, what):
    outputs.check_writable(path, what=what, probe=False)
    return outputs.PendingFile(Path(path), "wb", what)


def _outcome(fn, path, what):
    """('ok', temporary file's folder and name pattern, mode) or (exception type, message)."""
    try:
        pending = fn(path, what)
    except (InputError, OSError, ValueError) as exc:
        return type(exc).__name__, str(exc)
    tmp = pending.tmp_path
    try:
        assert tmp.exists() and outputs.pending_files().count(tmp) == 1
        name = re.fullmatch(rf"\.{re.escape(Path(path).name)}\.[0-9a-f]{{12}}\.tmp", tmp.name) is not None
        return "ok", tmp.parent.resolve(), name, stat.S_IMODE(tmp.stat().st_mode)
    finally:
        pending.discard()
        assert not tmp.exists()


def test_begin_refuses_and_accepts_as_before(tmp_path, monkeypatch):
    import feedsim.paths as paths

    (tmp_path / "dir").mkdir()
    (tmp_path / "file").write_text("x")
    (tmp_path / "old.mcap").write_bytes(b"old")
    (tmp_path / "broken").symlink_to(tmp_path / "nowhere")
    (tmp_path / "to_dir").symlink_to(tmp_path / "dir")
    os.mkfifo(tmp_path / "fifo")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    monkeypatch.setattr(paths, "RECORDINGS_DIR", tmp_path / "recordings")
    monkeypatch.chdir(tmp_path)
    targets = ["new.mcap", "old.mcap", "dir", "fifo", "missing/x.mcap", "file/x.mcap", "broken/x.mcap",
               "to_dir/x.mcap", "locked/x.mcap", "/proc/x.mcap", ".", "..", "dir/..", "bad\0name.mcap",
               "dir/sub\0/x.mcap", "recordings/new/r.mcap", "./dir/../new.mcap"]  # fmt: skip
    try:
        for rel in targets:
            for path in (rel, tmp_path / rel if not rel.startswith("/") else Path(rel)):
                ref = _outcome(_reference_begin, path, "recording")
                if rel.startswith("recordings/"):  # the reference made feedsim's folder: begin must make it
                    (tmp_path / "recordings/new").rmdir()
                got = _outcome(lambda p, w: outputs.begin(p, "wb", what=w), path, "recording")
                assert got == ref, (path, got, ref)
    finally:
        locked.chmod(0o700)
    assert outputs.pending_files() == []
    assert (tmp_path / "old.mcap").read_bytes() == b"old"
    if os.geteuid() != 0:  # root writes anywhere: the refusal is not tested there
        assert _outcome(lambda p, w: outputs.begin(p, what=w), tmp_path / "locked/x.mcap", "w")[0] == "InputError"


@pytest.mark.parametrize("target", ["x.mcap", "a/x.mcap", "a/b/x y.mcap", "/x.mcap", "//x.mcap", "a/../x.mcap",
                                    "./a/./x.mcap", "a//x.mcap", "a/x.mcap/", "é/ü.mcap"])  # fmt: skip
def test_temporary_file_is_beside_the_target(target, tmp_path, monkeypatch):
    """The temporary file's folder is taken from the target's text: the target's parent, as
    ``target.parent`` names it."""
    seen = []

    def fake_open(path, flags, mode):
        seen.append(path)
        return -1

    monkeypatch.setattr(os, "open", fake_open)
    _, tmp = outputs._create_temp(Path(target))
    assert tmp == Path(seen[0]) and Path(seen[0]).parent == Path(target).parent
    assert re.fullmatch(rf"\.{re.escape(Path(target).name)}\.[0-9a-f]{{12}}\.tmp", tmp.name)


def test_begin_commits_with_the_umask_mode_and_no_temporary_left(tmp_path):
    old = os.umask(0o027)
    try:
        pending = outputs.begin(tmp_path / "r.bin", "wb", what="recording")
        assert pending.file.write(b"x" * 100_000) == 100_000  # more than the buffer
        pending.file.write(b"end")
        assert pending.commit() == tmp_path / "r.bin"
    finally:
        os.umask(old)
    assert (tmp_path / "r.bin").read_bytes() == b"x" * 100_000 + b"end"
    assert stat.S_IMODE((tmp_path / "r.bin").stat().st_mode) == 0o640
    assert list(tmp_path.iterdir()) == [tmp_path / "r.bin"]
