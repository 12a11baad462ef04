"""Load a device scene and compose parts into it with ``dm_control.mjcf``.

A device's model lives in ``models/<device>/scene.xml`` (which includes
``<device>.xml``).  Parts are added as free bodies whose collision geometry is
the part's convex hull, or its coacd pieces when it is not convex; the visual
geometry is the exact mesh.  Meshes are written inline (``vertex``/``face``) so
the compiled XML is self-contained.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from feedsim.errors import InputError
from feedsim.parts3d.decompose import convex_pieces
from feedsim.parts3d.part import Part3D
from feedsim.paths import MODELS_DIR, scene_path

SHARED_MESH_FACES = 20_000  # above this a convex part's collision and visual geoms share one mesh asset


def available_devices() -> list[str]:
    """Devices that have a ``models/<device>/scene.xml``."""
    return sorted(p.parent.name for p in MODELS_DIR.glob("*/scene.xml"))


def load_scene(device: str) -> mjcf.RootElement:
    """Parse ``models/<device>/scene.xml`` into an editable MJCF tree.

    Raises:
        InputError: no such device model.
    """
    path = scene_path(device)
    if not path.is_file():
        raise InputError(f"no model for device {device!r} (have: {', '.join(available_devices())})")
    return mjcf.from_path(str(path))


def _mesh_attrs(mesh) -> dict:
    return {
        "vertex": np.asarray(mesh.vertices, dtype=float).ravel(),
        "face": np.asarray(mesh.faces, dtype=int).ravel(),
    }


def _class_or_none(root: mjcf.RootElement, name: str):
    return root.find("default", name)


def add_part(
    root: mjcf.RootElement,
    part: Part3D,
    *,
    name: str,
    pos: np.ndarray = (0.0, 0.0, 0.0),
    quat_wxyz: np.ndarray = (1.0, 0.0, 0.0, 0.0),
    rgba: tuple[float, float, float, float] | None = None,
) -> mjcf.Element:
    """Add ``part`` as a free body named ``name`` to the world of ``root``.

    Args:
        root: scene from :func:`load_scene`; its ``part_collision``/``part_visual``
            default classes are used when present.
        part: the rigid part; its exact mass properties become the body's inertial.
        name: body name (unique in the scene); geoms are ``<name>_collision<i>``
            and ``<name>_visual``, the free joint ``<name>_free``.
        pos: initial position of the part frame origin, world frame, metres.
        quat_wxyz: initial orientation (MuJoCo order w, x, y, z).

    Returns:
        The new body element.
    """
    if root.find("body", name) is not None:
        raise InputError(f"scene already has a body named {name!r}")
    collision_class = _class_or_none(root, "part_collision")
    visual_class = _class_or_none(root, "part_visual")
    body = root.worldbody.add("body", name=name, pos=np.asarray(pos, float), quat=np.asarray(quat_wxyz, float))
    body.add("freejoint", name=f"{name}_free")
    # Principal moments and axes, not fullinertia: MuJoCo checks fullinertia's eigenvalues against
    # mjEPS (1e-14), which refuses real sub-millimetre parts (an 0402 chip: 6.5e-15 kg m^2);
    # diaginertia is checked against mjMINVAL (1e-15), the floor feedsim.parts3d documents.
    moments, axes = np.linalg.eigh(part.inertia_com)
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    axes_quat = np.zeros(4)
    mujoco.mju_mat2Quat(axes_quat, np.ascontiguousarray(axes).ravel())
    body.add(
        "inertial",
        pos=np.asarray(part.com, float),
        mass=part.mass_kg,
        quat=axes_quat,
        diaginertia=moments,
    )
    extra = {} if rgba is None else {"rgba": rgba}
    pieces = convex_pieces(part)
    for i, piece in enumerate(pieces):
        mesh = root.asset.add("mesh", name=f"{name}_collision{i}", **_mesh_attrs(piece))
        body.add("geom", name=f"{name}_collision{i}", type="mesh", mesh=mesh, dclass=collision_class, **extra)
    if len(pieces) == 1 and pieces[0] is part.mesh and len(part.mesh.faces) > SHARED_MESH_FACES:
        vis = mesh  # a large convex part: one mesh asset for both geoms (half the XML and compile time)
    else:
        vis = root.asset.add("mesh", name=f"{name}_visual", **_mesh_attrs(part.mesh))
    body.add("geom", name=f"{name}_visual", type="mesh", mesh=vis, dclass=visual_class, **extra)
    return body


@dataclass(frozen=True)
class CompiledScene:
    """A compiled model together with the exact XML and assets it came from.

    Attributes:
        model: the compiled ``mujoco.MjModel``.
        xml: MJCF text that recompiles to ``model`` (with ``assets``).
        assets: file name -> bytes for the meshes/textures the XML references.
    """

    model: mujoco.MjModel
    xml: str
    assets: dict[str, bytes]


def compile_scene(root: mjcf.RootElement) -> CompiledScene:
    """Compile an MJCF tree; raises InputError with MuJoCo's message if it is invalid."""
    xml = root.to_xml_string(precision=17)
    assets = {k: bytes(v) for k, v in root.get_assets().items()}
    try:
        model = mujoco.MjModel.from_xml_string(xml, assets)
    except ValueError as exc:
        raise InputError(f"model {root.model}: {str(exc).splitlines()[0]}") from None
    return CompiledScene(model=model, xml=xml, assets=assets)
