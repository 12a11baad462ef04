"""Parts for the UPM scene, added to an MJCF tree with ``dm_control.mjcf``.

Every part is a free body resting on the plate's top surface (world z = :data:`PLATE_TOP_Z_M`
at home).  Discs (pennies, poker chips) collide as MuJoCo cylinders; generic objects from
meshes collide through their convex hull or their coacd pieces (:mod:`feedsim.parts3d`).
Sources of the dimensions and masses: ``models/upm/README.md``.

Naming: a part ``name`` gives the body ``name``, the free joint ``name_free`` and the geom
``name_collision`` (discs) or ``name_collision<i>`` (meshes) and ``name_visual``.

Normal-load scaling (docs/upm.md, "Cross-talk"): every part carries a constant downward force
of ``(NORMAL_LOAD_FACTOR - 1) m g`` (a biased force actuator ``name_load`` on the site
``name_load`` at its centre of mass, along the part's -z) and its collision geoms have friction
``MU_PART / NORMAL_LOAD_FACTOR``.  The Coulomb friction force ``mu' N = MU_PART m g`` and all
horizontal dynamics are those of the real part; what changes is MuJoCo's convex-cone
side effect: a sliding soft contact pushes the surfaces apart with an acceleration of about
``mu' b |v|`` (``b`` the friction rows' damping), which under the part's own weight makes a
free part at ~0.3 m/s slip bounce and random-walk, ~4x the Coulomb cross-talk.  Scaled,
that lift is ``mu b |v| / (NORMAL_LOAD_FACTOR^2 g)`` of the load (0.2 at 0.6 m/s), and free
discs reproduce a flat-face Coulomb integration within ~0.05 mm per jet pulse.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dm_control import mjcf

from feedsim.errors import InputError

PLATE_TOP_Z_M = 0.25  # world height of the plate's top surface at home (models/upm/upm.xml)
PLATE_HALF_SIZE_M = 0.203  # half of the 16" (0.406 m) plate side
G_M_S2 = 9.81  # gravity of models/upm/scene.xml (MuJoCo default), m/s^2
MU_PART = 0.3  # part-plate Coulomb coefficient (assumed, models/upm/README.md)
# Load factor lambda: lift/load = mu b |v| / (lambda^2 g) <= 0.25 for slips up to 0.8 m/s at
# b = 4e3 /s (solref 5e-4 s); measured: lambda = 10, 20, 40 give the same displacements.
NORMAL_LOAD_FACTOR = 20.0
FACE_CONTACT_RADIUS_FRACTION = 2**-0.5  # support contacts at the rms radius of a flat face


def add_normal_load(
    root: mjcf.RootElement, body: mjcf.Element, mass_kg: float, *, load_factor: float = NORMAL_LOAD_FACTOR
) -> mjcf.Element | None:
    """Add the constant ``(load_factor - 1) m g`` downward force to a part body.

    A general actuator with zero gain and an affine bias (its force does not depend on its
    control) on a site at the body frame, pushing along the body's -z axis (world -z while the
    part lies flat).  It runs inside MuJoCo like gravity; its control column is ignored.
    Also sets every collision geom of ``body`` to friction ``MU_PART / load_factor`` (torsion
    and rolling scaled alike).  ``load_factor = 1`` is the unscaled model (no actuator; returns
    None), kept for the cross-talk study.  Returns the actuator.
    """
    if not (load_factor >= 1.0):
        raise InputError(f"load_factor must be >= 1, got {load_factor!r}")
    name = body.name
    for geom in body.find_all("geom"):
        if geom.name and "_collision" in geom.name:
            geom.friction = [MU_PART / load_factor, 0.005 / load_factor, 1e-4]
    if load_factor == 1.0:
        return None
    body.add("site", name=f"{name}_load", pos=[0.0, 0.0, 0.0], size=[0.001], group=5)
    extra = (load_factor - 1.0) * mass_kg * G_M_S2
    return root.actuator.add(
        "general",
        name=f"{name}_load",
        site=f"{name}_load",
        gear=[0, 0, 1, 0, 0, 0],
        gaintype="fixed",
        gainprm=[0.0],
        biastype="affine",
        biasprm=[-extra, 0.0, 0.0],
        ctrllimited="false",
    )


@dataclass(frozen=True)
class DiscSpec:
    """A flat disc part.

    Attributes:
        kind: ``penny``, ``chip_light`` or ``chip_dark``.
        radius_m: disc radius, metres.
        thickness_m: disc thickness, metres.
        mass_kg: mass, kg.
        rgba: display colour.
    """

    kind: str
    radius_m: float
    thickness_m: float
    mass_kg: float
    rgba: tuple[float, float, float, float]


# US cent since 1982: 19.05 mm x 1.52 mm, 2.5 g (US Mint specification).
PENNY = DiscSpec("penny", 0.01905 / 2, 0.00152, 0.0025, (0.72, 0.45, 0.20, 1.0))
# Plastic poker chip, 39 mm x 3.3 mm (the paper's chips); 4.1 g = solid polystyrene (1050 kg/m^3).
_CHIP_MASS_KG = 1050.0 * np.pi * (0.039 / 2) ** 2 * 0.0033
CHIP_LIGHT = DiscSpec("chip_light", 0.039 / 2, 0.0033, float(_CHIP_MASS_KG), (0.90, 0.30, 0.25, 1.0))
CHIP_DARK = DiscSpec("chip_dark", 0.039 / 2, 0.0033, float(_CHIP_MASS_KG), (0.15, 0.20, 0.60, 1.0))
DISCS = {s.kind: s for s in (PENNY, CHIP_LIGHT, CHIP_DARK)}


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
    load_factor: float = NORMAL_LOAD_FACTOR,
) -> mjcf.Element:
    """Add a disc part lying flat on the plate at world ``xy_m`` (metres).

    The body frame is at the disc's centre of mass; the disc's axis is the body z axis.
    ``load_factor``: normal-load scaling (:func:`add_normal_load`).  Returns the body element.
    """
    _check_name(root, name)
    x, y = (float(v) for v in np.asarray(xy_m, float).reshape(2))
    r, h, m = spec.radius_m, spec.thickness_m, spec.mass_kg
    # Rest the disc 1e-5 m above the plate so it settles without an initial penetration.
    body = root.worldbody.add(
        "body",
        name=name,
        pos=[x, y, PLATE_TOP_Z_M + h / 2 + 1e-5],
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
    body.add(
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
    # its normal force is horizontal, so it keeps the real friction coefficient.
    body.add(
        "geom",
        name=f"{name}_rim",
        dclass=cls,
        type="cylinder",
        size=[r, h / 2],
        rgba=spec.rgba,
        contype=2,
        conaffinity=2,
        friction=[MU_PART, 0.005, 1e-4],
    )
    add_normal_load(root, body, m, load_factor=load_factor)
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
    """
    from feedsim.parts3d.library import load_part3d
    from feedsim.sim.scene import add_part

    part = load_part3d(spec, density_kg_m3=density_kg_m3)
    z_min = float(part.mesh.bounds[0, 2])
    x, y = (float(v) for v in np.asarray(xy_m, float).reshape(2))
    body = add_part(root, part, name=name, pos=(x, y, PLATE_TOP_Z_M - z_min + 1e-5))
    add_normal_load(root, body, part.mass_kg)
    return body
