"""chladni-rectangles: Tables 1-3 of the paper (R10, R20, R30) reproduced in MuJoCo.

Prediction (pure): the stable orientations of the rectangle in a unit squeeze field with a vertical
line (Table 1, :func:`feedsim.chladni.find_equilibria`); the equilibria of the operators AB, BA, CD,
DC (Table 2) and the transitions between them (Table 3, :mod:`feedsim.chladni.grammar`).
Simulation: from a seeded random pose the part runs in MuJoCo through the vertical squeeze S (line
x = 0), then the operators AB, BA, CD, DC in turn (each field until settled).  Checks: after S the
orientation is a Table 1 stable orientation; after each operator the pose is the Table 2
equilibrium that Table 3 predicts from the previous one (1 mm, 1 deg), and after every field the
pose agrees with the first-order prediction from the same start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni import find_equilibria
from feedsim.chladni.fields import SqueezeField, paper_vocabulary
from feedsim.chladni.firstorder import FirstOrderSimulator
from feedsim.chladni.grammar import GrammarPlanner, GrammarResult
from feedsim.chladni.plant import FIELD_SPEED_PARAM, MAX_FIELD_TIME_PARAM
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


def _theta_err(a: float, b: np.ndarray, period: float) -> np.ndarray:
    d = np.mod(a - np.asarray(b), period)
    return np.minimum(d, period - d)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, build_scene, pose_error

    p = ctx.params
    prep: RectSetup = ctx.prepared
    part, res = prep.part, prep.result
    vocab = paper_vocabulary()
    q0 = np.array([ctx.rng.uniform(-0.15, 0.15), ctx.rng.uniform(-0.12, 0.12), ctx.rng.uniform(0, 2 * math.pi)])
    sim = ctx.simulate(build_scene({"part": part}, {"part": q0}))
    plant = ChladniPlant(sim, {"part": part}, field_speed_m_s=p.field_speed_m_s)
    s_field = SqueezeField(math.pi / 2, (0.0, 0.0), name="S")
    fields = [s_field] + [vocab[c] for op in OPERATORS for c in op]
    fo = FirstOrderSimulator.for_part(part, 1, plant.first_order_model())
    predicted = [r.poses[0] for r in fo.run_sequence(fields, q0[None, :])]

    checks: list[Check] = []
    notes: list[str] = []
    step_pos, step_th = [], []
    poses = []
    settled_all = True
    for k, (f, pred) in enumerate(zip(fields, predicted, strict=True)):
        r = plant.run_field(f, max_time_s=p.max_field_time_s)
        settled_all &= r.settled
        ctx.predict_pose("part", r.t_end_s, *plant.body_pose_for("part", pred), label=f"first_order_{k}_{f.name}")
        dp, dt = pose_error(r.poses, pred, res.period)
        step_pos.append(float(dp[0]))
        step_th.append(float(dt[0]))
        poses.append(r.poses[0])
        sim.event("field_done", f"{f.name}: settled {r.settled} after {r.duration_s:.2f} s", pose=r.poses[0].tolist())

    # Table 1: after S the orientation is a stable one (mod the part's symmetry), far from unstable ones
    th_s = poses[0][2]
    err_stable = float(np.min(_theta_err(th_s, prep.stable, res.period)))
    err_unstable = float(np.min(_theta_err(th_s, prep.unstable, res.period)))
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
    checks.append(Check.close("max_step_position_error_vs_first_order_m", 0.0, max(step_pos), POS_TOL_M))
    checks.append(Check.close("max_step_orientation_error_vs_first_order_rad", 0.0, max(step_th), THETA_TOL_RAD))
    checks.append(
        Check(
            "all_fields_settled", True, bool(settled_all), f"within {p.max_field_time_s} s per field", bool(settled_all)
        )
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
            "max_step_position_error_m": max(step_pos),
            "max_step_orientation_error_rad": max(step_th),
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
        Param(
            "samples",
            int,
            41,
            help="start positions per first-field equilibrium (operators' equilibria)",
            minimum=5,
            maximum=401,
        ),
        FIELD_SPEED_PARAM,
        MAX_FIELD_TIME_PARAM,
    ),
    run=run,
    setup=setup,
    setup_params=("part", "samples"),
)
