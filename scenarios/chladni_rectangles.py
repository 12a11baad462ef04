"""chladni-rectangles: Tables 1-3 of the paper (R10, R20, R30) reproduced in MuJoCo.

Prediction (pure): the stable orientations of the rectangle in a unit squeeze field with a vertical
line (Table 1, :func:`feedsim.chladni.find_equilibria`); the equilibria of the operators AB, BA, CD,
DC (Table 2) and the transitions between them (Table 3, :mod:`feedsim.chladni.grammar`).
Simulation: from a seeded random pose the part runs in MuJoCo through the vertical squeeze S (line
x = 0), then the operators AB, BA, CD, DC in turn (each field until settled).  Checks: after S the
orientation is a Table 1 stable orientation; after each operator the pose is the Table 2
equilibrium that Table 3 predicts from the previous one (1 mm, 1 deg), and after every field the
pose agrees with the first-order prediction from the same start.

Metrics over time (``/feedsim/metrics``): at 10 Hz of simulated time (every 10th recorded frame),
``field_step`` (the field running, from 1: S, then two per operator) and, during S,
``orientation_error_to_stable_rad`` (from the nearest Table 1 stable orientation, rad modulo the
period), during each operator ``position_error_to_table2_m`` and ``orientation_error_to_table2_rad``
(from the nearest equilibrium Table 3 predicts for it from the equilibrium the previous operator
reached: m, rad); at the end of every field, ``step_position_error_vs_first_order_m`` and
``step_orientation_error_vs_first_order_rad`` (MuJoCo against that field's first-order prediction:
the values whose maximum the checks take).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni import find_equilibria
from feedsim.chladni.fields import SqueezeField, paper_vocabulary
from feedsim.chladni.grammar import GrammarPlanner, GrammarResult
from feedsim.chladni.plant import FIELD_SPEED_PARAM, MAX_FIELD_TIME_PARAM
from feedsim.chladni.scenario_support import grammar_samples_param, orientation_error, random_pose
from feedsim.planar import PlanarPart, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

POS_TOL_M = 1e-3  # issue 10's goal
THETA_TOL_RAD = math.radians(1.0)
OPERATORS = ("AB", "BA", "CD", "DC")


@dataclass(frozen=True)
class RectSetup:
    part: PlanarPart
    stable: np.ndarray  # Table 1 stable orientations, [0, 2 pi)
    unstable: np.ndarray
    result: GrammarResult


def setup(p: Params) -> RectSetup:
    part = builtin_part(p.part)
    eq = find_equilibria(part)
    vocab = {k: paper_vocabulary()[k] for k in "ABCD"}
    res = GrammarPlanner(part, vocab, samples=p.samples).plan()
    return RectSetup(part, eq.stable, eq.unstable, res)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, FieldMetrics, build_scene, pose_error, run_vs_first_order

    p = ctx.params
    prep: RectSetup = ctx.prepared
    part, res = prep.part, prep.result
    vocab = paper_vocabulary()
    q0 = random_pose(ctx.rng, 0.15, 0.12)
    sim = ctx.simulate(build_scene({"part": part}, {"part": q0}))
    plant = ChladniPlant(sim, {"part": part}, field_speed_m_s=p.field_speed_m_s)
    s_field = SqueezeField(math.pi / 2, (0.0, 0.0), name="S")
    fields = [s_field] + [vocab[c] for op in OPERATORS for c in op]
    # Table 3's prediction for the operator running, from the equilibrium the previous one reached
    # (as the checks below pick it): its candidates' poses, updated after each operator's second field
    table = {"state": None, "cands": None}

    def nearest(q: np.ndarray) -> tuple[int, float, float]:  # (index, m, rad) of the nearest candidate
        c = table["cands"]
        dp, dt = pose_error(np.repeat(q[:1], len(c), axis=0), c, res.period)
        b = int(np.argmin(dp / POS_TOL_M + dt / THETA_TOL_RAD))
        return b, float(dp[b]), float(dt[b])

    def next_operator(k: int, f, r) -> None:
        sim.event("field_done", f"{f.name}: settled {r.settled} after {r.duration_s:.2f} s", pose=r.poses[0].tolist())
        if k % 2:  # an operator's first field
            return
        i = k // 2  # the operator starting now (k = 0: S ended)
        if k:  # operator i - 1 done: the next starts from the equilibrium it reached
            table["state"] = frozenset({sorted(table["state"])[nearest(r.poses)[0]]})
        if i < len(OPERATORS):
            table["state"] = res.successor(table["state"], OPERATORS[i])
            table["cands"] = np.array([res.equilibria[e - 1].pose for e in sorted(table["state"])])

    def sample(q: np.ndarray) -> dict[str, float]:
        if metrics.step == 0:  # S
            th = float(np.min(orientation_error(q[0, 2], prep.stable, res.period)))
            return {"orientation_error_to_stable_rad": th}
        _, dp, dt = nearest(q)
        return {"position_error_to_table2_m": dp, "orientation_error_to_table2_rad": dt}

    metrics = FieldMetrics(plant, sample)
    steps = run_vs_first_order(
        plant,
        fields,
        q0[None, :],
        period=res.period,
        max_time_s=p.max_field_time_s,
        predict_pose=ctx.predict_pose,
        label=lambda k, f: f"first_order_{k}_{f.name}",
        after=next_operator,
        metrics=metrics,
    )
    poses = [r.poses[0] for r in steps.runs]

    checks: list[Check] = []
    notes: list[str] = []

    # Table 1: after S the orientation is a stable one (mod the part's symmetry), far from unstable ones
    th_s = poses[0][2]
    err_stable = float(np.min(orientation_error(th_s, prep.stable, res.period)))
    err_unstable = float(np.min(orientation_error(th_s, prep.unstable, res.period)))
    checks.append(Check.close("table1_stable_orientation_error_rad", 0.0, err_stable, THETA_TOL_RAD))
    checks.append(
        Check(
            "table1_not_unstable",
            True,
            err_unstable > 10 * THETA_TOL_RAD,
            "at least 10 deg from every unstable orientation",
            err_unstable > 10 * THETA_TOL_RAD,
        )
    )
    # Table 2 / 3: after each operator, the equilibrium Table 3 predicts from the previous one
    state = None
    table2_pos, table2_th, mismatches = [], [], []
    for i, op in enumerate(OPERATORS):
        state = res.successor(state, op)
        sim_pose = poses[2 + 2 * i]  # after the operator's second field
        cands = np.array([res.equilibria[e - 1].pose for e in sorted(state)])
        dp, dt = pose_error(np.repeat(sim_pose[None], len(cands), 0), cands, res.period)
        best = int(np.argmin(dp / POS_TOL_M + dt / THETA_TOL_RAD))
        table2_pos.append(float(dp[best]))
        table2_th.append(float(dt[best]))
        reached = sorted(state)[best]
        if len(state) > 1 and i > 0:
            mismatches.append(f"{op}: predicted set {sorted(state)}")
        state = frozenset({reached})  # the equilibrium actually reached is the next start
        ctx.predict_pose(
            "part", 0.0, *plant.body_pose_for("part", res.equilibria[reached - 1].pose), label=f"table2_{op}_e{reached}"
        )
    checks.append(Check.close("table2_max_position_error_m", 0.0, max(table2_pos), POS_TOL_M))
    checks.append(Check.close("table2_max_orientation_error_rad", 0.0, max(table2_th), THETA_TOL_RAD))
    checks.append(
        Check(
            "table3_transitions_single_valued",
            [],
            mismatches,
            "every transition predicted to one equilibrium",
            not mismatches,
        )
    )
    checks.append(Check.close("max_step_position_error_vs_first_order_m", 0.0, steps.max_position_error_m, POS_TOL_M))
    checks.append(
        Check.close(
            "max_step_orientation_error_vs_first_order_rad", 0.0, steps.max_orientation_error_rad, THETA_TOL_RAD
        )
    )
    checks.append(
        Check("all_fields_settled", True, steps.settled, f"within {p.max_field_time_s} s per field", steps.settled)
    )
    notes.append(
        f"Table 1 ({part.name}): stable {np.unique(np.round(np.mod(prep.stable, math.pi), 2)).tolist()} mod pi; "
        f"MuJoCo after S: {th_s % math.pi:.4f} rad"
    )
    return ScenarioResult(
        metrics={
            "table1_stable_orientation_error_rad": err_stable,
            "table2_max_position_error_m": max(table2_pos),
            "table2_max_orientation_error_rad": max(table2_th),
            "max_step_position_error_m": steps.max_position_error_m,
            "max_step_orientation_error_rad": steps.max_orientation_error_rad,
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-rectangles",
    device="chladni",
    description="Tables 1-3 in MuJoCo: R10/R20/R30 in a vertical squeeze, then AB, BA, CD, DC from a random pose",
    params=(
        Param(
            "part",
            str,
            "R20",
            help="rectangle R10, R20 or R30 (a = 1.1, 1.2, 1.3 b; b = 0.02 m)",
            choices=("R10", "R20", "R30"),
        ),
        grammar_samples_param(41),
        FIELD_SPEED_PARAM,
        MAX_FIELD_TIME_PARAM,
    ),
    run=run,
    setup=setup,
    setup_params=("part", "samples"),
)
