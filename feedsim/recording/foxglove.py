"""Build Foxglove protobuf messages (``/tf`` and ``/scene``) from MuJoCo state."""

from __future__ import annotations

import dataclasses
from typing import Any

import mujoco
import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp

from feedsim.recording.geometry import GeomShape, drawable_geoms
from feedsim.recording.topics import WORLD_FRAME

PLANE_HALF_EXTENT_M = 2.0  # an infinite MuJoCo plane (size 0) is drawn as a 4 m square


def sim_time_ns(t_s: float) -> int:
    """Simulated time in integer nanoseconds (the MCAP log time)."""
    return int(round(t_s * 1e9))


def timestamp(t_ns: int) -> Timestamp:
    """A protobuf Timestamp for ``t_ns`` nanoseconds of simulated time."""
    return Timestamp(seconds=t_ns // 1_000_000_000, nanos=t_ns % 1_000_000_000)


def event_log(t_ns: int, event: dict) -> Log:
    """A ``/feedsim/events`` record as a ``foxglove.Log`` line (the summary spelled out; WARNING
    when a check failed or the part did not settle / fell off)."""
    from feedsim.playback.summary import event_line  # pure formatting, shared with the Rerun log

    kind = event.get("kind")
    bad = kind in ("not_settled", "fell_off") or (
        kind == "summary" and not all(c.get("passed") for c in (event.get("data") or {}).get("checks", []))
    )
    return Log(
        timestamp=timestamp(t_ns), level=Log.WARNING if bad else Log.INFO, message=event_line(event), name="feedsim"
    )


def tf_template(names: list[str]) -> FrameTransforms:
    """A ``foxglove.FrameTransforms`` with one ``world -> name`` transform per body.

    The writer fills in the timestamp, translation (m) and rotation of each
    transform in place for every frame (rebuilding nested messages per frame
    costs more than the physics of a small model).
    """
    msg = FrameTransforms()
    for name in names:
        msg.transforms.append(
            FrameTransform(
                timestamp=Timestamp(),
                parent_frame_id=WORLD_FRAME,
                child_frame_id=name,
                translation=Vector3(),
                rotation=Quaternion(w=1.0),
            )
        )
    return msg


def _pose(shape: GeomShape) -> Pose:
    p, q = shape.pos, shape.quat_wxyz
    return Pose(
        position=Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
        orientation=Quaternion(x=float(q[1]), y=float(q[2]), z=float(q[3]), w=float(q[0])),
    )


def _color(rgba: np.ndarray) -> Color:
    return Color(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]), a=float(rgba[3]))


def _fill(prim: Any, s: GeomShape) -> None:
    """Set a primitive's ``pose`` (the shape's, in its entity's frame) and ``color`` in place:
    the fields :func:`_pose` and :func:`_color` give, without building and copying them."""
    (px, py, pz), (qw, qx, qy, qz), (r, g, b, a) = s.pos.tolist(), s.quat_wxyz.tolist(), s.rgba.tolist()
    pose = prim.pose
    position, orientation, color = pose.position, pose.orientation, prim.color
    position.x, position.y, position.z = px, py, pz
    orientation.x, orientation.y, orientation.z, orientation.w = qx, qy, qz, qw
    color.r, color.g, color.b, color.a = r, g, b, a


def _set_vec(v: Any, x: float, y: float, z: float) -> None:
    v.x, v.y, v.z = x, y, z


def _add_shape(entity: SceneEntity, s: GeomShape) -> None:
    """Append the primitives drawing ``s`` to ``entity``, each filled in place (a message built
    and passed to its parent is copied at every level)."""
    sx, sy, sz = s.size.tolist()
    if s.type == "box":
        prim = entity.cubes.add()
        _fill(prim, s)
        _set_vec(prim.size, 2 * sx, 2 * sy, 2 * sz)
    elif s.type in ("sphere", "ellipsoid"):
        prim = entity.spheres.add()
        _fill(prim, s)
        if s.type == "ellipsoid":
            _set_vec(prim.size, 2 * sx, 2 * sy, 2 * sz)
        else:
            _set_vec(prim.size, 2 * sx, 2 * sx, 2 * sx)
    elif s.type in ("cylinder", "capsule"):
        d, length = 2 * sx, 2 * sy
        prim = entity.cylinders.add(bottom_scale=1, top_scale=1)
        _fill(prim, s)
        _set_vec(prim.size, d, d, length)
        if s.type == "capsule":
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, s.quat_wxyz)
            axis = rot.reshape(3, 3)[:, 2]
            for sign in (-1.0, 1.0):
                c = (s.pos + sign * sy * axis).tolist()
                cap = entity.spheres.add()
                pose = cap.pose
                _set_vec(pose.position, *c)
                pose.orientation.w = 1.0
                _set_vec(cap.size, d, d, d)
                cap.color.CopyFrom(prim.color)
    elif s.type == "plane":
        hx = sx if sx > 0 else PLANE_HALF_EXTENT_M
        hy = sy if sy > 0 else PLANE_HALF_EXTENT_M
        prim = entity.cubes.add()
        _fill(prim, s)
        _set_vec(prim.size, 2 * hx, 2 * hy, 1e-4)
    elif s.type == "mesh":
        prim = entity.triangles.add()
        _fill(prim, s)
        prim.MergeFromString(_points_field(s.vertices[s.faces.reshape(-1)]))


# TriangleListPrimitive.points (field 2) holding one Point3 {x (1), y (2), z (3): double} per
# vertex: tag, length (27), then each coordinate's tag and 8 bytes, little-endian
_POINT = np.dtype([("tag", "u1"), ("len", "u1"), ("tx", "u1"), ("x", "<f8"), ("ty", "u1"), ("y", "<f8"),
                   ("tz", "u1"), ("z", "<f8")])  # fmt: skip
_POINT_TAGS = {"tag": 0x12, "len": 27, "tx": 0x09, "ty": 0x11, "tz": 0x19}


def _points_field(points: np.ndarray) -> bytes:
    """The ``points`` of a ``TriangleListPrimitive`` as wire bytes, for ``MergeFromString``: (P, 3)
    positions, m.  Parsed into the message, they are what ``points=[Point3(...)...]`` gives (a
    coordinate written as 0.0 is not kept, as in a Point3 built with it; -0.0 is): upb parses
    the block in C instead of P Point3 objects made in Python (a 10k-triangle mesh: 30k)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    rec = np.empty(len(pts), _POINT)
    for name, value in _POINT_TAGS.items():
        rec[name] = value
    rec["x"], rec["y"], rec["z"] = pts[:, 0], pts[:, 1], pts[:, 2]
    return rec.tobytes()


def scene_update(model: mujoco.MjModel, t_ns: int = 0, shapes: list[GeomShape] | None = None) -> SceneUpdate:
    """The model's drawable geometry: one entity per body, frame-locked to it (``shapes``: the
    model's :func:`~feedsim.recording.geometry.drawable_geoms` when the caller has them).
    Entities in the order of their bodies' first shape; built in place."""
    msg = SceneUpdate()
    entities: dict[str, SceneEntity] = {}
    sec, nsec = divmod(t_ns, 1_000_000_000)
    for s in drawable_geoms(model) if shapes is None else shapes:
        frame = WORLD_FRAME if s.body == "world" else s.body
        ent = entities.get(frame)
        if ent is None:
            ent = entities[frame] = msg.entities.add(frame_id=frame, id=frame, frame_locked=True)
            stamp = ent.timestamp
            stamp.seconds, stamp.nanos = sec, nsec
        _add_shape(ent, s)
    return msg


# -- predictions drawn as ghosts (/feedsim/predictions/scene) -----------------------------
GHOST_ALPHA = 0.35
TRAJECTORY_RGBA = np.array([0.2, 0.8, 1.0, 0.9])
FATE_RGBA = np.array([1.0, 0.85, 0.2, 1.0])
MARKER_RADIUS_M = 0.004  # a ghost of a body without geometry, and a fate's position


def prediction_entity_id(name: str, kind: str, label: str) -> str:
    """``predicted/<name>/<label or kind>``: the same path as ``world/predicted/...`` in Rerun."""
    return f"predicted/{name}/{label or kind}"


def _quat_mul_wxyz(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, np.asarray(a, float), np.asarray(b, float))
    return out


def ghost_shapes(shapes: list[GeomShape], pos_m: np.ndarray, quat_wxyz: np.ndarray) -> list[GeomShape]:
    """``shapes`` (geoms in their body frame) moved to the body pose ``pos_m``/``quat_wxyz`` (world),
    translucent (alpha :data:`GHOST_ALPHA`)."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat_wxyz, float))
    rot = rot.reshape(3, 3)
    out = []
    for s in shapes:
        rgba = s.rgba.copy()
        rgba[3] = GHOST_ALPHA
        out.append(
            dataclasses.replace(s, pos=rot @ s.pos + pos_m, quat_wxyz=_quat_mul_wxyz(quat_wxyz, s.quat_wxyz), rgba=rgba)
        )
    return out


def _point(p) -> Point3:
    return Point3(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _vec(p) -> Vector3:
    return Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def prediction_scene_update(pred: dict, body_shapes: list[GeomShape]) -> SceneUpdate:
    """One prediction record (``topics.PREDICTION_SCHEMA``) as a Foxglove ``SceneUpdate``.

    A pose becomes the body's geometry, translucent, at the predicted pose (world frame);
    a trajectory a line strip; a fate a text label (and a marker at ``pos_m`` if given).
    ``body_shapes``: the drawable geoms of body ``pred["name"]`` in its frame (may be empty).
    """
    t_ns = sim_time_ns(pred["t_s"])
    ent = SceneEntity(
        timestamp=timestamp(t_ns),
        frame_id=WORLD_FRAME,
        id=prediction_entity_id(pred["name"], pred["kind"], pred["label"]),
        frame_locked=False,
    )
    ident = Pose(orientation=Quaternion(w=1.0))
    if pred["kind"] == "pose":
        x, y, z, w = pred["quat_xyzw"]
        pos = np.asarray(pred["pos_m"], float)
        if body_shapes:
            for s in ghost_shapes(body_shapes, pos, np.array([w, x, y, z])):
                _add_shape(ent, s)
        else:
            d = 2 * MARKER_RADIUS_M
            rgba = FATE_RGBA.copy()
            rgba[3] = GHOST_ALPHA
            ent.spheres.append(
                SpherePrimitive(
                    pose=Pose(position=_vec(pos), orientation=Quaternion(w=1.0)),
                    size=Vector3(x=d, y=d, z=d),
                    color=_color(rgba),
                )
            )
    elif pred["kind"] == "trajectory":
        ent.lines.append(
            LinePrimitive(
                type=LinePrimitive.LINE_STRIP,
                pose=ident,
                thickness=2.0,
                scale_invariant=True,
                points=[_point(p) for p in pred["points_m"]],
                color=_color(TRAJECTORY_RGBA),
            )
        )
    elif pred["kind"] == "fate":
        where = pred.get("pos_m")
        at = _vec(where) if where is not None else Vector3()
        ent.texts.append(
            TextPrimitive(
                pose=Pose(position=at, orientation=Quaternion(w=1.0)),
                billboard=True,
                font_size=14.0,
                scale_invariant=True,
                color=_color(FATE_RGBA),
                text=f"{pred['name']}: {pred['fate']}",
            )
        )
        if where is not None:
            d = 2 * MARKER_RADIUS_M
            ent.spheres.append(
                SpherePrimitive(
                    pose=Pose(position=at, orientation=Quaternion(w=1.0)),
                    size=Vector3(x=d, y=d, z=d),
                    color=_color(FATE_RGBA),
                )
            )
    return SceneUpdate(entities=[ent])
