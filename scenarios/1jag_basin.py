"""1jag-basin: one initial state of the basin of Figs. 6-7 per seed; MuJoCo must reach the analytic cycle.

A sweep over seeds (``feedsim sweep 1jag-basin --seeds 0:50``) covers the basin: each seed draws
an initial (edge, R) uniformly over the map's domain, throws it on the MuJoCo arm (every throw
predicted by the analytic map) and checks that the simulated cycle has the analytic edge sequence
and throws per cycle within 1.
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
