"""The UPM scene with parts, built with ``dm_control.mjcf``.

:func:`load_scene` gives ``models/upm/scene.xml``; the ``add_*`` functions put free parts on
the plate's top surface (world z = :data:`feedsim.upm.plate.PLATE_TOP_Z_M` at home);
:func:`apply_regime` writes the contact regime (:data:`feedsim.contact.upm.UPM_FREE_PARTS`)
after the parts are added.  Discs (pennies, poker chips) collide as MuJoCo cylinders and
carry the normal-load scaling numerical device (:mod:`feedsim.contact.normal_load`) unless
told otherwise; generic objects from meshes collide through their convex hull or coacd pieces
(:mod:`feedsim.parts3d`) with the true friction and no scaling (the device refuses parts that
could tip).

Naming: a part ``name`` gives the body ``name``, the free joint ``name_free`` and the geom
``name_collision`` (discs) or ``name_collision<i>`` (meshes) and ``name_visual``; discs also
get ``name_rim`` and the device's ``name_load`` site and actuator.
"""

from __future__ import annotations

import numpy as np
from dm_control import mjcf

from feedsim.contact import upm as upm_contact
from feedsim.contact.normal_load import NormalLoadScaling, apply_normal_load_scaling
from feedsim.contact.regime import Regime
from feedsim.errors import InputError
from feedsim.upm.discs import DISCS, PENNY, DiscSpec
from feedsim.upm.plate import PLATE_TOP_Z_M

# Face contact: a support cylinder of radius a / sqrt(2) puts MuJoCo's 4 rim contact points at
# the face's rms radius (docs/upm.md, "Disc support").
FACE_CONTACT_RADIUS_FRACTION = 2**-0.5
REST_GAP_M = 1e-5  # parts start this far above the plate, so they settle without penetration


def load_scene() -> mjcf.RootElement:
    """``models/upm/scene.xml`` as an editable MJCF tree (no regime applied yet)."""
    from feedsim.sim.scene import load_scene as _load

    return _load("upm")


def apply_regime(root: mjcf.RootElement, regime: Regime = upm_contact.UPM_FREE_PARTS) -> mjcf.RootElement:
    """Write the UPM contact regime into ``root`` (after adding the parts); returns ``root``."""
    return regime.apply(root)


def _check_name(root: mjcf.RootElement, name: str) -> None:
    if root.find("body", name) is not None:
        raise InputError(f"scene already has a body named {name!r}")


def add_disc(
    root: mjcf.RootElement,
    spec: DiscSpec,
    *,
    name: str,
    xy_m: tuple[float, float] | np.ndarray,
    yaw_rad: float = 0.0,
    normal_load: NormalLoadScaling | None = upm_contact.NORMAL_LOAD,
) -> mjcf.Element:
    """Add a disc part lying flat on the plate at world ``xy_m`` (metres).

    The body frame is at the disc's centre of mass; the disc's axis is the body z axis.
    ``normal_load``: the normal-load scaling device (default the UPM regime's
    :data:`feedsim.contact.upm.NORMAL_LOAD`; None for the unscaled model).  Returns the body.
    """
    _check_name(root, name)
    x, y = (float(v) for v in np.asarray(xy_m, float).reshape(2))
    r, h, m = spec.radius_m, spec.thickness_m, spec.mass_kg
    body = root.worldbody.add(
        "body",
        name=name,
        pos=[x, y, PLATE_TOP_Z_M + h / 2 + REST_GAP_M],
        quat=[np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)],
    )
    body.add("freejoint", name=f"{name}_free")
    i_axis = 0.5 * m * r * r
    i_diam = m * (3 * r * r + h * h) / 12.0
    body.add("inertial", pos=[0, 0, 0], mass=m, diaginertia=[i_diam, i_diam, i_axis])
    cls = root.find("default", "part_collision")
    # Face contact: MuJoCo's cylinder-box contact has 4 points on the cylinder's rim, which
    # overweights the rotational slip of a disc under a spinning plate (a flat face's cells sit
    # at r <= a).  A support cylinder of radius a / sqrt(2) puts the 4 points at the face's
    # rms radius: a chip's displacement under a jet then matches the uniform-face Coulomb
    # integration within 3 % (15-19 % low with the rim points; docs/upm.md).
    support = body.add(
        "geom",
        name=f"{name}_collision",
        dclass=cls,
        type="cylinder",
        size=[r * FACE_CONTACT_RADIUS_FRACTION, h / 2],
        rgba=spec.rgba,
        contype=1,
        conaffinity=1,
    )
    # Full-size rim for part-part contacts only (bit 2: no contact with the plate or floor);
    # its normal force is horizontal, so it keeps the class's true friction.
    body.add(
        "geom",
        name=f"{name}_rim",
        dclass=cls,
        type="cylinder",
        size=[r, h / 2],
        rgba=spec.rgba,
        contype=2,
        conaffinity=2,
    )
    if normal_load is not None:
        apply_normal_load_scaling(
            root,
            body,
            normal_load,
            mass_kg=m,
            friction=upm_contact.PART_FRICTION,
            radius_m=r,
            half_height_m=spec.half_height_m,
            support_geoms=[support],
        )
    return body


def add_penny(root: mjcf.RootElement, *, name: str, xy_m) -> mjcf.Element:
    """Add a US penny (19.05 mm x 1.52 mm, 2.5 g) at world ``xy_m``."""
    return add_disc(root, PENNY, name=name, xy_m=xy_m)


def add_chip(root: mjcf.RootElement, *, name: str, xy_m, shade: str) -> mjcf.Element:
    """Add a 39 mm x 3.3 mm plastic poker chip; ``shade`` is ``light`` or ``dark``."""
    if shade not in ("light", "dark"):
        raise InputError(f"chip shade must be 'light' or 'dark', got {shade!r}")
    return add_disc(root, DISCS[f"chip_{shade}"], name=name, xy_m=xy_m)


def add_mesh_object(
    root: mjcf.RootElement,
    spec: str,
    *,
    name: str,
    xy_m,
    density_kg_m3: float | None = None,
) -> mjcf.Element:
    """Add a generic object from a mesh file or a built-in 3-D part name (``feedsim parts``).

    The object rests on its lowest face: its mesh is placed so that its lowest vertex touches
    the plate.  Collision geometry is the convex hull, or coacd pieces for a non-convex part.
    It keeps the true friction and gets no normal-load scaling (it could tip).
    """
    from feedsim.parts3d.library import load_part3d
    from feedsim.sim.scene import add_part

    part = load_part3d(spec, density_kg_m3=density_kg_m3)
    z_min = float(part.mesh.bounds[0, 2])
    x, y = (float(v) for v in np.asarray(xy_m, float).reshape(2))
    return add_part(root, part, name=name, pos=(x, y, PLATE_TOP_Z_M - z_min + REST_GAP_M))
