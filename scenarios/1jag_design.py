"""1jag-design: §6's throw design for a wanted final edge, checked on the MuJoCo arm.

Prediction (pure): :func:`feedsim.throw.design.design_throw` searches (theta_dot, h) in the stated
actuator bounds for a limit set on the wanted edge alone.  Simulation: the MuJoCo arm throws the
seed's initial state with the design (or, when none exists in the bounds, with the closest setting).
Checks: the part ends on the edge (design found), or the predicted share of throws ending on the edge
matches the simulated share within 0.1 (no design).
"""

from __future__ import annotations

from feedsim.throw.plant import make_design_scenario

SCENARIO = make_design_scenario()
