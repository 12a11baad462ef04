"""The averaged-field gauge's design and survey: where Appendix A's law holds in full contact, and how well.

Physics (docs/chladni-modes.md, "The averaged-field gauge"): the ball on the gauge patch
(:mod:`feedsim.chladni.gauge_plant`) sticks to the surface whenever it touches it (the local slope, a few
1e-3, is far inside any friction cone), so during contact it moves with the surface and gains no
horizontal speed.  It gains it only from the normal rebound at a landing: the rebound velocity is
along the tilted normal, so the part is kicked down the slope the surface has *at the landing
instant*, theta(psi) = Re(grad W e^{i omega t}) with z = |W| cos psi.  Averaged over landings the
drift is along

    -<Re(grad W e^{i omega t})> = -(Re(u grad W) <cos psi> - Im(u grad W) <sin psi>),   u = conj(W)/|W|,

and this is Appendix A's law -grad|W|^2 = -2|W| Re(u grad W) only when (i) the part lands while the
surface is above its rest position, <cos psi> > 0 (the paper's "more probable to impact when the
string is above the mean position"), and (ii) the quadrature slope Im(u grad W) (a travelling-wave
part, from damping) is small against the in-phase one, q = |Im(u grad W)| / |Re(u grad W)|.

(i) is a property of the bouncing ball's dynamics at the peak acceleration ratio
Gamma = omega^2 |W| / g (measured with :func:`gamma_curve` at one point, 60 Hz): below 1 the ball
never leaves; for 1.4 <= Gamma <= 2.2 it *locks* - lands once a cycle while the surface is low
(<cos psi> = -0.7 ... -1), sticks, and is thrown at sin = 1/Gamma - and drifts away from the node;
for 2.4 <= Gamma <= 3.8 it bounces once a cycle, landing on the rising surface above rest
(<cos psi> = 0.04 ... 0.34), and drifts towards it; at Gamma >= 3.9 flights last longer than a cycle
and <cos psi> falls to ~0.  The design window :data:`GAMMA_WINDOW` keeps a margin inside the
bouncing band that also holds with the contact time constant halved (where the band starts at 2.5).

(ii): at the window's landings <-sin psi> / <cos psi> ~ 3 (rising fast, a little above rest), so the
quadrature slope is amplified threefold against the in-phase one; an error <= 10 deg then needs
q <= tan(10 deg) / 3 ~ 0.06, and :data:`QUADRATURE_MAX` = 0.05 keeps a margin.

Both criteria are evaluated from the forced response alone (before any run); the survey runs
every grid point inside the window and reports all of them, flagging those outside (ii).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni.gauge_plant import GaugePlant, GaugePoint, measure, measure_local
from feedsim.chladni.modal_field import ForcedResponse, forced_response

SETUP = 1
FREQ_HZ = 60.0
G_M_S2 = 9.81
#: the gauge's drive: the default base drive of set-up 1 (2 m/s^2) times this, i.e. 4.6 m/s^2; it puts
#: the band around the antinode (x 0.16-0.30 m) and the free end (x >= 0.46 m) into the window
DRIVE_SCALE = 2.3
#: the bouncing window (criterion i): every gauge point's Gamma lies in it
GAMMA_WINDOW = (2.5, 3.4)
#: the standing-wave condition (criterion ii) on q = |Im(u grad W)| / |Re(u grad W)|
QUADRATURE_MAX = 0.05
#: one half of the plate (set-up 1's base-driven response is mirror-symmetric about y = 0.2 m)
GRID_X_M = tuple(round(0.02 * k, 2) for k in range(1, 25))
GRID_Y_M = (0.02, 0.06, 0.10, 0.14, 0.18)
ANGLE_GOAL_DEG = 10.0


@dataclass(frozen=True)
class Candidate:
    """A grid point with the a-priori quantities that decide whether it is a gauge point."""

    point: tuple[float, float]
    gamma: float  # peak acceleration ratio at the gauge's drive
    quadrature: float  # q
    in_window: bool
    standing: bool  # q <= QUADRATURE_MAX


def gauge_response() -> ForcedResponse:
    """Set-up 1 at 60 Hz, the default drive (the gauge scales it by :data:`DRIVE_SCALE`)."""
    return forced_response(SETUP, FREQ_HZ)


def local_drive(response: ForcedResponse, points: np.ndarray):
    """``(W, W_x, W_y, Gamma, q)`` at ``points`` (n, 2) m of ``response`` (unscaled)."""
    w, wx, wy = response.amplitude_and_gradient(np.asarray(points, float).reshape(-1, 2))
    omega = 2 * math.pi * response.freq_hz
    u = np.conj(w) / np.abs(w)
    q = np.hypot(np.imag(u * wx), np.imag(u * wy)) / np.hypot(np.real(u * wx), np.real(u * wy))
    return w, wx, wy, np.abs(w) * omega**2 / G_M_S2, q


def candidates(response: ForcedResponse | None = None, scale: float | None = None) -> list[Candidate]:
    """Every grid point of :data:`GRID_X_M` x :data:`GRID_Y_M` with its Gamma and q at the drive."""
    response = response or gauge_response()
    scale = DRIVE_SCALE if scale is None else scale
    pts = np.array([[x, y] for x in GRID_X_M for y in GRID_Y_M])
    _, _, _, gamma, q = local_drive(response, pts)
    lo, hi = GAMMA_WINDOW
    return [
        Candidate(
            (float(p[0]), float(p[1])),
            float(g * scale),
            float(qq),
            bool(lo <= g * scale <= hi),
            bool(qq <= QUADRATURE_MAX),
        )
        for p, g, qq in zip(pts, gamma, q, strict=True)
    ]


@dataclass(frozen=True)
class SurveyRow:
    """A gauge point's measurement with its design flags."""

    candidate: Candidate
    result: GaugePoint

    @property
    def goal_point(self) -> bool:
        """Inside both design criteria (the points the <= 10 deg goal is checked on)."""
        return self.candidate.in_window and self.candidate.standing


def survey(
    points: list[Candidate] | None = None,
    *,
    duration_s: float = 3.0,
    plant: GaugePlant | None = None,
) -> list[SurveyRow]:
    """Run the gauge (one batched rollout) at ``points`` (default: every candidate in the window)."""
    response = gauge_response()
    scale = DRIVE_SCALE
    pts = [c for c in candidates(response, scale) if c.in_window] if points is None else list(points)
    res = measure(response, np.array([c.point for c in pts]), scale=scale, duration_s=duration_s, plant=plant)
    return [SurveyRow(c, r) for c, r in zip(pts, res, strict=True)]


def gamma_curve(
    point: tuple[float, float],
    gammas: np.ndarray,
    *,
    plant: GaugePlant | None = None,
    duration_s: float = 3.0,
) -> list[GaugePoint]:
    """The gauge at one plate point with the local drive scaled to each peak ratio in ``gammas``."""
    response = gauge_response()
    w, wx, wy, gamma, _ = local_drive(response, np.array([point]))
    s = np.asarray(gammas, float) / gamma[0]
    return measure_local(
        w[0] * s,
        wx[0] * s,
        wy[0] * s,
        response.freq_hz,
        points=np.repeat([point], len(s), 0),
        duration_s=duration_s,
        plant=plant,
    )


@dataclass(frozen=True)
class MagnitudeFit:
    """|drift| = c |grad|W|^2|^p by least squares in logs over ``n`` points; ``ratio_*`` the spread of
    |drift| / |grad|W|^2| (1/s) about its geometric mean."""

    exponent: float
    n: int
    ratio_geomean: float
    ratio_min: float
    ratio_max: float


def magnitude_fit(results: list[GaugePoint]) -> MagnitudeFit:
    """Fit the relative magnitude law over ``results`` (>= 2 points)."""
    pred = np.array([np.linalg.norm(r.predicted) for r in results])
    meas = np.array([np.linalg.norm(r.measured) for r in results])
    p = float(np.polyfit(np.log(pred), np.log(meas), 1)[0])
    ratio = meas / pred
    return MagnitudeFit(p, len(results), float(np.exp(np.log(ratio).mean())), float(ratio.min()), float(ratio.max()))


def format_survey(rows: list[SurveyRow]) -> str:
    """A markdown table of a survey (the docs table)."""
    lines = [
        "| x, y (m) | Γ | q | angle error | vs landing slope | ⟨cos ψ⟩ at landing | speed (µm/s) "
        "| speed / abs grad W² (1/s) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in rows:
        c, r = row.candidate, row.result
        mark = "" if row.goal_point else " (q > 0.05)"
        lines.append(
            f"| {c.point[0]:.2f}, {c.point[1]:.2f}{mark} | {c.gamma:.2f} | {c.quadrature:.3f} "
            f"| {math.degrees(r.angle_error_rad):.1f}° | {math.degrees(r.phase_law_error_rad):.1f}° "
            f"| {r.landing_height:+.2f} | {np.linalg.norm(r.measured) * 1e6:.2f} | {r.speed_ratio:.1f} |"
        )
    return "\n".join(lines)


def main() -> None:  # pragma: no cover - the docs table
    import argparse

    ap = argparse.ArgumentParser(description="averaged-field gauge survey (set-up 1, 60 Hz)")
    ap.add_argument("--curve", action="store_true", help="also the drift-vs-Gamma curve at (0.24, 0.20)")
    ap.add_argument("--plot", metavar="PNG", help="write the curve and the survey map to this PNG (implies --curve)")
    args = ap.parse_args()
    response = gauge_response()
    scale = DRIVE_SCALE
    cands = candidates(response, scale)
    print(
        f"drive: {scale:.3f} x the default base drive; {len(cands)} grid points, "
        f"{sum(c.in_window for c in cands)} in the window {GAMMA_WINDOW}, "
        f"{sum(c.in_window and c.standing for c in cands)} also with q <= {QUADRATURE_MAX}"
    )
    rows = survey()
    print(format_survey(rows))
    goal = [r for r in rows if r.goal_point]
    errs = [math.degrees(r.result.angle_error_rad) for r in goal]
    fit = magnitude_fit([r.result for r in goal])
    print(
        f"goal points: {len(goal)}, angle error max {max(errs):.1f} deg, median {np.median(errs):.1f} deg; "
        f"|drift| ~ |grad W^2|^{fit.exponent:.2f}; ratio {fit.ratio_min:.1f} .. {fit.ratio_max:.1f} "
        f"(geometric mean {fit.ratio_geomean:.1f} 1/s)"
    )
    if args.curve or args.plot:
        gam = np.round(np.arange(0.5, 4.01, 0.1), 2)
        curve = gamma_curve((0.24, 0.20), gam)
        if args.plot:
            from feedsim.chladni.gauge_plots import plot_gauge
            from feedsim.chladni.modal_field import response_node_lines

            lines = response_node_lines(response)
            node = np.vstack(lines) if lines else None
            plot_gauge(gam, curve, rows, args.plot, window=GAMMA_WINDOW, node=node)
            print(f"wrote {args.plot}")
        print("| Γ | drift along −∇W² (µm/s) | flight | landings/cycle | ⟨cos ψ⟩ | phase spread (rad) |")
        print("| --- | --- | --- | --- | --- | --- |")
        for g, r in zip(gam, curve, strict=True):
            along = float(np.dot(r.measured, r.predicted) / np.linalg.norm(r.predicted))
            print(
                f"| {g:.1f} | {along * 1e6:+.3f} | {r.flight_fraction:.2f} | {r.landings_per_cycle:.2f} "
                f"| {r.landing_height:+.2f} | {r.landing_spread_rad:.2f} |"
            )


if __name__ == "__main__":  # pragma: no cover
    main()
