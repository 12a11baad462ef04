"""chladni-modes: parts drift to the node lines of the vibrating plate (set-up 1 at 60 Hz, set-up 2).

Prediction (pure): the forced response of the plate (Rayleigh-Ritz modes, damped modal sum,
:mod:`feedsim.chladni.modal_field`), its averaged field f = -kappa nu grad|W|^2 scaled to unit peak,
and the first-order simulator's rest pose of each part from its seeded random start; the node
lines of the response.  Simulation: the same field acts on the parts in MuJoCo (frictionless
averaged support with viscous drag, field through ``xfrc_applied``) until they settle.
Checks: every part settles where the first-order model predicts (2 mm, 2 deg: the step lag and
the 1 mm field table), and its centre rests within its own radius of a node line (the paper's
observation: "they end up in a stable position around some point on the node").

Starts: set-up 1 - the region beyond the antinode, x in [0.27, 0.47] m of the plate frame, where
the node at x ~ 0.38..0.41 m attracts (nearer the clamp the field pushes parts to the clamped edge
x = 0, where |W| is the base motion only: off the plate in MuJoCo); set-up 2 - anywhere at least
4 cm from the edges: all of it drifts to the hinge axis.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.firstorder import FirstOrderSimulator
from feedsim.chladni.interaction import footprints_of
from feedsim.chladni.modal_field import modal_field, response_node_lines, scaled_to_peak
from feedsim.chladni.notes import distance_to_polyline
from feedsim.planar import builtin_names, builtin_part
from feedsim.runner import RunContext
from feedsim.scenario import Check, Param, Params, Scenario, ScenarioResult

POS_TOL_M = 2e-3  # MuJoCo vs first order at rest: drag lag (<= 0.5 mm) plus the 1 mm table's bias
THETA_TOL_RAD = math.radians(2.0)
DEFAULT_FREQ_HZ = {1: 60.0, 2: 20.0}


def _parts(text: str) -> str:
    from feedsim.errors import InputError

    names = [s.strip() for s in text.split(",") if s.strip()]
    if not 1 <= len(names) <= 6 or any(n not in builtin_names() for n in names):
        raise InputError(f"expected 1..6 built-in part names separated by commas, got {text!r}")
    return ",".join(names)


def setup(p: Params):
    """The field (unit peak, models/chladni frame) and its node lines (plate frame)."""
    freq = p.freq_hz if p.freq_hz > 0 else DEFAULT_FREQ_HZ[p.setup]
    field = scaled_to_peak(modal_field(p.setup, freq), 1.0).centred()
    return field, response_node_lines(field.response)


def _starts(rng: np.random.Generator, setup_no: int, n: int, radius: float) -> np.ndarray:
    """Non-overlapping random centres (models/chladni frame, m) and orientations."""
    if setup_no == 1:
        lo, hi = np.array([0.27, 0.06]), np.array([0.47, 0.34])
    else:
        lo, hi = np.array([0.04, 0.04]), np.array([0.46, 0.36])
    out: list[np.ndarray] = []
    while len(out) < n:
        c = rng.uniform(lo, hi)
        if all(np.hypot(*(c - o[:2])) > 2.2 * radius for o in out):
            out.append(np.array([c[0] - 0.25, c[1] - 0.2, rng.uniform(0, 2 * math.pi)]))
    return np.array(out)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import ChladniPlant, build_scene, pose_error

    p = ctx.params
    field, lines = ctx.prepared
    names = [f"part{i + 1}" for i in range(len(p.parts.split(",")))]
    parts = {n: builtin_part(s) for n, s in zip(names, p.parts.split(","), strict=True)}
    radius = max(pt.radius_m for pt in parts.values())
    q0 = _starts(ctx.rng, p.setup, len(names), radius)
    sim = ctx.simulate(build_scene(parts, {n: q0[i] for i, n in enumerate(names)}))
    plant = ChladniPlant(sim, parts, field_speed_m_s=p.field_speed_m_s)
    fo = FirstOrderSimulator(footprints_of(list(parts.values())), plant.first_order_model())
    pred = fo.settle(field, plant.poses(), max_time_s=p.max_time_s)
    lines_w = [ln - np.array([0.25, 0.2]) for ln in lines]
    for i, n in enumerate(names):
        ctx.predict_pose(n, 0.0, *plant.body_pose_for(n, pred.poses[i]), label="rest_pose")
    for j, ln in enumerate(lines_w):
        ctx.predict_trajectory(names[0], 0.0, np.column_stack([ln, np.zeros(len(ln))]), label=f"node_line_{j + 1}")
    r = plant.run_field(field, max_time_s=p.max_time_s, name=f"set-up {p.setup} at {field.freq_hz:g} Hz")
    final = r.poses
    dp, dt = pose_error(final, pred.poses, 2 * math.pi)
    node_d = np.array(
        [min(distance_to_polyline(final[i : i + 1, :2], ln)[0] for ln in lines_w) for i in range(len(names))]
    )
    radii = np.array([pt.radius_m for pt in parts.values()])
    on_node = bool(np.all(node_d <= radii))
    checks = [
        Check("settled", True, bool(r.settled), f"MuJoCo settle test within {p.max_time_s} s", bool(r.settled)),
        Check.close("max_rest_position_error_vs_first_order_m", 0.0, float(dp.max()), POS_TOL_M),
        Check.close("max_rest_orientation_error_vs_first_order_rad", 0.0, float(dt.max()), THETA_TOL_RAD),
        Check("parts_on_node_lines", True, on_node, "centre within the part's radius of a node line", on_node),
    ]
    desc = "; ".join(
        f"line {j + 1}: x {ln[:, 0].min():.3f}..{ln[:, 0].max():.3f} m, y {ln[:, 1].min():.3f}.."
        f"{ln[:, 1].max():.3f} m (plate frame)"
        for j, ln in enumerate(lines)
    )
    notes = [
        f"first-order prediction settled to its own 1e-6 speed test: {bool(pred.settled.all())} "
        f"(after {float(pred.time_s.max()):.1f} s)",
        f"set-up {p.setup} at {field.freq_hz:g} Hz: {len(lines)} node line(s): {desc}",
        "distance of each part's centre to the nearest node line: "
        + ", ".join(f"{d * 1e3:.1f}" for d in node_d)
        + " mm",
    ]
    return ScenarioResult(
        metrics={
            "parts": len(names),
            "freq_hz": field.freq_hz,
            "node_lines": len(lines),
            "max_node_distance_m": float(node_d.max()),
            "max_rest_position_error_m": float(dp.max()),
            "max_rest_orientation_error_rad": float(dt.max()),
            "settle_time_s": r.duration_s,
            "sim_time_s": sim.time_s,
        },
        checks=checks,
        notes=notes,
    )


SCENARIO = Scenario(
    name="chladni-modes",
    device="chladni",
    description="parts drift to the node lines of the plate's forced response (set-up 1 at 60 Hz, set-up 2)",
    params=(
        Param(
            "setup",
            int,
            1,
            help="1: clamped edge x = 0; 2: hinged about y = width/2",
            minimum=1,
            maximum=2,
            choices=(1, 2),
        ),
        Param(
            "freq_hz",
            float,
            0.0,
            unit="Hz",
            help="drive frequency; 0: the paper's (60 Hz for set-up 1, 20 Hz for set-up 2)",
            minimum=0.0,
            maximum=400.0,
        ),
        Param("parts", str, "triangle,trapezoid", help="1..6 built-in planar parts", check=_parts),
        Param(
            "field_speed_m_s",
            float,
            0.1,
            unit="m/s",
            help="part speed where the field density peaks (sigma / gamma)",
            minimum=0.005,
            maximum=0.5,
        ),
        Param(
            "max_time_s",
            float,
            60.0,
            unit="s",
            help="longest run before a part counts as unsettled",
            minimum=1.0,
            maximum=600.0,
        ),
    ),
    run=run,
    setup=setup,
    setup_params=("setup", "freq_hz"),
)
