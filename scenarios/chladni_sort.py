"""chladni-sort: parts of different sizes are first centred, then separated by size (Fig. 8).

Fields (pure values, :mod:`feedsim.chladni.fields`):

1. *centre*: the unit squeeze field with its line on x = 0 (every part moves along x only, so parts
   in different lanes of y never meet);
2. *filter*: the superposition ``S(x_L) - S(-d) + S(d)`` of three vertical squeeze lines (section
   6.1's ``f + g``): +x on the strip ``|x| < d``, -x beyond either edge of it, +x again left of
   ``x_L``.  A part centred on x = 0 that fits in ``|x| < 2 d`` (half-width below 2 d) is pushed
   right and rests straddling x = d; a wider one has more area outside the strip, is pushed left
   and rests on the line x = x_L.

Prediction: the first-order simulator's pose of every part after each field, from the run's seeded
random start; the predicted bin (right: small, left: large).  Simulation: MuJoCo with all parts at
once.  Checks: every part ends in its predicted bin, within 1 mm and 1 deg of the predicted pose.

Metrics over time (``/feedsim/metrics``): at 10 Hz of simulated time (every 10th recorded frame),
``small_x_m`` and ``large_x_m`` (each part's centre of mass x, m: the sort is along x; the small part
should end near x = d, the large one near x = x_L) and ``field_step`` (1: centre, 2: filter); at the
end of each field, ``step_position_error_vs_first_order_m`` and
``step_orientation_error_vs_first_order_rad`` (the larger of the two parts' errors against that
field's first-order prediction: the values whose maximum the checks take).
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.fields import SqueezeField
from feedsim.chladni.plant import FIELD_SPEED_PARAM, MAX_FIELD_TIME_PARAM
from feedsim.planar import make_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Scenario, ScenarioResult

POS_TOL_M = 1e-3
THETA_TOL_RAD = math.radians(1.0)
LANES_Y_M = (0.1, -0.1)  # lane centres of y, m


def _square(name: str, side: float):
    h = side / 2
    return make_part(name, [[-h, -h], [h, -h], [h, h], [-h, h]], description=f"square, side {side} m")


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, FieldMetrics, build_scene, run_vs_first_order

    p = ctx.params
    parts = {"small": _square("small", p.small_side_m), "large": _square("large", p.large_side_m)}
    names = list(parts)
    lanes = list(LANES_Y_M)
    ctx.rng.shuffle(lanes)  # which part goes in which lane: seeded
    starts = {
        nm: (ctx.rng.uniform(-0.2, 0.2), lanes[k] + ctx.rng.uniform(-0.02, 0.02), ctx.rng.uniform(0, 2 * math.pi))
        for k, nm in enumerate(names)
    }
    sim = ctx.simulate(build_scene(parts, starts, rgba={"small": (0.2, 0.5, 0.85, 1), "large": (0.85, 0.45, 0.15, 1)}))
    plant = ChladniPlant(sim, parts, field_speed_m_s=p.field_speed_m_s)
    d, x_l = p.strip_half_width_m, p.collector_x_m
    centre = SqueezeField(math.pi / 2, (0.0, 0.0), name="centre")
    filt = (
        SqueezeField(math.pi / 2, (x_l, 0.0), name="xL")
        + SqueezeField(math.pi / 2, (-d, 0.0), -1.0, name="-d")
        + SqueezeField(math.pi / 2, (d, 0.0), name="+d")
    )
    stages = ("centre", "filter")
    metrics = FieldMetrics(plant, lambda q: {f"{nm}_x_m": float(q[i, 0]) for i, nm in enumerate(names)})
    steps = run_vs_first_order(
        plant,
        [centre, filt],
        np.array([starts[nm] for nm in names]),
        period=math.pi / 2,  # squares: symmetry 4
        max_time_s=p.max_field_time_s,
        predict_pose=ctx.predict_pose,
        label=lambda k, f: f"first_order_{stages[k]}",
        after=lambda k, f, r: sim.event("field_done", f"{stages[k]}: settled {r.settled}", poses=r.poses.tolist()),
        metrics=metrics,
    )
    predicted = steps.predicted
    final = plant.poses()
    pred_bin = {nm: ("right" if predicted[-1][i, 0] > 0 else "left") for i, nm in enumerate(names)}
    sim_bin = {nm: ("right" if final[i, 0] > 0 else "left") for i, nm in enumerate(names)}
    for i, nm in enumerate(names):
        ctx.predict_fate(nm, sim.time_s, f"sorted_{pred_bin[nm]}", pos_m=[*predicted[-1][i, :2], 0.0], label="bin")
    expected = {"small": "right", "large": "left"}
    checks = [
        Check(
            "bins_as_predicted",
            pred_bin,
            sim_bin,
            "same side of x = 0 as the first-order prediction",
            pred_bin == sim_bin,
        ),
        Check("sorted_by_size", expected, sim_bin, "small right (x = d), large left (x = x_L)", sim_bin == expected),
        Check.close("max_position_error_vs_first_order_m", 0.0, steps.max_position_error_m, POS_TOL_M),
        Check.close("max_orientation_error_vs_first_order_rad", 0.0, steps.max_orientation_error_rad, THETA_TOL_RAD),
        Check("all_fields_settled", True, steps.settled, f"within {p.max_field_time_s} s", steps.settled),
    ]
    notes = []
    if pred_bin != expected:
        notes.append(
            f"the first-order prediction itself does not sort as intended: {pred_bin} (half-width after "
            f"centring vs 2 d = {2 * d} m)"
        )
    return ScenarioResult(
        metrics={
            "small_final_x_m": float(final[0, 0]),
            "large_final_x_m": float(final[1, 0]),
            "max_position_error_m": steps.max_position_error_m,
            "max_orientation_error_rad": steps.max_orientation_error_rad,
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-sort",
    device="chladni",
    description="Fig. 8: parts centred by a squeeze, then separated by size by a superposition of squeeze fields",
    params=(
        Param("small_side_m", float, 0.02, unit="m", help="side of the small square", minimum=0.005, maximum=0.04),
        Param("large_side_m", float, 0.05, unit="m", help="side of the large square", minimum=0.03, maximum=0.08),
        Param(
            "strip_half_width_m",
            float,
            0.01,
            unit="m",
            help="d: half-width of the strip pushing +x",
            minimum=0.003,
            maximum=0.03,
        ),
        Param(
            "collector_x_m",
            float,
            -0.12,
            unit="m",
            help="x_L: the line collecting the large parts",
            minimum=-0.2,
            maximum=-0.06,
        ),
        FIELD_SPEED_PARAM,
        MAX_FIELD_TIME_PARAM,
    ),
    run=run,
)
