"""Benchmark: exact squeeze-field equilibria vs a dense uniform scan at equal accuracy.

For random non-convex (star-shaped) polygons of 8, 32, 128 and 512 vertices (fixed seed),
times :func:`feedsim.chladni.equilibria.find_equilibria` (event intervals + root finding,
roots to 1e-13 rad) against the baseline a dense scan needs for the same 1e-6 rad accuracy:
the exact moment M(theta) evaluated on a uniform grid of 2e-6 rad over [0, pi) (the field's
period), roots at the midpoints of sign-change cells (error <= 1e-6 rad).  Both use the same
vectorised exact evaluator, so the ratio measures the algorithm, not the arithmetic.

The full scan has ~1.6 M grid points; where it would take longer than ``--budget`` seconds
the scan runs on the first fraction of [0, pi) that fits and its time is extrapolated
linearly (its cost is exactly proportional to the number of grid points); the output says so.
Inside the scanned window the scan's roots are compared with ours.

Usage: .venv/bin/python benchmarks/bench_squeeze_equilibria.py [--sizes 8 32 128 512] [--budget 20]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from _timing import best_of  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

from feedsim.chladni.equilibria import dense_scan, find_equilibria
from feedsim.chladni.geometry import part_edges
from feedsim.planar import make_part

ACCURACY = 1e-6  # rad, both methods
STEP = 2 * ACCURACY  # grid step whose cell midpoints are within ACCURACY of the root


def random_polygon(n: int, rng: np.random.Generator) -> np.ndarray:
    """Star-shaped, non-convex polygon with ``n`` vertices, radius 0.008..0.02 m."""
    ang = np.sort(rng.uniform(0.0, 2 * math.pi, n))
    r = rng.uniform(0.4, 1.0, n) * 0.02
    return np.c_[r * np.cos(ang), r * np.sin(ang)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[8, 32, 128, 512])
    ap.add_argument("--budget", type=float, default=20.0, help="seconds allowed per dense scan (default 20)")
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    print(f"dense-scan baseline: uniform grid of {STEP:g} rad on [0, pi) (accuracy {ACCURACY:g} rad)")
    print(f"{'n':>5} {'equilibria':>10} {'exact s':>9} {'scan s':>10} {'scanned':>8} {'ratio':>8} {'max |dtheta|':>12}")
    for n in args.sizes:
        edges = part_edges(make_part(f"random{n}", random_polygon(n, rng).tolist()))
        find_equilibria(edges)  # warm-up
        t_exact, eq = best_of(lambda e=edges: find_equilibria(e), 3)
        # time a small probe to size the scan window within the budget
        probe = 20000
        t0 = time.perf_counter()
        dense_scan(edges, STEP, lo=0.0, hi=probe * STEP)
        per_point = (time.perf_counter() - t0) / probe
        total_points = math.pi / STEP
        frac = min(1.0, args.budget / (per_point * total_points))
        hi = frac * math.pi
        t0 = time.perf_counter()
        roots, _ = dense_scan(edges, STEP, lo=0.0, hi=hi, chunk=16384)
        t_scan = (time.perf_counter() - t0) / frac
        ours = eq.all[eq.all < hi]
        ours = ours[(ours > STEP) & (ours < hi - STEP)]
        roots = roots[(roots > STEP) & (roots < hi - STEP)]
        if roots.size == ours.size and roots.size:
            dev = float(np.max(np.abs(np.sort(roots) - np.sort(ours))))
            agree = f"{dev:12.2e}"
        elif roots.size == ours.size:
            agree = f"{'(none)':>12}"
        else:
            agree = f"{'COUNT ' + str(roots.size) + '/' + str(ours.size):>12}"
        label = "100%" if frac >= 1.0 else f"{100 * frac:.1f}%*"
        print(f"{n:5d} {eq.all.size:10d} {t_exact:9.4f} {t_scan:10.2f} {label:>8} {t_scan / t_exact:8.0f} {agree}")
    print("* scan run on that fraction of [0, pi) and its time extrapolated linearly to the whole period")
    print("ratio = dense-scan time / exact time (same run, same machine); max |dtheta| = largest difference")
    print("between the scan's roots and ours inside the scanned window (should be <= 1e-6 rad)")


if __name__ == "__main__":
    main()
