"""Contact and solver settings that make MuJoCo's friction match Coulomb's mean force on the UPM.

The feeding force of a vibrating plate is the time average of ``mu N sgn(v_rel)`` (eq. 7 of
Reznik & Canny).  MuJoCo's friction is a *soft, acceleration-level* constraint, and three of
its properties decide whether that average comes out right (measurements, sweeps and the
derivation: ``docs/upm-theory.md``; the instrument: :mod:`feedsim.upm.gauge`):

1. **Lead.**  A friction row aims at the relative acceleration ``aref = -b v`` with
   ``b = 2 / (dmax * timeconst)`` (``SOLREF``).  The force on a held part therefore points along
   ``v + a / b`` (``a`` the plate's acceleration), i.e. ``v`` about ``1/b`` seconds ahead.  Two
   harmonics keep their relative phase only if ``b >> n omega`` for every harmonic: with a
   35 Hz fundamental and harmonics up to 5f, ``b ~ 1e4 /s``, i.e. ``timeconst = 2e-4 s``.
   MuJoCo's default (20 ms, ``b = 100 /s``) fails this badly (measured errors up to 0.3 mu m g).
2. **Saturation band.**  The friction force is linear, ``m_eff (b v + a)``, until it reaches
   ``mu N``.  With the part's own mass as ``m_eff`` (a free part) ``sgn`` is smeared over
   ``|v| < mu g_N / b``; a heavy hold (the gauge's 1 kg carriage, or a rigid hold, where the
   plate's inertia is ``m_eff``) saturates friction at once.
3. **Lift-off (the "bouncing part").**  In a sliding contact MuJoCo's convex cone gives the
   normal row a residual ``~ mu |a_t - aref_t| ~ mu b |v|``: the contact pushes the part away
   from the plate as if its weight were reduced by ``m mu b |v|``.  With
   ``Pi_lift = mu b |v| / g_N`` well above 1 the part hops and its normal force becomes a
   train of impacts: measured mean-force errors 0.005 at Pi ~ 2, 0.012 at Pi ~ 8, 0.05 at
   Pi ~ 20, 0.4-1 at Pi > 100.  This does not depend on the part's mass, the contact
   stiffness, the cone, ``impratio`` or the noslip solver (all measured).

Items 1 and 3 pull in opposite directions.  A *held* part's Coulomb force is proportional to
its load and is reported per ``mu N``, so the force gauge presses its part onto the plate
(:attr:`feedsim.upm.gauge.GaugeConfig.normal_load_g`, 150 m g) and keeps Pi ~ 1 at the paper's
plate speeds.  For *free* parts under their own weight (``models/upm/`` scenes) at ~0.2 m/s
slip, Pi ~ 60 with these settings: they hop and lose most of their drift.  The compromise
measured best for free parts is :data:`FREE_PART_SOLREF` (``regime="free"``; drift within
4 % of the plate amplitude of 1-D Coulomb physics).  No single setting gives the paper's
amplitudes, own weight and held-part accuracy together; :func:`lift_number` and
:func:`lead_angle_rad` quantify a scene's position in this trade-off.

These are *model-wide* settings: :func:`apply_contact_settings` writes them into a
``dm_control.mjcf`` root; the force gauge and ``models/upm/`` both use it.
"""

from __future__ import annotations

import math
from typing import Any

TIMESTEP_S = 1e-4  # s; refsafe needs timeconst >= 2 timestep, and b = 1e4 /s needs timeconst 2e-4 s
INTEGRATOR = "implicitfast"  # stable with stiff actuator feedback and flexures; contact is unaffected
CONE = "elliptic"  # pyramidal measured equal (within 0.002 mu m g); elliptic is MuJoCo's recommendation
IMPRATIO = 1.0  # 1 vs 10 measured equal: the friction error is set by solref (lead, lift), not R
NOSLIP_ITERATIONS = 0  # measured no effect: noslip only removes R-softness, not the lead or lift
SOLVER = "Newton"  # exact second-order solve of the (small) contact problem each step
SOLVER_ITERATIONS = 50  # Newton converges in a few; 50 is a ceiling, not a cost
SOLVER_TOLERANCE = 1e-10  # tight: the friction sign must not depend on early termination
SOLREF = (2e-4, 2.0)  # (timeconst s, damping ratio): b = 1e4 /s; over-damped normal row (less chatter)
SOLIMP = (0.99, 0.999, 1e-4, 0.5, 2.0)  # near-hard impedance (R small) reached within 0.1 mm of depth
FREE_PART_SOLREF = (2e-3, 1.0)  # free parts under own weight: Pi_lift ~ 6 at 0.2 m/s, drift within 5 %
SOLREFFRICTION = None  # friction rows of explicit <pair>s: None = same as SOLREF (b above)
CONDIM = 3  # sliding friction in the contact plane (no torsional/rolling resistance)


def friction_damping_per_s(solref: tuple[float, float] = SOLREF, solimp: tuple = SOLIMP) -> float:
    """``b = 2 / (dmax timeconst)`` (1/s) of MuJoCo's friction rows for positive ``solref``."""
    timeconst, _ = solref
    if timeconst <= 0:
        raise ValueError("only positive (time constant, damping ratio) solref is supported")
    return 2.0 / (solimp[1] * timeconst)


def lift_number(mu: float, slip_speed_m_s: float, normal_accel_m_s2: float, *, b_per_s: float | None = None) -> float:
    """``Pi_lift = mu b |v| / g_N`` (item 3): ~1 is safe, > ~10 the part hops on MuJoCo's plate."""
    b = friction_damping_per_s() if b_per_s is None else b_per_s
    return mu * b * abs(slip_speed_m_s) / normal_accel_m_s2


def lead_angle_rad(omega_rad_s: float, *, b_per_s: float | None = None) -> float:
    """Phase lead ``atan(omega / b)`` of the friction sign for a harmonic at ``omega`` (item 1)."""
    b = friction_damping_per_s() if b_per_s is None else b_per_s
    return math.atan2(omega_rad_s, b)


def option_attributes() -> dict[str, Any]:
    """The ``<option>`` attributes, for code that writes MJCF text rather than mjcf objects."""
    return {
        "timestep": TIMESTEP_S,
        "integrator": INTEGRATOR,
        "cone": CONE,
        "impratio": IMPRATIO,
        "noslip_iterations": NOSLIP_ITERATIONS,
        "solver": SOLVER,
        "iterations": SOLVER_ITERATIONS,
        "tolerance": SOLVER_TOLERANCE,
    }


def geom_default_attributes() -> dict[str, Any]:
    """The top-level ``<default><geom>`` attributes (solref, solimp, condim)."""
    return {"solref": list(SOLREF), "solimp": list(SOLIMP), "condim": CONDIM}


def apply_contact_settings(mjcf_root: Any, *, override_geoms: bool = False, regime: str = "held") -> Any:
    """Write the UPM contact/solver settings into a ``dm_control.mjcf`` root element.

    Sets ``<option>`` (timestep, integrator, cone, impratio, noslip, solver) and the
    top-level default geom class (``solref``, ``solimp``, ``condim``).  Geoms or child default
    classes that set their own ``solref``/``solimp`` keep them unless ``override_geoms`` is
    true, in which case every geom in the model gets the values explicitly.  Friction
    coefficients are left to the model.  Multi-point convex collision is on by default in
    MuJoCo 4 (``mjDSBL_MULTICCD`` clear), so it is not set.  Returns the root.

    ``regime="held"`` (default) uses :data:`SOLREF`, validated by the force gauge on held
    parts; ``regime="free"`` uses :data:`FREE_PART_SOLREF`, the compromise measured best for
    free parts under their own weight (docs/upm-theory.md, "Free parts").
    """
    if regime not in ("held", "free"):
        raise ValueError(f"regime must be 'held' or 'free', got {regime!r}")
    solref = SOLREF if regime == "held" else FREE_PART_SOLREF
    opt = mjcf_root.option
    for key, value in option_attributes().items():
        setattr(opt, key, value)
    geom_default = mjcf_root.default.geom
    for key, value in geom_default_attributes().items():
        setattr(geom_default, key, value)
    geom_default.solref = list(solref)
    if override_geoms:
        for geom in mjcf_root.find_all("geom"):
            geom.solref = list(solref)
            geom.solimp = list(SOLIMP)
    return mjcf_root
