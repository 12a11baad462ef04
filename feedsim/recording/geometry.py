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


def _geom_rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    mat = model.geom_matid[g]
    rgba = model.geom_rgba[g].copy()
    if mat >= 0 and np.allclose(rgba, [0.5, 0.5, 0.5, 1.0]):
        rgba = model.mat_rgba[mat].copy()
    return rgba


def drawable_geoms(model: mujoco.MjModel) -> list[GeomShape]:
    """The geoms to draw, each in its body's frame."""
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
            verts = faces = None
            if gtype == "mesh":
                m = model.geom_dataid[g]
                va, vn = model.mesh_vertadr[m], model.mesh_vertnum[m]
                fa, fn = model.mesh_faceadr[m], model.mesh_facenum[m]
                verts = model.mesh_vert[va : va + vn].astype(float)
                faces = model.mesh_face[fa : fa + fn].astype(np.int64)
            shapes.append(
                GeomShape(
                    body=body_name(model, b),
                    name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}",
                    type=gtype,
                    size=model.geom_size[g].copy(),
                    pos=model.geom_pos[g].copy(),
                    quat_wxyz=model.geom_quat[g].copy(),
                    rgba=GROUND_RGBA.copy() if gtype == "plane" else _geom_rgba(model, g),
                    vertices=verts,
                    faces=faces,
                )
            )
    return shapes


def wxyz_to_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    """Reorder quaternions from MuJoCo's (w, x, y, z) to (x, y, z, w); any leading shape."""
    q = np.asarray(q_wxyz)
    return np.concatenate([q[..., 1:4], q[..., :1]], axis=-1)
