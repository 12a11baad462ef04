"""chladni-modes: parts drift to the node lines of the vibrating plate (set-up 1 at 60 Hz, set-up 2).

Prediction (pure): the forced response of the plate (Rayleigh-Ritz modes, damped modal sum,
:mod:`feedsim.chladni.modal_field`), its averaged field f = -kappa nu grad|W|^2 scaled to unit peak,
and the first-order simulator's rest pose of each part from its seeded random start; the node
lines of the response.  Simulation: the same field acts on the parts in MuJoCo (frictionless
averaged support with viscous drag, field through ``xfrc_applied``) until they settle.
Checks: every part comes to rest on a node line - still across it (its velocity normal to the
nearest node line below the plant's settle speed for the settle window) - where the
first-order model predicts after the same time (2 mm, 2 deg: the step lag and the 1 mm field table),
its centre within its own radius of the line (the paper's observation: "they end up in a stable
position around some point on the node").

Why "still across the line" and not "still": on a node line the field vanishes only at the line;
over a part's finite footprint |W|^2 still changes along the line, so the part keeps creeping along
it, slowly, to a point of the line, and its orientation is held as weakly (the moment over a
footprint centred on the line is as small).  Measured (seed 0): set-up 2 at 20 Hz, square - on the
hinge within 0.2 mm after 26 s, then creeping along it at 8.5 um/s and turning at 3.5e-5 rad/s (the
first-order model's creep along the hinge is ~4 um/s per cm from the plate's middle and its turn
rate ~2.4e-4 rad/s per rad off its stable orientation: time constants of ~5000 s at 0.1 m/s), in
MuJoCo and in the model alike; set-up 1 at 60 Hz - on the node line after 18 s, creeping at 9 and
14 um/s, still turning at 0.009-0.016 rad/s.  The plant's point settle test (5e-6 m/s, 2e-5 rad/s)
therefore did not fire within 60 s; the orientation is checked against the first-order model at
the same time, and the creep and spin are reported (metrics, notes).

Starts: set-up 1 - the region beyond the antinode, x in [0.27, 0.47] m of the plate frame, where
the node at x ~ 0.38..0.41 m attracts (nearer the clamp the field pushes parts to the clamped edge
x = 0, where |W| is the base motion only: off the plate in MuJoCo); set-up 2 - anywhere at least
4 cm from the edges: all of it drifts to the hinge axis.

Metrics over time (``/feedsim/metrics``, at 10 Hz of simulated time: every 10th recorded frame):
``part<i>_node_line_distance_m`` (each part's centre of mass from the nearest node line, m: it falls
to ~0 as the part drifts onto the line) and ``max_speed_across_node_line_m_s`` (the largest speed
normal to the nearest node line, m/s: the settle test's quantity).
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.modal_field import modal_field, response_node_lines, scaled_to_peak
from feedsim.chladni.notes import distance_to_polyline
from feedsim.chladni.plant import every_nth_frame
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


def nearest_tangents(points: np.ndarray, lines: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``(distance (n,) m, unit tangent (n, 2))`` of the nearest segment of the polylines ``lines``
    (each ``(k, 2)`` m) to each point ``(n, 2)`` m."""
    p = np.asarray(points, float).reshape(-1, 2)
    best_d = np.full(len(p), np.inf)
    best_t = np.zeros((len(p), 2))
    for ln in lines:
        a, b = ln[:-1][None], ln[1:][None]
        ab = b - a
        ll = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
        t = np.clip(np.sum((p[:, None] - a) * ab, axis=-1) / ll, 0.0, 1.0)
        d = np.linalg.norm(p[:, None] - (a + t[..., None] * ab), axis=-1)  # (n, segments)
        j = np.argmin(d, axis=1)
        dj = d[np.arange(len(p)), j]
        better = dj < best_d
        best_d[better] = dj[better]
        best_t[better] = (ab[0, j] / np.sqrt(ll[0, j])[:, None])[better]
    return best_d, best_t


def across_line_speeds(poses: np.ndarray, vel: np.ndarray, lines: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``(speed normal to the nearest node line, speed along it)`` (n,) m/s of parts at ``poses``
    ``(n, 3)`` moving with ``vel`` ``(n, 3)`` (vx, vy m/s, spin rad/s)."""
    _, t = nearest_tangents(np.asarray(poses)[:, :2], lines)
    v = np.asarray(vel, float)[:, :2]
    along = np.sum(v * t, axis=1)
    return np.abs(v[:, 0] * t[:, 1] - v[:, 1] * t[:, 0]), np.abs(along)


def run(ctx: RunContext) -> ScenarioResult:
    from feedsim.chladni.plant import SETTLE_SPEED_M_S, SETTLE_WINDOW_S, ChladniPlant, build_scene, pose_error

    p = ctx.params
    field, lines = ctx.prepared
    names = [f"part{i + 1}" for i in range(len(p.parts.split(",")))]
    parts = {n: builtin_part(s) for n, s in zip(names, p.parts.split(","), strict=True)}
    radius = max(pt.radius_m for pt in parts.values())
    q0 = _starts(ctx.rng, p.setup, len(names), radius)
    sim = ctx.simulate(build_scene(parts, {n: q0[i] for i, n in enumerate(names)}))
    plant = ChladniPlant(sim, parts, field_speed_m_s=p.field_speed_m_s)
    fo = plant.first_order_simulator()
    start = plant.poses()
    lines_w = [ln - np.array([0.25, 0.2]) for ln in lines]
    for j, ln in enumerate(lines_w):
        ctx.predict_trajectory(names[0], 0.0, np.column_stack([ln, np.zeros(len(ln))]), label=f"node_line_{j + 1}")

    def on_line(poses: np.ndarray, vel: np.ndarray) -> np.ndarray:
        normal, _ = across_line_speeds(poses, vel, lines_w)
        return normal <= SETTLE_SPEED_M_S

    def sample(model, data) -> dict[str, float]:  # frame metrics: distance and speed across the node lines
        q = plant.poses()
        out = {
            f"{n}_node_line_distance_m": float(min(distance_to_polyline(q[i : i + 1, :2], ln)[0] for ln in lines_w))
            for i, n in enumerate(names)
        }
        out["max_speed_across_node_line_m_s"] = float(across_line_speeds(q, plant.velocities(), lines_w)[0].max())
        return out

    sim.add_frame_metrics(every_nth_frame(sample))  # 10 Hz; nothing without a recorder
    r = plant.run_field(field, max_time_s=p.max_time_s, name=f"set-up {p.setup} at {field.freq_hz:g} Hz", rest=on_line)
    final = r.poses
    vel_mj = plant.velocities()
    normal_mj, along_mj = across_line_speeds(final, vel_mj, lines_w)
    # the first-order model from the same start for the same time (its own point settle test may end it earlier)
    pred = fo.settle(field, start, max_time_s=r.duration_s)
    for i, n in enumerate(names):
        ctx.predict_pose(n, r.t_end_s, *plant.body_pose_for(n, pred.poses[i]), label="rest_pose")
    normal_fo, along_fo = across_line_speeds(pred.poses, fo.velocity(field, pred.poses), lines_w)
    dp, dt = pose_error(final, pred.poses, 2 * math.pi)
    node_d = np.array(
        [min(distance_to_polyline(final[i : i + 1, :2], ln)[0] for ln in lines_w) for i in range(len(names))]
    )
    radii = np.array([pt.radius_m for pt in parts.values()])
    on_node = bool(np.all(node_d <= radii))
    checks = [
        Check(
            "at_rest_on_node_line",
            True,
            bool(r.settled),
            f"still across the nearest node line (normal speed <= {SETTLE_SPEED_M_S:g} m/s for "
            f"{SETTLE_WINDOW_S:g} s) within {p.max_time_s} s",
            bool(r.settled),
        ),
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
        f"MuJoCo: at rest across the node line after {r.duration_s:.1f} s: {bool(r.settled)}; then creeping along "
        "it at "
        + ", ".join(f"{v * 1e6:.2f}" for v in along_mj)
        + " um/s (normal speeds "
        + ", ".join(f"{v * 1e6:.2f}" for v in normal_mj)
        + " um/s), spin "
        + ", ".join(f"{abs(w):.2g}" for w in vel_mj[:, 2])
        + " rad/s; first-order model at the same time: along "
        + ", ".join(f"{v * 1e6:.2f}" for v in along_fo)
        + ", normal "
        + ", ".join(f"{v * 1e6:.2f}" for v in normal_fo)
        + " um/s (a part on a node line still creeps along it: the field over its finite footprint)",
        f"first-order prediction met its own point settle test (1e-6 of the field speed): {bool(pred.settled.all())}",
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
            "max_creep_speed_along_node_m_s": float(along_mj.max()),
            "predicted_max_creep_speed_along_node_m_s": float(along_fo.max()),
            "max_spin_on_node_rad_s": float(np.abs(vel_mj[:, 2]).max()),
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
