"""1jag-design: §6's throw design for a wanted final edge, run on the MuJoCo arm.

Prediction (pure): :func:`feedsim.throw.design.design_throw` searches fixed (theta_dot, h) in the
stated actuator bounds for a limit set on the wanted edge alone; where none exists (the built-ins:
every limit set visits other edges, and then no fixed setting can end every state on the edge at any
known throw count), :func:`feedsim.throw.design.design_schedule` searches a release-rate schedule
(one rate per throw, no sensing) that does, with a best-first search over set-valued beliefs where
every greedy funnel fails.  The bracket has none in the bounds (its funnels stall with states on
edges 1 and 4: docs/throw.md), so for it the scenario throws the closest fixed setting.
Simulation: the MuJoCo arm throws the seed's random initial state through the whole design, every
throw's predicted landing pose recorded beside the part.  Checks: the part ends on the edge, >= 95 %
same landing edge, median |dR1| <= 3 mm (or, with no design in the bounds, the predicted against the
simulated share of throws on the edge).

Metrics over time (``/feedsim/metrics``): one sample per predicted throw (``r1_m``, ``r1_pred_m``,
``abs_dr1_mm``, ``edge1``, ``edge1_pred``, ``same_edge_fraction``), logged by
:func:`feedsim.throw.plant.recorded_chain` (its docstring has the units).
"""

from __future__ import annotations

from feedsim.throw.plant import make_design_scenario

SCENARIO = make_design_scenario()
