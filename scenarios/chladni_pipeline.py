"""chladni-pipeline: the pipelined GBAF cycle of Fig. 24 with several parts on the plate at once.

The vocabulary A, B, F, G (section 6.2.2): the strategy GB BA AF FG = G B A F G poses the part
uniquely, and the centre of mass follows a counter-clockwise rectangle to the lower left corner.
Cycling GBAF, a new part is put on the plate *before* each G, far enough to the right not to meet
its predecessor; G then serves two parts at once: the old one reaches its unique pose (and is fed
out), the new one starts its way.

Prediction (pure): the transition table says which equilibria G B A F G can leave a part in from
any pose (it must be one: checked in ``setup``), and the first-order simulator gives each part's
pose after every field from its own start.  Simulation: MuJoCo, parts waiting off the plate (out
of the field) until their cycle, then placed at a seeded random pose in the right-hand input zone.
Checks: every part ends in the predicted unique pose (1 mm, 1 deg) after its second G, and during
the shared G the two parts never come closer than the sum of their radii.

Metrics over time (``/feedsim/metrics``): at 10 Hz of simulated time (every 10th recorded frame),
``field_step`` (the field of the sequence running, from 1) and, for every part ``part<k>``,
``part<k>_position_error_to_unique_pose_m`` and ``part<k>_orientation_error_to_unique_pose_rad``
(its distance from the unique pose G B A F G ends in: m, rad modulo the period; null while the part
is off the plate, waiting or fed out); at the end of every field, ``step_position_error_vs_first_order_m``
and ``step_orientation_error_vs_first_order_rad`` (the largest over the parts on the plate, against
each part's first-order prediction: the values whose maximum the checks take) and ``parts_posed``
(parts fed out in the unique pose so far).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni.fields import paper_vocabulary
from feedsim.chladni.firstorder import FirstOrderSimulator
from feedsim.chladni.grammar import GrammarPlanner, GrammarResult
from feedsim.chladni.plant import FIELD_SPEED_PARAM, MAX_FIELD_TIME_PARAM, every_nth_frame
from feedsim.chladni.scenario_support import grammar_samples_param
from feedsim.errors import InputError
from feedsim.planar import PlanarPart, builtin_names, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

POS_TOL_M = 1e-3
THETA_TOL_RAD = math.radians(1.0)
CYCLE = "GBAF"
STRATEGY = ("GB", "BA", "AF", "FG")  # = G B A F G
WAIT_XY = (0.45, 0.35)  # off the plate (out of the field) while waiting, m
DONE_XY = (-0.45, -0.35)  # fed out, m


@dataclass(frozen=True)
class PipelineSetup:
    part: PlanarPart
    result: GrammarResult
    final: np.ndarray  # the unique pose after G B A F G


def setup(p: Params) -> PipelineSetup:
    part = builtin_part(p.part)
    vocab = {k: paper_vocabulary()[k] for k in "ABFG"}
    res = GrammarPlanner(part, vocab, samples=p.samples).plan()
    state = None
    for op in STRATEGY:
        state = res.successor(state, op)
    if len(state) != 1:
        raise InputError(
            f"scenario chladni-pipeline: G B A F G leaves {part.name} in {len(state)} possible equilibria, "
            "not one (choose a part it poses uniquely, e.g. triangle, trapezoid, L)"
        )
    return PipelineSetup(part, res, res.equilibria[next(iter(state)) - 1].pose)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, build_scene, pose_error

    p = ctx.params
    prep: PipelineSetup = ctx.prepared
    part, res = prep.part, prep.result
    vocab = paper_vocabulary()
    n = p.n_parts
    names = [f"part{k}" for k in range(n)]
    starts = np.column_stack(
        [
            ctx.rng.uniform(p.input_x_min_m, 0.25 - part.radius_m, n),
            ctx.rng.uniform(-0.2 + part.radius_m, 0.2 - part.radius_m, n),
            ctx.rng.uniform(0.0, 2 * math.pi, n),
        ]
    )
    wait = {nm: (WAIT_XY[0] + 0.06 * k, WAIT_XY[1], 0.0) for k, nm in enumerate(names)}
    sim = ctx.simulate(build_scene({nm: part for nm in names}, wait))
    plant = ChladniPlant(sim, {nm: part for nm in names}, field_speed_m_s=p.field_speed_m_s)
    for nm in names:
        plant.place(nm, wait[nm], active=False)

    # first-order predictions of each part's own G B A F G from its start
    fo = FirstOrderSimulator.for_part(part, 1, plant.first_order_model())
    life = [vocab[c] for c in "GBAFG"]
    predicted = [[r.poses[0] for r in fo.run_sequence(life, starts[k][None, :])] for k in range(n)]
    for nm in names:
        ctx.predict_pose(nm, 0.0, *plant.body_pose_for(nm, prep.final), label="unique_pose")

    sequence = [c for _ in range(n) for c in CYCLE] + ["G"]
    step_of = {nm: None for nm in names}  # index into the part's life, None = not on the plate
    finals: dict[str, np.ndarray] = {}
    step_pos, step_th, min_gap = [], [], math.inf
    settled_all = True
    field_step = 0  # the field running (for the metrics), from 1

    def sample(model, data) -> dict[str, float]:  # frame metrics: each part's distance from the unique pose
        dp, dt = pose_error(plant.poses(), prep.final[None, :], res.period)
        out = {"field_step": field_step}
        for k, nm in enumerate(names):
            on = step_of[nm] is not None
            out[f"{nm}_position_error_to_unique_pose_m"] = float(dp[k]) if on else math.nan
            out[f"{nm}_orientation_error_to_unique_pose_rad"] = float(dt[k]) if on else math.nan
        return out

    sim.add_frame_metrics(every_nth_frame(sample))  # 10 Hz; nothing without a recorder
    for i, fname in enumerate(sequence):
        field_step = i + 1
        if fname == "G" and i // 4 < n:  # before each G of a cycle: the next part enters
            nm = names[i // 4]
            plant.place(nm, starts[i // 4])
            step_of[nm] = 0
            sim.event("part_in", f"{nm} placed at {np.round(starts[i // 4], 4).tolist()}", part=nm)
        run_k = plant.run_field(vocab[fname], max_time_s=p.max_field_time_s, name=fname)
        settled_all &= run_k.settled
        live = [nm for nm in names if step_of[nm] is not None]
        first_err = len(step_pos)
        if len(live) == 2:
            a, b = (plant.pose(nm) for nm in live)
            min_gap = min(min_gap, float(np.hypot(*(a[:2] - b[:2]))))
        for nm in live:
            k = names.index(nm)
            s = step_of[nm]
            pred = predicted[k][s]
            ctx.predict_pose(nm, run_k.t_end_s, *plant.body_pose_for(nm, pred), label=f"first_order_{s}_{fname}")
            dp, dt = pose_error(plant.pose(nm), pred, res.period)
            step_pos.append(float(dp[0]))
            step_th.append(float(dt[0]))
            step_of[nm] = s + 1
            if step_of[nm] == len(life):  # posed: feed it out
                finals[nm] = plant.pose(nm)
                sim.event("part_out", f"{nm} posed at {np.round(finals[nm], 5).tolist()}", part=nm)
                plant.place(nm, (DONE_XY[0] - 0.06 * k, DONE_XY[1], 0.0), active=False)
                step_of[nm] = None
        sim.metrics(
            step_position_error_vs_first_order_m=max(step_pos[first_err:], default=math.nan),
            step_orientation_error_vs_first_order_rad=max(step_th[first_err:], default=math.nan),
            parts_posed=len(finals),
        )

    checks: list[Check] = []
    errs_p, errs_t = [], []
    for nm in names:
        dp, dt = pose_error(finals[nm], prep.final, res.period)
        errs_p.append(float(dp[0]))
        errs_t.append(float(dt[0]))
    checks.append(Check.close("max_final_position_error_m", 0.0, max(errs_p), POS_TOL_M))
    checks.append(Check.close("max_final_orientation_error_rad", 0.0, max(errs_t), THETA_TOL_RAD))
    checks.append(Check.close("max_step_position_error_vs_first_order_m", 0.0, max(step_pos), POS_TOL_M))
    checks.append(Check.close("max_step_orientation_error_vs_first_order_rad", 0.0, max(step_th), THETA_TOL_RAD))
    gap_ok = bool(min_gap > 2 * part.radius_m) if n > 1 else True
    checks.append(
        Check(
            "parts_never_meet",
            f"> {2 * part.radius_m:.4f} m",
            min_gap if n > 1 else None,
            "centre distance at the end of every shared field above twice the part radius",
            gap_ok,
        )
    )
    checks.append(
        Check("all_fields_settled", True, bool(settled_all), f"within {p.max_field_time_s} s", bool(settled_all))
    )
    return ScenarioResult(
        metrics={
            "parts_posed": len(finals),
            "fields_run": len(sequence),
            "max_final_position_error_m": max(errs_p),
            "max_final_orientation_error_rad": max(errs_t),
            "min_centre_gap_m": min_gap if n > 1 else float("nan"),
            "sim_time_s": sim.time_s,
            "time_per_part_s": sim.time_s / n,
        },
        checks=checks,
        notes=[
            f"G B A F G poses {part.name} uniquely at {np.round(prep.final, 5).tolist()} (x m, y m, theta rad); "
            f"{n} parts through {''.join(sequence)}"
        ],
    )


SCENARIO = Scenario(
    name="chladni-pipeline",
    device="chladni",
    description="Fig. 24's pipelined GBAF cycle: a new part enters before each G, two parts share it, each ends "
    "in the unique pose",
    params=(
        Param(
            "part", str, "L", help="built-in planar part that G B A F G poses uniquely", choices=tuple(builtin_names())
        ),
        Param("n_parts", int, 2, help="parts fed through the cycle", minimum=1, maximum=6),
        Param(
            "input_x_min_m",
            float,
            0.12,
            unit="m",
            help="new parts enter at x >= this (right of the F-B box)",
            minimum=0.08,
            maximum=0.2,
        ),
        grammar_samples_param(21),
        FIELD_SPEED_PARAM,
        MAX_FIELD_TIME_PARAM,
    ),
    run=run,
    setup=setup,
    setup_params=("part", "samples"),
)
