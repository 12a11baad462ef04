"""Benchmark: modal-field evaluation (goal >= 1e6 points/s) and the Rayleigh-Ritz solve.

Evaluates the averaged force field f = -kappa nu grad|W|^2 of set-up 1 at 60 Hz (12 x 12 beam
functions, all 144 modes in the damped sum) at N random points of the plate (fixed seed) by:

- ``table``: :meth:`ModalField.force_density` - bilinear interpolation of the 1 mm field table
  (the path the quadrature, the plant and the planners use);
- ``hermite``: :meth:`ForcedResponse.grad_squared_amplitude` - cubic-Hermite tables of the beam
  functions, W = sum_i X_i(x) Z_i(y) per point (no 2-D table);
- ``closed form``: the same with the beam functions in closed form (vectorised;
  :meth:`ModalField.force_density_exact`, the reference for the errors printed);
- baseline ``per point``: one point at a time through the closed-form path (a Python loop), timed
  on a subset and reported per point.

All timings are the best of ``--repeats``; the accuracy of each fast path against the closed form
is printed beside its rate.  Also times building the modes (basis 12 and 16, both set-ups).

Averaged-field gauge (``feedsim.chladni.gauge_survey``): the 15 gauge points of set-up 1 at 60 Hz,
3 s of vibration each at 0.1 ms steps, run as one batched ``mujoco.rollout`` call (threads) against
the baseline of one rollout call per point; prints the measured survey figures (largest angle error
against -grad W^2, magnitude exponent) beside the timing.  ``--skip-gauge`` leaves it out.

Usage: .venv/bin/python benchmarks/bench_chladni_modes.py [--points 1000000] [--repeats 3] [--skip-gauge]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
from _timing import best_of  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

from feedsim.chladni.modal_field import modal_field
from feedsim.chladni.plate import DEFAULT_PLATE
from feedsim.chladni.plate_modes import plate_modes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline-points", type=int, default=2000)
    ap.add_argument("--skip-gauge", action="store_true")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()}")

    for setup in (1, 2):
        for n in (12, 16):
            plate_modes.cache_clear()
            t, m = best_of(lambda s=setup, n=n: plate_modes(s, DEFAULT_PLATE, n), 1)
            print(f"Rayleigh-Ritz set-up {setup}, {n} x {n} beam functions: {t * 1e3:8.1f} ms ({m.count} modes)")

    field = modal_field(1, 60.0)
    resp = field.response
    rng = np.random.default_rng(0)
    pts = np.column_stack(
        [rng.uniform(0, DEFAULT_PLATE.length_m, args.points), rng.uniform(0, DEFAULT_PLATE.width_m, args.points)]
    )
    field.force_density(pts[:10])  # build the table once (timed separately below)
    ref_n = min(args.points, 200_000)
    ref = field.force_density_exact(pts[:ref_n])
    scale = float(np.abs(ref).max())

    def closed_form(p):
        w, wx, wy = resp.amplitude_and_gradient(p, exact=True)
        g = np.stack([2 * (w.conj() * wx).real, 2 * (w.conj() * wy).real], axis=1)
        return -field.kappa * resp.freq_hz * g

    rows = []
    t_tab, out_tab = best_of(lambda: field.force_density(pts), args.repeats)
    rows.append(("table (1 mm, bilinear)", args.points / t_tab, float(np.abs(out_tab[:ref_n] - ref).max()) / scale))
    n_h = min(args.points, 200_000)

    def hermite(p):
        return -field.kappa * resp.freq_hz * resp.grad_squared_amplitude(p)

    t_her, out_her = best_of(lambda: hermite(pts[:n_h]), args.repeats)
    rows.append(("hermite (1-D tables)", n_h / t_her, float(np.abs(out_her[:ref_n] - ref[:n_h]).max()) / scale))
    n_cf = min(args.points, 200_000)
    t_cf, out_cf = best_of(lambda: closed_form(pts[:n_cf]), args.repeats)
    rows.append(("closed form (vectorised)", n_cf / t_cf, float(np.abs(out_cf[:ref_n] - ref[:n_cf]).max()) / scale))
    nb = args.baseline_points
    t_pp, _ = best_of(lambda: [closed_form(pts[i : i + 1]) for i in range(nb)], 1)
    base = nb / t_pp
    print(
        f"\nfield of set-up 1 at 60 Hz ({resp.modes.count} modes), {args.points} random points, best of {args.repeats}"
    )
    print(f"{'path':28s} {'points/s':>12s} {'x per-point':>12s} {'max error / peak':>17s}")
    for name, rate, err in rows:
        print(f"{name:28s} {rate:12.3e} {rate / base:12.1f} {err:17.2e}")
    print(f"{'baseline: per point (loop)':28s} {base:12.3e} {1.0:12.1f} {'(reference)':>17s}")
    goal = rows[0][1] >= 1e6
    print(f"\ngoal >= 1e6 points/s on the table path: {'met' if goal else 'NOT met'} ({rows[0][1]:.3e})")
    t0 = time.perf_counter()
    fresh = modal_field(1, 100.0)
    fresh.force_density(pts[:1])
    print(f"building one field (response + 501 x 401 table): {(time.perf_counter() - t0) * 1e3:.1f} ms")
    if not args.skip_gauge:
        bench_gauge(min(args.repeats, 2))


def bench_gauge(repeats: int) -> None:
    """The gauge survey batched against one rollout per point (the same 15 points, the same plant)."""
    from feedsim.chladni import gauge_survey as gs
    from feedsim.chladni.gauge_plant import GaugePlant

    plant = GaugePlant.build()
    goal = [c for c in gs.candidates() if c.in_window and c.standing]
    steps = len(goal) * round(3.0 / plant.model.opt.timestep)
    t_batch, rows = best_of(lambda: gs.survey(goal, plant=plant), repeats)
    t_seq, rows_seq = best_of(lambda: [gs.survey([c], plant=plant)[0] for c in goal], 1)
    same = all(np.array_equal(a.result.measured, b.result.measured) for a, b in zip(rows, rows_seq, strict=True))
    errs = [math.degrees(r.result.angle_error_rad) for r in rows]
    fit = gs.magnitude_fit([r.result for r in rows])
    print(f"\naveraged-field gauge: {len(goal)} points x 3 s at 0.1 ms ({steps} steps), load {os.getloadavg()[0]:.1f}")
    print(
        f"{'batched (one mujoco.rollout)':28s} {t_batch:8.2f} s {steps / t_batch:12.3e} steps/s {t_seq / t_batch:6.2f}x"
    )
    print(f"{'baseline: one call per point':28s} {t_seq:8.2f} s {steps / t_seq:12.3e} steps/s {1.0:6.2f}x")
    print(f"batched and per-point results identical: {same}")
    print(
        f"survey: angle error vs -grad W^2 max {max(errs):.1f} deg, median {np.median(errs):.1f} deg "
        f"(goal <= {gs.ANGLE_GOAL_DEG:.0f}); |drift| ~ |grad W^2|^{fit.exponent:.2f}, "
        f"speed / |grad W^2| {fit.ratio_min:.1f} .. {fit.ratio_max:.1f} 1/s"
    )


if __name__ == "__main__":
    main()
