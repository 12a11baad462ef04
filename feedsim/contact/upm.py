"""The UPM's contact and solver regimes: where MuJoCo's friction matches Coulomb's on the plate.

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
(the gauge's ``normal_load_g``, 150 m g) and keeps Pi ~ 1 at the paper's plate speeds.  For
*free* parts under their own weight at ~0.2 m/s slip, Pi ~ 60 with :data:`SOLREF`: they hop
and lose most of their drift.  The gauge's free-part measurement uses :data:`FREE_PART_SOLREF`
(drift within 4 % of the plate amplitude of 1-D Coulomb physics).  The ``models/upm/`` scenes
(free chips and pennies moved by jets) use :data:`UPM_FREE_PARTS`: the part class's
:data:`PART_SOLREF` (b = 4e3 /s) with the normal-load scaling numerical device
(:data:`NORMAL_LOAD`, :mod:`feedsim.contact.normal_load`), which keeps the Coulomb force and
removes the lift.  :func:`lift_number` and :func:`lead_angle_rad` quantify a scene's position
in this trade-off.

The regimes (:class:`feedsim.contact.regime.Regime`):

* :data:`UPM_HELD`: the force gauge (held parts, explicit contact pairs).
* :data:`UPM_FREE_PARTS`: ``models/upm/`` scenes; ``models/upm/upm.xml`` carries the same
  values (tests/upm/test_model_upm.py checks it), the XML keeps the true friction
  :data:`PART_FRICTION`, and the plant applies :data:`NORMAL_LOAD` to each flat part.
"""

from __future__ import annotations

import math

from feedsim.contact.normal_load import NormalLoadScaling
from feedsim.contact.regime import ContactClass, Regime, SolverRegime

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
FREE_PART_SOLREF = (2e-3, 1.0)  # gauge's free part under own weight: Pi_lift ~ 6 at 0.2 m/s, drift within 5 %
SOLREFFRICTION = None  # friction rows of explicit <pair>s: None = same as SOLREF (b above)
CONDIM = 3  # sliding friction in the contact plane (no torsional/rolling resistance)
# Free parts in models/upm: b = 4e3 /s (lead of the friction direction < 6 % at 2f), penetration
# 0.1 mm under the scaled load; priority 1 makes the part's values govern part-plate contacts.
PART_SOLREF = (5e-4, 1.5)
PART_PRIORITY = 1
# True Coulomb coefficients of parts on the plate (sliding, torsional, rolling); mu = 0.3 assumed
# for copper and plastic on the aluminium skin (models/upm/README.md; the paper gives none).
PART_FRICTION = (0.3, 0.005, 1e-4)
MU_PART = PART_FRICTION[0]
# Load factor lambda: lift/load = mu b |v| / (lambda^2 g) <= 0.25 for slips up to 0.8 m/s at
# b = 4e3 /s (PART_SOLREF); measured: lambda = 10, 20, 40 give the same displacements (docs/upm.md).
NORMAL_LOAD = NormalLoadScaling(20.0)

UPM_SOLVER = SolverRegime(
    timestep_s=TIMESTEP_S,
    integrator=INTEGRATOR,
    cone=CONE,
    impratio=IMPRATIO,
    noslip_iterations=NOSLIP_ITERATIONS,
    solver=SOLVER,
    iterations=SOLVER_ITERATIONS,
    tolerance=SOLVER_TOLERANCE,
)
_TOP_LEVEL = ContactClass(dclass=None, solref=SOLREF, solimp=SOLIMP, condim=CONDIM)

UPM_HELD = Regime(
    name="upm-held",
    solver=UPM_SOLVER,
    contacts=(_TOP_LEVEL,),
    description="held parts pressed onto the plate (the force gauge): b = 1e4 /s, lift number ~1",
)
UPM_FREE_PARTS = Regime(
    name="upm-free-parts",
    solver=SolverRegime(**{**UPM_SOLVER.__dict__, "multiccd": True}),
    contacts=(
        _TOP_LEVEL,
        ContactClass(
            dclass="part_collision",
            solref=PART_SOLREF,
            condim=CONDIM,
            friction=PART_FRICTION,
            priority=PART_PRIORITY,
        ),
    ),
    numerical_devices=(NORMAL_LOAD,),
    description="free chips and pennies on the UPM plate, normal-load scaling lambda = 20",
)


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
