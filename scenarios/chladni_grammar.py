"""chladni-grammar: a manipulation-grammar plan (paper section 6.2) executed in MuJoCo.

Prediction (pure, :mod:`feedsim.chladni.grammar`): the optimal plan for the part with the
vocabulary's finite field operators and the unique equilibrium it ends in, or the proof that no
plan exists (then a two-operator sequence is run and the set of equilibria it can end in is the
prediction).  Also, from this run's own initial pose, the first-order simulator's pose after every
field.  Simulation: the part starts at a seeded random pose on the plate; each field of the plan
runs in MuJoCo (frictionless support with viscous drag, field through ``xfrc_applied``) until the
part settles.  Checks: the final pose is the predicted unique pose (1 mm, 1 deg: the issue's goal),
and after every field MuJoCo agrees with the first-order prediction from the same start.

Metrics over time (``/feedsim/metrics``): at 10 Hz of simulated time (every 10th recorded frame),
``position_error_to_target_m`` and ``orientation_error_to_target_rad`` (the part's distance from the
predicted final pose, or from the nearest pose of the predicted final set: m, and rad modulo the
part's period) and ``field_step`` (the field running, from 1); at the end of every field,
``step_position_error_vs_first_order_m`` and ``step_orientation_error_vs_first_order_rad`` (MuJoCo
against that field's first-order prediction: the values whose maximum the checks take).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni.fields import paper_vocabulary
from feedsim.chladni.grammar import GrammarPlanner, GrammarResult
from feedsim.chladni.plant import FIELD_SPEED_PARAM
from feedsim.chladni.scenario_support import random_pose
from feedsim.errors import InputError
from feedsim.planar import PlanarPart, builtin_names, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

POS_TOL_M = 1e-3  # issue 10's goal: position within 1 mm of the predicted unique pose
THETA_TOL_RAD = math.radians(1.0)  # ... and orientation within 1 deg
STEP_POS_TOL_M = 1e-3  # MuJoCo vs first order after each field: same goal
STEP_THETA_TOL_RAD = math.radians(1.0)


def _check_vocabulary(text: str) -> str:
    known = paper_vocabulary()
    letters = [c for c in text.strip().upper()]
    if not letters or len(set(letters)) != len(letters) or any(c not in known for c in letters):
        raise InputError(f"expected distinct field names from {''.join(known)}, got {text!r}")
    return "".join(letters)


@dataclass(frozen=True)
class GrammarSetup:
    """What every run with the same part and vocabulary shares (read-only)."""

    part: PlanarPart
    result: GrammarResult
    fields: tuple[str, ...]  # the field names the run executes, in order
    operators: tuple[str, ...]


def setup(p: Params) -> GrammarSetup:
    """Plan (pure; deterministic, no seed).  The scene is built per run, with the part at its start."""
    part = builtin_part(p.part)
    vocab = paper_vocabulary()
    voc = {k: vocab[k] for k in p.vocabulary}
    try:
        res = GrammarPlanner(part, voc, samples=p.samples).plan()
    except ValueError as exc:
        raise InputError(f"scenario chladni-grammar: {exc}") from None
    if res.plan is not None:
        ops = tuple(res.plan)
    else:  # no plan: run two operators anyway and check the predicted set of equilibria
        ops = (res.operators[0], res.operators[min(2, len(res.operators) - 1)])
    names = res.fields_of(ops)
    return GrammarSetup(part, res, tuple(names), ops)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, FieldMetrics, build_scene, pose_error, run_vs_first_order

    p = ctx.params
    prep: GrammarSetup = ctx.prepared
    res, part = prep.result, prep.part
    vocab = paper_vocabulary()
    q0 = random_pose(ctx.rng, p.start_half_x_m, p.start_half_y_m)
    sim = ctx.simulate(build_scene({"part": part}, {"part": q0}))
    plant = ChladniPlant(sim, {"part": part}, field_speed_m_s=p.field_speed_m_s)
    sim.event("start", f"{part.name} at ({q0[0]:.4f}, {q0[1]:.4f}) m, {q0[2]:.4f} rad", pose=q0.tolist())

    fields = [vocab[f] for f in prep.fields]

    # predicted final set: the plan's unique equilibrium, or the state the operators lead to
    state = None
    for op in prep.operators:
        state = res.successor(state, op)
    targets = np.array([res.equilibria[i - 1].pose for i in sorted(state)])
    for e in sorted(state):
        ctx.predict_pose(
            "part",
            0.0,
            *plant.body_pose_for("part", res.equilibria[e - 1].pose),
            label="unique_pose" if len(state) == 1 else f"equilibrium_{e}",
        )

    def to_target(q: np.ndarray) -> dict[str, float]:  # the nearest predicted pose, as the final checks pick it
        dp, dt = pose_error(np.repeat(q[:1], len(targets), axis=0), targets, res.period)
        b = int(np.argmin(dp / POS_TOL_M + dt / THETA_TOL_RAD))
        return {"position_error_to_target_m": float(dp[b]), "orientation_error_to_target_rad": float(dt[b])}

    metrics = FieldMetrics(plant, to_target)
    steps = run_vs_first_order(
        plant,
        fields,
        q0[None, :],
        period=res.period,
        max_time_s=p.max_field_time_s,
        predict_pose=ctx.predict_pose,
        label=lambda k, f: f"after_{k + 1}_{f.name}",
        after=lambda k, f, r: sim.event(
            "field_done",
            f"field {f.name}: {r.duration_s:.2f} s, settled {r.settled}",
            field=f.name,
            settled=r.settled,
            pose=r.poses[0].tolist(),
        ),
        metrics=metrics,
    )
    checks: list[Check] = []
    notes = [
        f"field {f.name} (step {k + 1}) did not settle within {p.max_field_time_s} s"
        for k, (f, r) in enumerate(zip(fields, steps.runs, strict=True))
        if not r.settled
    ]
    final = plant.poses()[0]
    dp, dt = pose_error(np.repeat(final[None, :], len(targets), axis=0), targets, res.period)
    best = int(np.argmin(dp / POS_TOL_M + dt / THETA_TOL_RAD))
    on_plate = bool(abs(final[0]) <= 0.25 - part.radius_m and abs(final[1]) <= 0.2 - part.radius_m)
    checks.append(
        Check(
            "all_fields_settled",
            True,
            steps.settled,
            f"speeds below the settle test within {p.max_field_time_s} s per field",
            steps.settled,
        )
    )
    checks.append(Check("on_plate", True, on_plate, "final footprint inside the 0.5 x 0.4 m plate", on_plate))
    label = "final_position_error_m" if len(state) == 1 else "final_position_error_to_nearest_predicted_m"
    checks.append(Check.close(label, 0.0, float(dp[best]), POS_TOL_M))
    checks.append(
        Check.close(label.replace("position", "orientation").replace("_m", "_rad"), 0.0, float(dt[best]), THETA_TOL_RAD)
    )
    checks.append(
        Check.close("max_step_position_error_vs_first_order_m", 0.0, steps.max_position_error_m, STEP_POS_TOL_M)
    )
    checks.append(
        Check.close(
            "max_step_orientation_error_vs_first_order_rad", 0.0, steps.max_orientation_error_rad, STEP_THETA_TOL_RAD
        )
    )
    if res.plan is None:
        notes.append(
            f"no plan exists for {part.name} with {p.vocabulary} (all {len(res.states) - 1} reachable "
            f"states hold >= 2 equilibria); ran {' '.join(prep.operators)} and checked the predicted set"
        )
    else:
        notes.append(
            f"plan {' '.join(res.plan)} = {''.join(prep.fields)} poses {part.name} uniquely at "
            f"{np.round(targets[0], 5).tolist()}"
        )
    return ScenarioResult(
        metrics={
            "plan_length_operators": len(res.plan) if res.plan is not None else 0,
            "fields_run": len(fields),
            "final_position_error_m": float(dp[best]),
            "final_orientation_error_rad": float(dt[best]),
            "max_step_position_error_m": steps.max_position_error_m,
            "max_step_orientation_error_rad": steps.max_orientation_error_rad,
            "predicted_final_equilibria": len(state),
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-grammar",
    device="chladni",
    description="manipulation-grammar plan (section 6.2) from a random pose: MuJoCo ends in the predicted unique pose",
    params=(
        Param("part", str, "R20", help="built-in planar part", choices=tuple(builtin_names())),
        Param(
            "vocabulary",
            str,
            "ABCD",
            help="fields of the paper's vocabulary (A B C D F G), 1 unit = 0.02 m",
            check=_check_vocabulary,
        ),
        Param(
            "samples",
            int,
            41,
            help="start positions per first-field equilibrium for the operators' equilibria",
            minimum=5,
            maximum=401,
        ),
        Param(
            "start_half_x_m",
            float,
            0.15,
            unit="m",
            help="initial centre x uniform in [-h, h]",
            minimum=0.0,
            maximum=0.2,
        ),
        Param(
            "start_half_y_m",
            float,
            0.12,
            unit="m",
            help="initial centre y uniform in [-h, h]",
            minimum=0.0,
            maximum=0.15,
        ),
        FIELD_SPEED_PARAM,
        Param(
            "max_field_time_s",
            float,
            60.0,
            unit="s",
            help="longest time one field may run before it counts as not settled",
            minimum=1.0,
            maximum=600.0,
        ),
    ),
    run=run,
    setup=setup,
    setup_params=("part", "vocabulary", "samples"),
)
