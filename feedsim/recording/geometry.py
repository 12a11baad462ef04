"""Which geoms of a model are drawn, and their shapes, for Foxglove and Rerun alike.

A body is drawn with its visual geoms (groups 0-2); a body that has none is
drawn with its collision geoms instead, so nothing is invisible.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

VISUAL_GROUP_MAX = 2
# Planes (the floor) are drawn in one neutral dark grey: a MuJoCo ground usually gets its look
# from a checker texture that the viewers do not draw, leaving a glaring white (rgba 1 1 1 1) box.
GROUND_RGBA = np.array([0.24, 0.25, 0.27, 1.0])


@dataclass(frozen=True)
class GeomShape:
    """One drawable geom.

    Attributes:
        body: name of the body it is attached to (its frame).
        name: geom name (``geom<i>`` when unnamed).
        type: MuJoCo geom type name: box, sphere, capsule, cylinder, ellipsoid, plane, mesh.
        size: MuJoCo ``geom_size`` (half-sizes / radius, half-length), metres, shape (3,).
        pos: position in the body frame, metres, shape (3,).
        quat_wxyz: orientation in the body frame (MuJoCo order), shape (4,).
        rgba: colour, shape (4,), in [0, 1].
        vertices: mesh vertices in the geom frame, (V, 3), or None.
        faces: mesh triangles, (F, 3) int, or None.
    """

    body: str
    name: str
    type: str
    size: np.ndarray
    pos: np.ndarray
    quat_wxyz: np.ndarray
    rgba: np.ndarray
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None


def body_name(model: mujoco.MjModel, body_id: int) -> str:
    """The body's name, or ``body<i>`` when it has none (``world`` for body 0)."""
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body_id)
    return name or ("world" if body_id == 0 else f"body{body_id}")


def body_names(model: mujoco.MjModel) -> list[str]:
    """Names of bodies 1..nbody-1, in id order: the frames written to ``/tf``."""
    return [body_name(model, i) for i in range(1, model.nbody)]


# The geom types drawn, by MuJoCo type id (mjtGeom), with their names; any other type is skipped.
_DRAWN_TYPES = {int(t): t.name.removeprefix("mjGEOM_").lower() for t in (
    mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE,
    mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_ELLIPSOID, mujoco.mjtGeom.mjGEOM_PLANE,
    mujoco.mjtGeom.mjGEOM_MESH)}  # fmt: skip
_DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)  # MuJoCo's geom rgba when none is given: the material's colour then


def _is_default_rgba(rgba: list[float]) -> bool:
    """``np.allclose(rgba, [0.5, 0.5, 0.5, 1])`` (its tolerances, NaN never close) for 4 floats."""
    return all(abs(x - y) <= 1e-8 + 1e-5 * abs(y) for x, y in zip(rgba, _DEFAULT_RGBA, strict=True))


def geom_mesh(model: mujoco.MjModel, geom_id: int) -> tuple[np.ndarray, np.ndarray]:
    """A mesh geom's vertices (V, 3) float64, in the geom frame, and triangles (F, 3) int64
    (copies of the model's arrays)."""
    m = model.geom_dataid[geom_id]
    va, vn = model.mesh_vertadr[m], model.mesh_vertnum[m]
    fa, fn = model.mesh_faceadr[m], model.mesh_facenum[m]
    return model.mesh_vert[va : va + vn].astype(float), model.mesh_face[fa : fa + fn].astype(np.int64)


def drawable_geoms(model: mujoco.MjModel) -> list[GeomShape]:
    """The geoms to draw, each in its body's frame: by body id, then geom id.

    Each of the model's arrays is read once (an ``MjModel`` attribute is a new NumPy view at every
    access), rows copied out of them."""
    body_of = model.geom_bodyid.tolist()
    visual = (model.geom_group <= VISUAL_GROUP_MAX).tolist()
    drawn = {b for b, v in zip(body_of, visual, strict=True) if v}  # bodies drawn with their visual geoms
    types = model.geom_type.tolist()
    sizes, poses, quats, rgbas = model.geom_size, model.geom_pos, model.geom_quat, model.geom_rgba
    matids, mat_rgba = model.geom_matid.tolist(), model.mat_rgba
    geom_obj = mujoco.mjtObj.mjOBJ_GEOM
    names: dict[int, str] = {}
    shapes = []
    for g in sorted(range(model.ngeom), key=body_of.__getitem__):  # stable: geom ids in order per body
        b = body_of[g]
        gtype = _DRAWN_TYPES.get(types[g])
        if gtype is None or (b in drawn and not visual[g]):
            continue
        verts, faces = geom_mesh(model, g) if gtype == "mesh" else (None, None)
        if gtype == "plane":
            rgba = GROUND_RGBA.copy()
        else:
            rgba = rgbas[g].copy()
            mat = matids[g]
            if mat >= 0 and _is_default_rgba(rgba.tolist()):
                rgba = mat_rgba[mat].copy()
        body = names.get(b)
        if body is None:
            body = names[b] = body_name(model, b)
        shapes.append(
            GeomShape(
                body=body,
                name=mujoco.mj_id2name(model, geom_obj, g) or f"geom{g}",
                type=gtype,
                size=sizes[g].copy(),
                pos=poses[g].copy(),
                quat_wxyz=quats[g].copy(),
                rgba=rgba,
                vertices=verts,
                faces=faces,
            )
        )
    return shapes


def wxyz_to_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    """Reorder quaternions from MuJoCo's (w, x, y, z) to (x, y, z, w); any leading shape."""
    q = np.asarray(q_wxyz)
    return np.concatenate([q[..., 1:4], q[..., :1]], axis=-1)
