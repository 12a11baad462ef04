"""1jag-map: one state of the throw-map comparison grid per seed: one MuJoCo throw against f(i, R).

The grid is the map comparison's (issue 11, item 4): every stable edge x ``radii`` radii from
R_min + 5 mm to the largest R_max (:func:`feedsim.throw.throwmap.initial_grid`), ordered edge by
edge.  Seed k throws grid state k (seeds wrap around the grid), so the sweep
``feedsim sweep 1jag-map --seeds 0:36`` covers the triangle's 36-state grid and
``--seeds 0:48 --set part=1jag-bracket`` the bracket's 48.  Prediction (pure): the analytic map's
landing state.  Simulation: one impulsive throw (eq. 5's release velocities at theta = 0) on
``models/1jag``, caught and settled.  Checks: the same landing edge and the same jog/flip; where the
edge agrees, |R1 - R1_pred| <= 3 mm (the issue's median goal, held here per throw: the sweep's
``abs_error_median`` of ``r1_m`` is the grid's median |dR1|).  Metrics carry the friction ratio the
analytic catch needs (``mu_needed``; ``inf``: a pivot would unload), the first impact's slip and bounce.

Metrics over time (``/feedsim/metrics``, at every recorded frame, 100 Hz at the default ``/tf``
rate, from the throw to the end of its settling: one throw, a fraction of a second): ``r_m`` the
part's R (its centre of mass along the arm, m), ``r_minus_r1_pred_mm`` R - R1_pred (mm: the distance
still to go to the map's landing R), ``psi_to_landing_rad`` the part's orientation minus the map's
landing orientation (wrapped to (-pi, pi], rad).  Both end at the landing error the checks compare.
None when the map cannot predict the throw (``valid`` False) or nothing is recorded.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.scenario import Check, Param, Scenario, ScenarioResult

DR1_TOL_M = 0.003  # issue 11, item 4: median |dR1| <= 3 mm


def _flight_metrics(qadr: list[int], r1_pred_m: float, psi_pred_rad: float):
    """A frame-metrics function (:meth:`Simulation.add_frame_metrics`): the part's R (m),
    R - R1_pred (mm) and its orientation minus the predicted landing one (rad, wrapped to
    (-pi, pi]) at every recorded frame.  ``qadr``: qpos indices of the part's (x, z, psi)."""
    ix, _, ipsi = qadr

    def sample(model, data) -> dict[str, float]:
        x = float(data.qpos[ix])
        dpsi = math.remainder(float(data.qpos[ipsi]) - psi_pred_rad, 2.0 * math.pi)
        return {"r_m": x, "r_minus_r1_pred_mm": (x - r1_pred_m) * 1e3, "psi_to_landing_rad": dpsi}

    return sample


def run(ctx) -> ScenarioResult:
    from feedsim.throw.flight import throw
    from feedsim.throw.part import load_throw_part
    from feedsim.throw.plant import PART_JOINTS, ThrowPlant, build_scene, recorded_chain
    from feedsim.throw.throwmap import ThrowSettings, initial_grid, throw_map

    p = ctx.params
    tp = load_throw_part(p["part"])
    s = ThrowSettings(h=p["h_m"], theta_dot=p["theta_dot"]).check()
    e_all, r_all = initial_grid(tp, s, int(p["radii"]))
    k = ctx.seed % len(r_all)
    e0, r0 = int(e_all[k]), float(r_all[k])
    ctx.event("initial_state", f"grid state {k} of {len(r_all)}: edge {e0}, R {r0:.4f} m", edge=e0, r_m=r0, index=k)
    root = build_scene(tp, h=s.h, start=(r0, s.h + float(tp.d[e0]), float(tp.psi_rest[e0])))
    sim = ctx.simulate(root)
    plant = ThrowPlant(sim, part=tp, h=s.h)
    pred = throw_map(tp, np.array([e0]), np.array([r0]), s) if ctx.recorder is not None else None
    if pred is not None and pred.valid[0]:  # the pure map recorded_chain predicts the landing with
        sim.add_frame_metrics(
            _flight_metrics(
                [int(sim.model.joint(n).qposadr[0]) for n in PART_JOINTS],
                float(pred.r1_m[0]),
                float(tp.psi_rest[e0] + pred.rotation_rad[0]),
            )
        )
    out = recorded_chain(plant, ctx.predict_pose, e0, r0, s, 1)
    need = float(
        throw(tp, np.array([e0]), np.array([r0]), h=s.h, theta_dot=s.theta_dot, g=s.g, friction=True).mu_needed[0]
    )
    e1, ep = int(out["edge1"][0]), int(out["edge1_pred"][0])
    r1, rp = float(out["r1"][0]), float(out["r1_pred"][0])
    kind = "jog" if out["jog"][0] else "flip"
    kind_pred = "jog" if out["jog_pred"][0] else "flip"
    checks = [
        Check("landing_edge", ep, e1, "equal", e1 == ep),
        Check("jog_or_flip", kind_pred, kind, "equal", kind == kind_pred),
    ]
    if e1 == ep:
        checks.append(Check.close("r1_m", rp, r1, DR1_TOL_M))
    metrics = {
        "grid_index": k,
        "grid_states": len(r_all),
        "initial_edge": e0,
        "initial_r_m": r0,
        "edge1": e1,
        "edge1_pred": ep,
        "r1_m": r1,
        "r1_pred_m": rp,
        "abs_dr1_m": abs(r1 - rp) if e1 == ep else math.nan,
        "mu_needed": need,
        "catch_within_friction": bool(need <= s.mu),
        "slip_m": float(out["slip"][0]),
        "bounce_m": float(out["bounce"][0]),
    }
    notes = []
    if e1 != ep or kind != kind_pred or abs(r1 - rp) > DR1_TOL_M:
        notes.append(
            f"from ({e0}, {r0:.4f} m) MuJoCo landed on ({e1}, {r1:.4f} m, {kind}), the map predicted "
            f"({ep}, {rp:.4f} m, {kind_pred}); the analytic catch needs mu {need:.3g} (arm {s.mu:g})"
        )
    return ScenarioResult(metrics=metrics, checks=checks, notes=notes)


def _scenario() -> Scenario:
    from feedsim.throw.throwmap import PAPER_H_M, PAPER_THETA_DOT

    return Scenario(
        name="1jag-map",
        device="1jag",
        description="one throw of the map-comparison grid per seed: MuJoCo's landing state against f(i, R)",
        run=run,
        params=(
            Param("part", str, "1jag-triangle", help="built-in planar part or JSON part file"),
            Param(
                "radii", int, 12, help="grid radii per stable edge (seed k throws grid state k)", minimum=2, maximum=200
            ),
            Param("h_m", float, PAPER_H_M, unit="m", help="arm surface offset", minimum=-0.02, maximum=0.02),
            Param("theta_dot", float, PAPER_THETA_DOT, unit="rad/s", help="release rate", minimum=0.1, maximum=5.0),
        ),
    )


SCENARIO = _scenario()
