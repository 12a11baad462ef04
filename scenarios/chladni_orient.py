"""chladni-orient: a general squeeze plan (section 5.2, Goldberg's algorithm) for any part, in MuJoCo.

Prediction (pure): :func:`feedsim.chladni.models.plan`: squeeze-line angles (lines through the
plate centre) that bring every initial orientation to one orientation modulo the period
2 pi / lcm(k, 2), built on the 2PHASE squeeze function (translate first, then turn); and, from
this run's initial pose, the first-order simulator's pose after each squeeze (translation and
rotation together: no 2PHASE).  Simulation: MuJoCo from a seeded random pose, each squeeze until
settled.  Checks: the final orientation is the plan's (1 deg, modulo the period), and MuJoCo agrees
with the first-order prediction after every squeeze.  The final *position* along the last line is
not unique (section 5.3); only the first-order prediction gives it.

Metrics over time (``/feedsim/metrics``): at 10 Hz of simulated time (every 10th recorded frame),
``orientation_error_to_plan_rad`` (the part's orientation from the nearest of the plan's final
orientations, modulo the period, rad: it falls squeeze by squeeze to ~0) and ``field_step`` (the
squeeze running, from 1); at the end of every squeeze, ``step_position_error_vs_first_order_m`` and
``step_orientation_error_vs_first_order_rad`` (MuJoCo against that squeeze's first-order prediction:
the values whose maximum the checks take).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni import models
from feedsim.chladni.fields import SqueezeField
from feedsim.chladni.plant import FIELD_SPEED_PARAM, MAX_FIELD_TIME_PARAM
from feedsim.chladni.scenario_support import orientation_error, random_pose
from feedsim.planar import PlanarPart, builtin_names, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

THETA_TOL_RAD = math.radians(1.0)
POS_TOL_M = 1e-3


@dataclass(frozen=True)
class OrientSetup:
    part: PlanarPart
    angles: tuple[float, ...]
    finals: tuple[float, ...]
    period: float
    margins: tuple[float, ...]


def setup(p: Params) -> OrientSetup:
    part = builtin_part(p.part)
    plan = models.plan(part)
    return OrientSetup(part, tuple(plan.angles), tuple(plan.final_orientations), plan.period, tuple(plan.margins))


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, FieldMetrics, build_scene, run_vs_first_order

    p = ctx.params
    prep: OrientSetup = ctx.prepared
    part = prep.part
    q0 = random_pose(ctx.rng, 0.15, 0.12)
    sim = ctx.simulate(build_scene({"part": part}, {"part": q0}))
    plant = ChladniPlant(sim, {"part": part}, field_speed_m_s=p.field_speed_m_s)
    fields = [SqueezeField(a, (0.0, 0.0), name=f"S{k + 1}") for k, a in enumerate(prep.angles)]
    finals = np.asarray(prep.finals)
    metrics = FieldMetrics(
        plant,
        lambda q: {"orientation_error_to_plan_rad": float(np.min(orientation_error(q[0, 2], finals, prep.period)))},
    )
    steps = run_vs_first_order(
        plant,
        fields,
        q0[None, :],
        period=prep.period,
        max_time_s=p.max_field_time_s,
        predict_pose=ctx.predict_pose,
        label=lambda k, f: f"first_order_{k + 1}",
        after=lambda k, f, r: sim.event(
            "squeeze_done", f"line {f.angle:.4f} rad: settled {r.settled}", pose=r.poses[0].tolist()
        ),
        metrics=metrics,
    )
    final = plant.poses()[0]
    err = float(np.min(orientation_error(final[2], prep.finals, prep.period)))
    # the plan's orientation drawn at the simulated position (the plan does not predict a position)
    ctx.predict_pose(
        "part", sim.time_s, *plant.body_pose_for("part", [final[0], final[1], prep.finals[0]]), label="plan_orientation"
    )
    fo_err = float(np.min(orientation_error(steps.predicted[-1][0, 2], prep.finals, prep.period)))
    notes = [
        f"plan: lines at {np.round(prep.angles, 4).tolist()} rad, final orientation "
        f"{np.round(prep.finals, 4).tolist()} rad mod {prep.period:.4f} (2PHASE squeeze function)"
    ]
    if fo_err > THETA_TOL_RAD:
        notes.append(
            f"the first-order prediction (no 2PHASE) ends {fo_err:.4f} rad from the 2PHASE plan's "
            "orientation from this start: the plan's margins do not cover rotation during translation"
        )
    checks = [
        Check.close("final_orientation_error_rad", 0.0, err, THETA_TOL_RAD),
        Check.close("max_step_position_error_vs_first_order_m", 0.0, steps.max_position_error_m, POS_TOL_M),
        Check.close(
            "max_step_orientation_error_vs_first_order_rad", 0.0, steps.max_orientation_error_rad, THETA_TOL_RAD
        ),
        Check("all_fields_settled", True, steps.settled, f"within {p.max_field_time_s} s", steps.settled),
    ]
    return ScenarioResult(
        metrics={
            "squeezes": len(fields),
            "final_orientation_error_rad": err,
            "first_order_vs_plan_orientation_rad": fo_err,
            "max_step_position_error_m": steps.max_position_error_m,
            "max_step_orientation_error_rad": steps.max_orientation_error_rad,
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-orient",
    device="chladni",
    description="general squeeze plan (Goldberg's algorithm on the squeeze function) orients any part in MuJoCo",
    params=(
        Param("part", str, "R20", help="built-in planar part", choices=tuple(builtin_names())),
        FIELD_SPEED_PARAM,
        MAX_FIELD_TIME_PARAM,
    ),
    run=run,
    setup=setup,
    setup_params=("part",),
)
