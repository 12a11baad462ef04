"""Normal-load scaling: a named, opt-in numerical device for free flat parts sliding on a plate.

Why (measured in docs/upm.md, "Cross-talk"): in a *sliding* soft contact MuJoCo's convex
friction cone pushes the surfaces apart with an acceleration of about ``mu b |v|`` (``b`` the
friction rows' damping, ``v`` the slip).  Under a part's own weight that lift makes a free coin
at ~0.3 m/s slip hop and random-walk.  The device presses the part onto the plate with a
constant extra force ``(factor - 1) m |g|`` along world -z and divides the friction of its
plate-contact geoms by ``factor``: the Coulomb force ``(mu / factor)(factor m g) = mu m g`` and
the horizontal dynamics are the real part's, while the lift relative to the load drops by
``factor^2``.

Where it is valid, and therefore the only place :func:`apply_normal_load_scaling` accepts it:
a flat part lying on a horizontal plate that cannot tip.  The extra load multiplies the
restoring moment of the weight about the part's edge by ``factor`` while the inertial moment
of its friction-driven acceleration (``m a h / 2`` with ``|a| <= mu g``) is unchanged, so on a
part that *could* tip the device would hide it.  A part cannot tip when ``mu h / 2 < r``; the
check demands ``mu * half_height / radius <= MAX_TIP_RATIO`` and a part lying flat.  Mesh
parts, tilted parts and tall parts are refused.  The model file keeps the true friction; the
device rescales the geoms of the bodies it is applied to, and the regime records its use.

Implementation: one world site :data:`WORLD_SITE`; each part gets a site at its centre of
mass and a ``general`` actuator on it with ``refsite`` = the world site (so the force is along
world -z even if the part turns), zero gain and a constant bias: it runs inside MuJoCo like
gravity and ignores its control.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from feedsim.errors import InputError

NAME = "normal_load_scaling"
WORLD_SITE = "normal_load_world"
# A flat part slides rather than tips while mu h/2 < r (friction moment below the weight's);
# 0.25 keeps a 4x margin for impacts between parts (pennies: 0.024, poker chips: 0.025).
MAX_TIP_RATIO = 0.25
_MAX_TILT_RAD = 1e-6  # "lying flat": the part's axis within this of world z


def gravity_m_s2(root: Any) -> float:
    """``|g|`` of an MJCF root: its ``<option gravity>``, else MuJoCo's default ``opt.gravity``."""
    g = root.option.gravity
    if g is None:
        g = mujoco.MjModel.from_xml_string("<mujoco/>").opt.gravity
    return float(np.linalg.norm(np.asarray(g, float)))


@dataclass(frozen=True)
class NormalLoadScaling:
    """The device's value: the load factor ``lambda`` (normal load = ``lambda m g``).

    Attributes:
        factor: ``lambda >= 1``; 1 is the unscaled model (nothing added).
    """

    factor: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.factor) and self.factor >= 1.0):
            raise InputError(f"normal-load factor must be a finite number >= 1, got {self.factor!r}")

    def as_metadata(self) -> dict[str, Any]:
        return {"name": NAME, "factor": float(self.factor)}


def check_flat_part(*, mu: float, radius_m: float, half_height_m: float, quat_wxyz: Any) -> None:
    """Refuse (InputError) a part that is not a low flat part lying flat (module docstring)."""
    q = np.asarray(quat_wxyz, float)
    q = q / np.linalg.norm(q)
    # angle of the body z axis from world z: cos = 1 - 2 (x^2 + y^2)
    tilt = float(np.arccos(np.clip(1.0 - 2.0 * (q[1] ** 2 + q[2] ** 2), -1.0, 1.0)))
    if tilt > _MAX_TILT_RAD:
        raise InputError(f"{NAME}: the part must lie flat (axis tilted {tilt:.3g} rad from world z)")
    ratio = mu * half_height_m / radius_m
    if ratio > MAX_TIP_RATIO:
        raise InputError(
            f"{NAME}: mu * half-height / radius = {ratio:.3g} > {MAX_TIP_RATIO}: the part could tip; not applicable"
        )


def apply_normal_load_scaling(
    root: Any,
    body: Any,
    device: NormalLoadScaling,
    *,
    mass_kg: float,
    friction: tuple[float, float, float],
    radius_m: float,
    half_height_m: float,
    support_geoms: list[Any],
) -> Any | None:
    """Apply the device to one flat part ``body`` of ``root`` (``dm_control.mjcf``).

    Args:
        mass_kg: the part's mass.
        friction: the true (sliding, torsional, rolling) coefficients of its plate contact
            (the model's values).
        radius_m, half_height_m: its flat shape (checked by :func:`check_flat_part`).
        support_geoms: the geoms that touch the plate; their friction becomes
            ``(mu / factor, torsional / factor, rolling)`` (torsion scales with the load too).

    Returns:
        The load actuator, or None for ``factor == 1``.
    """
    mu, torsional, rolling = (float(f) for f in friction)
    quat = body.quat if body.quat is not None else (1.0, 0.0, 0.0, 0.0)
    check_flat_part(mu=mu, radius_m=radius_m, half_height_m=half_height_m, quat_wxyz=quat)
    lam = float(device.factor)
    for geom in support_geoms:
        geom.friction = [mu / lam, torsional / lam, rolling]
    if lam == 1.0:
        return None
    if root.find("site", WORLD_SITE) is None:
        root.worldbody.add("site", name=WORLD_SITE, pos=[0.0, 0.0, 0.0], size=[0.001], group=5)
    name = body.name
    body.add("site", name=f"{name}_load", pos=[0.0, 0.0, 0.0], size=[0.001], group=5)
    extra_n = (lam - 1.0) * mass_kg * gravity_m_s2(root)
    return root.actuator.add(
        "general",
        name=f"{name}_load",
        site=f"{name}_load",
        refsite=WORLD_SITE,
        gear=[0, 0, 1, 0, 0, 0],
        gaintype="fixed",
        gainprm=[0.0],
        biastype="affine",
        biasprm=[-extra_n, 0.0, 0.0],
        ctrllimited="false",
    )
