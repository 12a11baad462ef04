"""1jag-basin: one initial state of the basin of Figs. 6-7 per seed; MuJoCo must reach the analytic cycle.

A sweep over seeds (``feedsim sweep 1jag-basin --seeds 0:50``) covers the basin: seed k throws state
k of a fixed shuffle of the grid over the map's domain (every stable edge x 50 radii from R_min + 5 mm
to R_max: 150 triangle, 200 bracket states), so seeds 0..N-1 are N distinct initial states spread over
the grid.  Each is thrown on the MuJoCo arm for its analytic transient plus 8 cycles (every throw
predicted by the analytic map from the simulated state before it); the checks: the simulated cycle
has the analytic edge sequence and throws per cycle within 1, >= 95 % same landing edge, median
|dR1| <= 3 mm.  ``1jag-map`` is the grid comparison of single throws; ``tests/throw/test_throw_sweeps.py``
runs samples of both through the sweep engine (the full sets are slow tests).

Metrics over time (``/feedsim/metrics``): one sample per predicted throw (``r1_m``, ``r1_pred_m``,
``abs_dr1_mm``, ``edge1``, ``edge1_pred``, ``same_edge_fraction``), logged by
:func:`feedsim.throw.plant.recorded_chain` (its docstring has the units).
"""

from __future__ import annotations

from feedsim.throw.plant import make_scenario

SCENARIO = make_scenario(
    name="1jag-basin",
    part="1jag-triangle",
    n_throws=0,
    basin=True,
    description="one basin state per seed (Figs. 6-7): the MuJoCo arm reaches the analytic limit cycle",
)
