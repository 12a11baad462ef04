"""The vibrating plate's contact regime: a vibration-averaged, stiction-free support.

What the averaged plate does to a part (source paper section 4.2): the part is a rigid
arrangement of "particles", each pushed by the effective field and each resisting motion the
same way; the paper's model is first order ("the velocity of a part is directly proportional to
the force acting on it").  A MuJoCo part on a plate with Coulomb friction left on behaves
differently: with the field's density below mu times the weight per area it never moves, and
above it a near-square part (R10, R20) stalls far from equilibrium, because its moment about the
centre of mass shrinks to zero long before its friction torque does (a trial in issue 10 showed
it).  On the real plate the vibration removes stiction: the part hops and slides at the drive
frequency, so at small mean slip velocities v the time-averaged Coulomb force is linear in v
(dither; for a slip-velocity oscillation of amplitude V >> v the mean of mu N sgn(V sin wt + v)
is (2 mu N / (pi V)) v).  The support is therefore modelled as:

* **frictionless contact** (``condim = 1``): the plate carries the weight, no stiction at all;
* **viscous drag of uniform density** ``gamma`` (N s/m^3) over the footprint, like the field
  itself: translational damping ``gamma A`` on the part's x and y slide joints and rotational
  damping ``gamma J`` (J the polar moment of area about the centre of mass) on its ball joint,
  set per part by :mod:`feedsim.chladni.plant`; MuJoCo integrates joint damping implicitly
  (``implicitfast``), so the drag is stable at any step.

With field density sigma the terminal velocities are exactly the first-order model's
(:mod:`feedsim.chladni.firstorder`, speed ``sigma / gamma`` in a uniform field) and the part
lags them by ``tau = rho h / gamma`` (its mass per area over the drag density).  The regime
chooses ``tau`` (:data:`DRAG_TIME_S`) short against the field's own time constants (>= 60 ms at
:data:`FIELD_SPEED_M_S`), so the MuJoCo rollout is a full-contact check of the first-order
prediction up to that lag.  No numerical devices: these are the physical model, not MuJoCo
workarounds.
"""

from __future__ import annotations

from feedsim.contact.regime import ContactClass, Regime, SolverRegime

TIMESTEP_S = 1e-3  # s: the fastest dynamics left are the contact normal (solref 4 ms) and the drag lag (5 ms)
SOLREF = (0.004, 1.0)  # (timeconst s, damping ratio): critically damped normal contact, refsafe at 1 ms steps
SOLIMP = (0.95, 0.99, 0.0005, 0.5, 2.0)  # near-hard within 0.5 mm of penetration (part weight ~ 35 N/m^2)
CONDIM = 1  # frictionless: the vibration removes stiction (module docs)
FRICTION = (0.0, 0.0, 0.0)
DRAG_TIME_S = 0.005  # tau = rho h / gamma: the part's velocity lag behind the first-order model, s
FIELD_SPEED_M_S = 0.1  # sigma / gamma: speed of a part in a uniform unit squeeze field, m/s (assumed)
# The field wrench is re-evaluated every 40 steps (40 ms, a few periods of the 60-100 Hz drive the
# field averages) and held in between: final poses equal those with a hold of 1 step within 1e-7 m and
# 1e-5 rad (R20, fig21, T through A B C D); cost in benchmarks/bench_chladni_rollout.py.
HOLD_STEPS = 40

CHLADNI_AVERAGED = Regime(
    name="chladni-averaged",
    solver=SolverRegime(
        timestep_s=TIMESTEP_S,
        integrator="implicitfast",
        cone="elliptic",
        solver="Newton",
        iterations=50,
        tolerance=1e-10,
    ),
    contacts=(
        ContactClass(dclass="collision", solref=SOLREF, solimp=SOLIMP, condim=CONDIM, friction=FRICTION),
        ContactClass(dclass="part_collision", solref=SOLREF, solimp=SOLIMP, condim=CONDIM, friction=FRICTION),
    ),
    description="vibration-averaged plate: frictionless support, viscous drag of uniform density on the parts' "
    "planar joints (tau = 5 ms), averaged field through xfrc_applied",
)


def drag_density(mass_per_area_kg_m2: float, drag_time_s: float = DRAG_TIME_S) -> float:
    """Drag density gamma (N s/m^3) giving a part of ``mass_per_area`` the velocity lag ``drag_time_s``."""
    return float(mass_per_area_kg_m2) / float(drag_time_s)
