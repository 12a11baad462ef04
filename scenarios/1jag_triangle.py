"""1jag-triangle: the triangle thrown repeatedly on the MuJoCo arm, every throw predicted by the throw map.

Prediction (pure, :mod:`feedsim.throw`): the analytic throw map f(i, R) (free flight, sticking
impacts, rolling) from the simulated state before each throw, and the limit cycle of Fig. 5.
Simulation: impulsive throws (eq. 5's release velocities at theta = 0) on ``models/1jag`` with
the sticking-catch regime, each caught and settled.  The seed picks the initial state (edge and
R) uniformly over the map's domain.  Checks: the landing edge agrees on >= 95 % of the throws,
the median |R1 - R1_pred| <= 3 mm, and (with enough throws) the simulated cycle is the analytic one.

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
        name="1jag-triangle",
        part="1jag-triangle",
        n_throws=0,
        description="the triangle on the 1JAG arm: MuJoCo throws against the analytic throw map and Fig. 5's cycle",
    )
)
