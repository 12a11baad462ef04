"""The bowl feeder's contact and solver regime (straight track segment and bowl track).

Measured on the straight segment (``tests/bowl/test_bowl_mujoco.py``, ``benchmarks/bench_vtrap.py``,
``docs/bowl.md``): a 20 x 20 x 5 mm box part conveyed by a track vibrating at 30 Hz along a line
20 degrees above the floor, mu = 0.4, against the point-mass Coulomb theory
(:mod:`feedsim.bowl.conveying`).

* ``solref`` timeconst: the friction row's reference acceleration is -b v with
  b = 2 / (dmax timeconst).  At 2 A = 2 g, 30 Hz the mean speed came out 33 mm/s at 2 ms, 42 mm/s at
  4 ms and 79 mm/s at 10 ms against the theory's 29.6 mm/s (the friction force lags the slip, so the
  forward slide phases last longer); 1 ms gives 29-31 mm/s (within 5 %), 0.5 ms 29.8 mm/s at twice
  the cost.  1 ms it is; refsafe needs timestep <= timeconst / 2, and 1e-4 s keeps ~330 steps per
  period at 30 Hz (5e-5 s changed the speed by < 4 %).
* The stiff contact chatters: the part's contact force drops to zero 15-45 % of the time in the
  sliding regime although its centre of mass never rises more than 14 um above rest (Coulomb
  theory: no flight below A sin psi = g cos theta).  Flight is therefore detected from the centre of
  mass height (> 20 um above rest), not from the touch sensor.
* ``noslip_iterations`` 10 changed the speed by < 4 % (measured at 2 ms) and costs 20 % more time:
  off.  Elliptic cone (MuJoCo's recommendation), impratio 1.

Creep of a resting part on the tilted track (no vibration): measured in the tests with these settings
(``test_creep_on_tilted_track``).
"""

from __future__ import annotations

from feedsim.contact.regime import ContactClass, Regime, SolverRegime

TIMESTEP_S = 1e-4
SOLREF = (0.001, 1.0)  # (timeconst s, damping ratio): critically damped, b = 2e3 /s
SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
FLIGHT_THRESHOLD_M = 20e-6  # centre-of-mass rise that counts as flight (chatter stays below 14 um)

BOWL_TRACK = Regime(
    name="bowl-track",
    solver=SolverRegime(
        timestep_s=TIMESTEP_S,
        integrator="implicitfast",
        cone="elliptic",
        impratio=1.0,
        noslip_iterations=0,
        solver="Newton",
        iterations=50,
        tolerance=1e-10,
    ),
    contacts=(
        ContactClass(dclass="bowl", solref=SOLREF, solimp=SOLIMP, condim=3),
        ContactClass(dclass="part", solref=SOLREF, solimp=SOLIMP, condim=3),
    ),
    description="vibratory track: 1 ms critically damped contacts at 0.1 ms steps (conveying speed within 5 % of "
    "Coulomb theory in the sliding regime)",
)
