"""Benchmark: V-trap design time against hull vertices, and trap-validation crossings per second.

Design: random convex polytopes with 8..200 vertices on a 40 x 24 x 16 mm ellipsoid (fixed seed),
every track pose, Sigma sampled every 0.5 degrees of alpha over 20..160 degrees (beta 20..175),
critical betas to 1e-9 rad (:func:`feedsim.bowl.traps.design`, top-two pruning).  Baselines at the
same alpha samples, both timed on a sample of their unit of work and extrapolated linearly (their
cost is exactly proportional to the number of units; the output says so):

* ``grid``: the same exact trap test on a uniform beta grid fine enough for the same 1e-9 rad
  (spacing 2e-9 rad) for every pose: what our bisection replaces;
* ``brute``: a dense brute-force sweep as in the tests (shapely: C_i in the hull of the floor minus
  the trap, 1000 placements per trap) on a 0.5-degree beta grid for every pose (a far coarser beta
  resolution than ours).

Crossings: seeded MuJoCo crossings of the designed box trap from every pose, on a 2-process pool
(both cores); crossings per second of wall time, and the fraction that met the predicted fate.

Usage: .venv/bin/python benchmarks/bench_vtrap.py [--sizes 8 16 32 64 100 200] [--crossings 12]
"""

from __future__ import annotations

import argparse
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np
import trimesh

from feedsim.bowl import traps
from feedsim.bowl.poses import track_poses
from feedsim.parts3d.part import make_part

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "bowl"))
from vtrap_brute import trap_passes  # noqa: E402

W = 0.045
A_RANGE = (np.deg2rad(20.0), np.deg2rad(160.0))
B_RANGE = (np.deg2rad(20.0), np.deg2rad(175.0))
STEP = np.deg2rad(0.5)


def random_part(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    return make_part(f"rand{n}", trimesh.convex.convex_hull(u * np.array([0.02, 0.012, 0.008])))


def prism_part(n: int):
    """A prism on an irregular n/2-gon inscribed in a 20 mm circle: large floor features (the caps)."""
    nb = n // 2
    t = 2 * np.pi * (np.arange(nb) + 0.3 * np.sin(np.arange(nb))) / nb
    base = np.c_[0.02 * np.cos(t), 0.02 * np.sin(t)]
    pts = np.vstack([np.c_[base, np.zeros(nb)], np.c_[base, np.full(nb, 0.012)]])
    return make_part(f"prism{n}", trimesh.convex.convex_hull(pts))


def bench_design(n: int, kind: str = "random") -> dict:
    part = random_part(n) if kind == "random" else prism_part(n)
    t0 = time.perf_counter()
    poses = track_poses(part)
    t_poses = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.process_time()
    d = traps.design(poses, W, A_RANGE, B_RANGE, alpha_step_rad=STEP)
    t_design = time.perf_counter() - t0
    cpu_design = time.process_time() - c0
    preps = d.preps
    n_alpha = len(d.alphas)
    on = [p for p in preps if p.on_track]
    # grid baseline: per-evaluation cost of the exact trap test, times the evaluations it needs
    rng = np.random.default_rng(1)
    k = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 1.0:
        p = on[rng.integers(len(on))]
        a = float(rng.uniform(*A_RANGE))
        traps.trap_safe(p, a, float(rng.uniform(a, B_RANGE[1])))
        k += 1
    per_eval = (time.perf_counter() - t0) / k
    span = np.mean([B_RANGE[1] - a for a in d.alphas])
    grid_s = per_eval * n_alpha * len(on) * span / 2e-9
    # brute baseline: shapely placement sweep, 0.5 degree beta grid
    kb = 0
    t0 = time.perf_counter()
    while kb < 8:
        p = on[rng.integers(len(on))]
        a = float(rng.uniform(*A_RANGE))
        trap_passes(p.features.geometry(), p.c, a, float(rng.uniform(a, B_RANGE[1])), 1000)
        kb += 1
    per_brute = (time.perf_counter() - t0) / kb
    brute_s = per_brute * n_alpha * len(on) * span / STEP
    return {
        "vertices": len(part.mesh.vertices),
        "poses": len(poses),
        "floor_feature_vertices": sum(p.features.vertex_count() for p in poses),
        "poses_s": t_poses,
        "design_s": t_design,
        "design_cpu_s": cpu_design,
        "grid_s_extrapolated": grid_s,
        "brute_s_extrapolated": brute_s,
        "alphas": n_alpha,
        "fed_poses": sorted({s.pose for s in d.solutions}),
    }


def _crossing(args):
    from feedsim.bowl import plant as bp
    from feedsim.parts3d.library import load_part3d

    pose_id, seed, alpha, beta = args
    part = load_part3d("box")
    poses = track_poses(part)
    r = bp.cross_trap(part, poses[pose_id], bp.Trap(alpha, beta, 0.0), seed=seed)
    return pose_id, r["fate"], r["steps"]


def bench_crossings(n: int) -> dict:
    from feedsim.parts3d.library import load_part3d

    poses = track_poses(load_part3d("box"))
    alpha, beta = 1.0, 2.62
    pred = {r["id"]: ("passed" if r["passes"] else "rejected") for r in traps.check(poses, W, alpha, beta)}
    jobs = [(i % len(poses), i, alpha, beta) for i in range(n)]
    t0 = time.perf_counter()
    with Pool(2) as pool:
        out = pool.map(_crossing, jobs)
    wall = time.perf_counter() - t0
    agree = sum(fate == pred[pid] for pid, fate, _ in out)
    steps = sum(s for _, _, s in out)
    return {"crossings": n, "wall_s": wall, "crossings_per_s": n / wall, "agree": agree, "steps_per_s": steps / wall}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[8, 16, 32, 64, 100, 200])
    ap.add_argument("--prisms", type=int, nargs="*", default=[16, 50, 100, 200])
    ap.add_argument("--crossings", type=int, default=12)
    args = ap.parse_args()
    print("V-trap design (Sigma every 0.5 deg of alpha, critical betas to 1e-9 rad)")
    print(
        f"{'n':>4} {'poses':>5} {'sum n_i':>7} {'design s':>9} {'cpu s':>6} {'grid s*':>10} {'ratio':>9} "
        f"{'brute s*':>10} {'ratio':>8}"
    )
    rows = [("random", n) for n in args.sizes] + [("prism", n) for n in args.prisms]
    for kind, n in rows:
        r = bench_design(n, kind)
        print(
            f"{r['vertices']:4d} {r['poses']:5d} {r['floor_feature_vertices']:7d} {r['design_s'] + r['poses_s']:9.2f} "
            f"{r['design_cpu_s']:6.2f} "
            f"{r['grid_s_extrapolated']:10.3g} {r['grid_s_extrapolated'] / r['design_s']:9.3g} "
            f"{r['brute_s_extrapolated']:10.3g} {r['brute_s_extrapolated'] / r['design_s']:8.3g}",
            flush=True,
        )
    print("rows: random convex polytopes (triangular faces), then prisms on n/2-gons (cap features of n/2 vertices)")
    print("* extrapolated from timed samples (cost proportional to the number of trap tests)")
    print("  grid: same exact test on a 2e-9 rad beta grid (equal accuracy)")
    print("  brute: shapely hull test, 1000 placements per trap, 0.5 deg beta grid")
    if args.crossings:
        c = bench_crossings(args.crossings)
        print(
            f"trap validation (box, T(1.0, 2.62), 2 processes): {c['crossings']} crossings in {c['wall_s']:.1f} s = "
            f"{c['crossings_per_s']:.2f} crossings/s ({c['steps_per_s']:.0f} MuJoCo steps/s); "
            f"{c['agree']}/{c['crossings']} met the predicted fate"
        )


if __name__ == "__main__":
    main()
