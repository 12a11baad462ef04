"""The UPM force gauge's scene: a servoed plate and held (or free) disc parts, as an MJCF tree.

* ``rotor``: a body on a hinge about the world z axis through the jet centre ``C`` (the world
  origin); ``plate``: its child on two slide joints (x, y of the rotor frame) carrying a
  0.406 m square, 10 mm thick box whose top face is the plane z = 0.  The plate is driven
  kinematically by feed-forward + stiff PD actuators (:mod:`feedsim.upm.gauge_drive`).
  Hinge-at-C then slides makes the *spatial* velocity field exactly
  ``v(x) = R(theta) u_dot + omega (x - C)^perp`` at every world point ``x``.
* one part per measurement point: a penny or a poker chip (:mod:`feedsim.upm.discs`) lying
  flat, rotation locked, free to move vertically, pressed onto the plate with a constant
  vertical force so that its normal load is ``normal_load_g`` times its weight (keeps MuJoCo's
  sliding contact from lifting the part, see :mod:`feedsim.contact.upm`; Coulomb force is per
  unit load, so results in ``mu N`` are unchanged), and held horizontally by a stiff,
  critically damped spring to the world on a 1 kg carriage (``hold="spring"``, default; the
  carriage's inertia saturates the friction constraint), not at all (``"rigid"``) or free
  (``"free"``).  It touches the plate with its flat face (``contact="disc"``) or through a
  0.5 mm spherical foot under its centre (``"point"``, the paper's point part, for the jet
  map).  Parts collide with the plate only, through explicit contact pairs.

Contact and solver settings: the regime :data:`feedsim.contact.upm.UPM_HELD`.  Gravity is
MuJoCo's default (read back from ``model.opt.gravity`` wherever it is needed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from dm_control import mjcf

from feedsim.contact import upm as contact
from feedsim.upm.discs import CHIP_LIGHT, PENNY
from feedsim.upm.jets import DEFAULT_FREQ_HZ
from feedsim.upm.plate import PLATE_HALF_SIZE_M

PLATE_HALF_THICKNESS_M = 0.005
_FOOT_RADIUS_M = 0.0005  # "point" contact: a 0.5 mm sphere under the part's centre
PART_GAP_FACTOR = 1.05  # held parts at least 1.05 diameters apart never touch
PLATE_MASS_KG = 0.8  # honeycomb tile; only enters the drive gains (the plate is servoed)
# Gauge parts by name: the UPM's own disc specs (a light chip; colour does not enter).
PARTS = {"penny": PENNY, "chip": CHIP_LIGHT}


@dataclass(frozen=True)
class GaugeConfig:
    """Everything that defines one gauge measurement.  SI units.

    ``amplitude_m_s`` scales the normalised velocity (the ``cos(n1 t)`` term of the
    two-sinusoid motion, or ``|d|`` of eq. 4).  ``freq_hz`` is the fundamental: normalised
    time ``tau = 2 pi freq_hz t``.  ``contact_overrides`` replaces entries of
    :data:`feedsim.contact.upm.UPM_SOLVER`'s option attributes / the contact-pair settings, for sweeps.
    """

    part: str = "penny"
    mu: float = 0.3  # coin on a smooth plate; with the 150 m g load Pi_lift ~ 1 (docs/upm-theory.md)
    hold: str = "spring"
    spring_hz: float = 1000.0  # horizontal hold (spring only): stick displacement mu N / k << plate motion
    contact: str = "disc"  # "disc": the part's flat face; "point": a 0.5 mm spherical foot at its centre
    normal_load_g: float = 150.0  # normal load (weight + press), units of m g; see docs/upm-theory.md
    carriage_mass_kg: float = 1.0  # horizontal inertia of the spring hold (armature): saturates friction
    plate_armature: float = 50.0  # plate-joint inertia (kg; kg m^2 hinge): parts barely disturb the servo
    amplitude_m_s: float = 0.2
    freq_hz: float = DEFAULT_FREQ_HZ
    settle_s: float = 0.06  # discarded start: the part's hold and contact settle
    n_cycles: int = 10  # whole periods averaged
    contact_overrides: dict = field(default_factory=dict)


def spring_constants(config: GaugeConfig, mass_kg: float) -> tuple[float, float]:
    """Stiffness (N/m) and critical damping (N s/m) of the horizontal hold of a part of ``mass_kg``.

    The held mass is the part plus the carriage; the spring's natural frequency is
    ``config.spring_hz``.
    """
    m_h = mass_kg + config.carriage_mass_kg
    k = m_h * (2 * math.pi * config.spring_hz) ** 2
    return k, 2.0 * math.sqrt(k * m_h)


def contact_values(overrides: dict) -> dict:
    vals = {
        "solref": contact.SOLREF,
        "solimp": contact.SOLIMP,
        "solreffriction": contact.SOLREFFRICTION,
    }
    vals.update({k: v for k, v in overrides.items() if k in vals})
    return vals


def build_gauge_mjcf(points_xy: np.ndarray, config: GaugeConfig) -> mjcf.RootElement:
    """The gauge scene as an MJCF tree: one part per row of ``points_xy`` ``(P, 2)`` (m, world)."""
    if config.part not in PARTS:
        raise ValueError(f"unknown gauge part {config.part!r}; known: {sorted(PARTS)}")
    if not (config.mu > 0 and config.normal_load_g >= 1.0 and config.n_cycles >= 1 and config.spring_hz > 0):
        raise ValueError("gauge needs mu > 0, normal_load_g >= 1, n_cycles >= 1 and spring_hz > 0")
    if config.contact not in ("disc", "point"):
        raise ValueError(f"contact must be 'disc' or 'point', got {config.contact!r}")
    if config.hold not in ("spring", "rigid", "free"):
        raise ValueError(f"hold must be 'spring', 'rigid' or 'free', got {config.hold!r}")
    spec = PARTS[config.part]
    pts = np.atleast_2d(np.asarray(points_xy, dtype=float))
    root = mjcf.RootElement(model="upm_force_gauge")
    contact.UPM_HELD.apply(root)
    opt_over = {k: v for k, v in config.contact_overrides.items() if k in contact.UPM_SOLVER.option_attributes()}
    for key, value in opt_over.items():
        setattr(root.option, key, value)
    root.compiler.angle = "radian"

    rotor = root.worldbody.add("body", name="rotor")
    rotor.add("joint", name="plate_rz", type="hinge", axis=[0, 0, 1], armature=config.plate_armature)
    rotor.add("inertial", pos=[0, 0, 0], mass=1e-3, diaginertia=[1e-6, 1e-6, 1e-6])
    plate = rotor.add("body", name="plate")
    plate.add("joint", name="plate_x", type="slide", axis=[1, 0, 0], armature=config.plate_armature)
    plate.add("joint", name="plate_y", type="slide", axis=[0, 1, 0], armature=config.plate_armature)
    plate.add(
        "geom",
        name="plate",
        type="box",
        size=[PLATE_HALF_SIZE_M, PLATE_HALF_SIZE_M, PLATE_HALF_THICKNESS_M],
        pos=[0, 0, -PLATE_HALF_THICKNESS_M],
        mass=PLATE_MASS_KG,
        friction=[config.mu, 0.005, 0.0001],
        contype=1,
        conaffinity=0,
    )
    k_spring, c_spring = spring_constants(config, spec.mass_kg)
    cv = contact_values(config.contact_overrides)
    for i, (x, y) in enumerate(pts):
        body = root.worldbody.add("body", name=f"part{i}", pos=[x, y, spec.half_height_m])
        body.add("joint", name=f"part{i}_z", type="slide", axis=[0, 0, 1])
        if config.hold in ("spring", "free"):
            held = config.hold == "spring"
            for ax, vec in (("x", [1, 0, 0]), ("y", [0, 1, 0])):
                body.add(
                    "joint",
                    name=f"part{i}_{ax}",
                    type="slide",
                    axis=vec,
                    stiffness=k_spring if held else 0.0,
                    damping=c_spring if held else 0.0,
                    armature=config.carriage_mass_kg if held else 0.0,
                )
        if config.contact == "disc":
            body.add(
                "geom",
                name=f"part{i}",
                type="cylinder",
                size=[spec.radius_m, spec.half_height_m],
                mass=spec.mass_kg,
                friction=[config.mu, 0.005, 0.0001],
                contype=0,
                conaffinity=1,
            )
        else:  # the disc for inertia only, touching the plate through a point-like foot
            body.add(
                "geom",
                name=f"part{i}_body",
                type="cylinder",
                size=[spec.radius_m, spec.half_height_m],
                pos=[0, 0, _FOOT_RADIUS_M],
                mass=spec.mass_kg,
                contype=0,
                conaffinity=0,
            )
            body.add(
                "geom",
                name=f"part{i}",
                type="sphere",
                size=[_FOOT_RADIUS_M],
                pos=[0, 0, _FOOT_RADIUS_M - spec.half_height_m],
                mass=0.0,
                friction=[config.mu, 0.005, 0.0001],
                contype=0,
                conaffinity=1,
            )
        pair = root.contact.add(
            "pair",
            geom1=f"part{i}",
            geom2="plate",
            condim=contact.CONDIM,
            friction=[config.mu, config.mu, 0.005, 0.0001, 0.0001],
            solref=list(cv["solref"]),
            solimp=list(cv["solimp"]),
        )
        if cv["solreffriction"] is not None:
            pair.solreffriction = list(cv["solreffriction"])
        root.sensor.add(
            "contact", name=f"part{i}_contact", geom1=f"part{i}", geom2="plate", data="found force", reduce="netforce"
        )
        if config.hold in ("spring", "free"):
            for ax in ("x", "y"):
                root.sensor.add("jointpos", name=f"part{i}_{ax}_pos", joint=f"part{i}_{ax}")
                root.sensor.add("jointvel", name=f"part{i}_{ax}_vel", joint=f"part{i}_{ax}")
    for i in range(len(pts)):  # constant downward press (extra normal load) on each part
        root.actuator.add("motor", name=f"press{i}", joint=f"part{i}_z", gear=[1.0])
    for jname in ("plate_rz", "plate_x", "plate_y"):
        root.actuator.add(
            "general", name=f"drive_{jname}", joint=jname, gainprm=[1.0], biastype="affine", biasprm=[0.0, 0.0, 0.0]
        )
        root.sensor.add("jointvel", name=f"{jname}_vel", joint=jname)
    return root
