"""The 1JAG catch: contact and solver regime that makes MuJoCo's impacts (nearly) stick.

The paper's catch assumes *sticking impacts* (eqs. 7-9): at impact the part's vertex stops dead
(no bounce, no slip) and the part then rolls without slipping about it - physically a thin
sheet of slow-recovery foam on the arm.  MuJoCo's contacts are soft and regularised, so the
regime below is chosen to approach that limit, and the plant measures how close it gets on
every throw (``slip_m``, ``bounce_m`` of the first impact; ``docs/throw.md`` has the numbers):

- **No bounce**: the catch class's ``solref = (timeconst, dampratio)`` overdamped (damping
  ratio 3) with a short time constant (1 ms, 4 timesteps): the contact absorbs the normal
  velocity.  The earlier (4 ms, 2) let a vertex sink ~1.9 mm into the foam and pushed it back out
  (the vertex left at ~0.07 m/s after a 1.1 m/s impact), which raised the post-impact rate 13 %
  above the sticking impact and made the triangle double-flip (``docs/throw.md``); now 0.4-0.5 mm
  and +4 %.  Damping ratios 4-10 absorb no better (+3.7 %) but make the actuated release at the
  servo's stop erratic (-5 .. +12 % release rate).
- **No slip**: a high friction coefficient (mu = 1.0, above the grasp's mu_min and the impact's
  tangential-to-normal impulse ratio), the elliptic cone, ``impratio = 20`` (a stiffer friction
  constraint than the normal one, so tangential slip during the short impact is small) and the
  noslip post-solver (20 iterations) that removes the residual creep of a part resting on the
  arm (MuJoCo 4.0.1 measured 169 um/s at defaults for a box on a 3 deg slope).
- **Timestep** 0.25 ms: an impact lasts a few contact time constants; 4 steps per (1 ms) time
  constant resolve it (MuJoCo asks for at least 2).

Numerical devices: none beyond the noslip post-pass (a documented MuJoCo option, applied here
and only to this device's scenes; its cost is in ``benchmarks/bench_throw.py``).
"""

from __future__ import annotations

from feedsim.contact.regime import ContactClass, Regime, SolverRegime

CATCH_MU = 1.0  # Coulomb friction of the catch foam (part on arm)
CATCH_SOLREF = (0.001, 3.0)  # (timeconst s, damping ratio): overdamped; (4 ms, 2) rebounded (docs/throw.md)
CATCH_SOLIMP = (0.95, 0.99, 0.0005, 0.5, 2.0)

STICKING_CATCH = Regime(
    name="1jag-sticking-catch",
    solver=SolverRegime(
        timestep_s=0.00025,
        integrator="implicitfast",
        cone="elliptic",
        impratio=20.0,
        noslip_iterations=20,
        solver="Newton",
        iterations=50,
        tolerance=1e-10,
    ),
    contacts=(
        ContactClass(
            dclass="catch",
            solref=CATCH_SOLREF,
            solimp=CATCH_SOLIMP,
            condim=3,
            friction=(CATCH_MU, 0.005, 0.0001),
            priority=1,
        ),
    ),
    numerical_devices=(),
    description="overdamped, high-friction catch foam: impacts stick (eqs. 7-9); noslip removes resting creep",
)
