"""1jag-bracket: the bracket thrown repeatedly on the MuJoCo arm, every throw predicted by the throw map.

Prediction (pure, :mod:`feedsim.throw`): the analytic throw map f(i, R) (free flight, sticking
impacts, rolling) from the simulated state before each throw, and the limit cycle of Fig. 7.
Simulation: impulsive throws (eq. 5's release velocities at theta = 0) on ``models/1jag`` with
the sticking-catch regime, each caught and settled.  The seed picks the initial state (edge and
R) uniformly over the map's domain.  Checks: the landing edge agrees on >= 95 % of the throws,
the median |R1 - R1_pred| <= 3 mm, and (with enough throws) the simulated cycle is the analytic one.

Metrics over time (``/feedsim/metrics``): one sample per predicted throw (``r1_m``, ``r1_pred_m``,
``abs_dr1_mm``, ``edge1``, ``edge1_pred``, ``same_edge_fraction``), logged by
:func:`feedsim.throw.plant.recorded_chain` (its docstring has the units).
"""

from __future__ import annotations

from feedsim.throw.plant import make_scenario

SCENARIO = make_scenario(
    name="1jag-bracket",
    part="1jag-bracket",
    n_throws=0,
    description="the bracket on the 1JAG arm: MuJoCo throws against the analytic throw map and Fig. 7's cycle",
)
