"""1jag-basin: one initial state of the basin of Figs. 6-7 per seed; MuJoCo must reach the analytic cycle.

A sweep over seeds (``feedsim sweep 1jag-basin --seeds 0:50``) covers the basin: seed k throws state
k of a fixed shuffle of the grid over the map's domain (every stable edge x 50 radii from R_min + 5 mm
to R_max: 150 triangle, 200 bracket states), so seeds 0..N-1 are N distinct initial states spread over
the grid.  Each is thrown on the MuJoCo arm for its analytic transient plus 8 cycles (every throw
predicted by the analytic map from the simulated state before it); the checks: the simulated cycle
has the analytic edge sequence and throws per cycle within 1, >= 95 % same landing edge, median
|dR1| <= 3 mm.  ``1jag-map`` is the grid comparison of single throws; ``tests/throw/test_throw_sweeps.py``
runs samples of both through the sweep engine (the full sets are slow tests).

Metrics over time (``/feedsim/metrics``, one sample per throw, at the end of the throw's rollout
once it settled, before the next throw): ``r1_m`` the simulated landing R (m: the part's state then,
within a few um of the checks' R1, which is taken where the settle test starts), ``r1_pred_m`` the
map's R1 from the state before the throw (m), ``abs_dr1_mm`` |R1 - R1_pred| (mm; null where the
landing edges differ), ``edge1`` and ``edge1_pred`` the simulated and predicted landing edges,
``same_edge_fraction`` the share of the throws so far that landed on the predicted edge.  A throw the
map cannot predict gets no sample.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from feedsim.scenario import Scenario
from feedsim.throw.part import load_throw_part
from feedsim.throw.plant import PART_JOINTS, make_scenario


def _with_throw_metrics(scenario: Scenario) -> Scenario:
    """``scenario`` whose run also logs one ``/feedsim/metrics`` sample per throw (see the docstring).

    The throws run inside :func:`feedsim.throw.plant.recorded_chain`, which hands every throw's
    predicted landing pose to ``ctx.predict_pose`` right after the throw settled: the wrapper
    passes a context whose ``predict_pose`` also logs the sample, at that simulated time.  The
    simulated landing is read from the part's state then (x: R, m; psi: the edge at the nearest
    rest orientation); the predicted one from the pose handed over (R1 = its x, the edge from
    its orientation).  A throw the map cannot predict (``valid`` False) is not handed over and
    gets no sample.  Only float reads per throw; nothing per frame.
    """

    class _Ctx:
        def __init__(self, ctx) -> None:
            self._ctx, self._sim, self._same, self._n = ctx, None, 0, 0
            self._part = load_throw_part(ctx.params["part"]) if ctx.recorder is not None else None

        def __getattr__(self, name: str):
            return getattr(self._ctx, name)

        def simulate(self, scene, **kw):
            self._sim = self._ctx.simulate(scene, **kw)
            self._adr = [int(self._sim.model.joint(n).qposadr[0]) for n in PART_JOINTS]
            return self._sim

        def predict_pose(self, name, t_s, pos_m, quat_wxyz, label=""):
            self._ctx.predict_pose(name, t_s, pos_m, quat_wxyz, label=label)
            if label != "landing" or self._part is None or self._sim is None:
                return
            rest = self._part.psi_rest
            x, _, psi = (float(self._sim.data.qpos[a]) for a in self._adr)
            psi_pred = -2.0 * math.atan2(float(quat_wxyz[2]), float(quat_wxyz[0]))  # part_quat_wxyz inverted
            e1 = int(np.argmin(np.abs(np.angle(np.exp(1j * (psi - rest))))))
            ep = int(np.argmin(np.abs(np.angle(np.exp(1j * (psi_pred - rest))))))
            r1p = float(pos_m[0])
            self._n += 1
            self._same += e1 == ep
            self._sim.metrics(
                r1_m=x,
                r1_pred_m=r1p,
                abs_dr1_mm=abs(x - r1p) * 1e3 if e1 == ep else math.nan,
                edge1=e1,
                edge1_pred=ep,
                same_edge_fraction=self._same / self._n,
            )

    run = scenario.run
    return replace(scenario, run=lambda ctx: run(_Ctx(ctx)))


SCENARIO = _with_throw_metrics(
    make_scenario(
        name="1jag-basin",
        part="1jag-triangle",
        n_throws=0,
        basin=True,
        description="one basin state per seed (Figs. 6-7): the MuJoCo arm reaches the analytic limit cycle",
    )
)
