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

Dynamic trap choice (``hopping.robust_dynamic``): its time on built-in parts.  Crossings: seeded
``bowl-trap`` crossings (``vtrap check --sim``, the sweep engine) of a trap from every pose with 1 and
with 2 worker processes (both cores): crossings per second of wall time, their ratio, and how many met
the quasi-static prediction.  ``--validate PART ...``: the full validation, 20 crossings per pose of the
part's dynamic trap on 2 workers, per-pose fate counts (several minutes per part).

``--cli N`` (default 100; 0 skips): the command users run, ``vtrap design`` on the random N-vertex part
with its defaults (0.25-degree grid, dynamic_trap), with ``--dynamic-alphas 0``, and the bare design on
the same grid: wall and CPU seconds, their ratio to the 10 s goal, and the load.

Usage: .venv/bin/python benchmarks/bench_vtrap.py [--cli 100] [--sizes 8 16 32 64 100 200] [--crossings 2]
[--dynamic box wedge] [--validate wedge tetrahedron]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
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
    # brute baseline: shapely placement sweep, 0.5 degree beta grid.  A sweep stops at the first unsafe
    # placement, so the cost per trap varies by orders of magnitude: sample at least 8 traps and 1 s.
    kb = 0
    t0 = time.perf_counter()
    while kb < 8 or time.perf_counter() - t0 < 1.0:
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


GOAL_S = 10.0  # docs/bowl.md: a 100-vertex part designed in <= 10 s


def bench_cli_defaults(n: int = 100) -> dict:
    """``feedsim vtrap design rand<n>.stl --json`` with every default (0.25-degree grid, Sigma's bound,
    robust_trap, dynamic_trap over 18 + 18 alphas), and the bare ``traps.design`` on the same grid:
    wall and CPU seconds of each, in this process (imports excluded: the first is warmed)."""
    import contextlib
    import io
    import tempfile

    from feedsim.cli import main as cli_main

    part = random_part(n)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"rand{n}.stl"
        part.mesh.export(path)
        out = {}
        for label, extra in (("cli_no_dynamic", ["--dynamic-alphas", "0"]), ("cli_defaults", [])):
            t0, c0 = time.perf_counter(), time.process_time()
            with contextlib.redirect_stdout(io.StringIO()):
                rc = cli_main(["vtrap", "design", str(path), "--json", *extra])
            out[label] = (time.perf_counter() - t0, time.process_time() - c0, rc)
    poses = track_poses(part)
    t0, c0 = time.perf_counter(), time.process_time()
    traps.design(poses, W, A_RANGE, B_RANGE, alpha_step_rad=np.deg2rad(0.25))
    out["bare_design"] = (time.perf_counter() - t0, time.process_time() - c0, 0)
    return out


def bench_dynamic(part_name: str) -> dict:
    """Time of the dynamic trap choice (:func:`feedsim.bowl.hopping.robust_dynamic`) on a built-in part."""
    from feedsim.bowl import conveying, hopping
    from feedsim.bowl.track import TRACK
    from feedsim.parts3d.library import load_part3d

    part = load_part3d(part_name)
    poses = track_poses(part)
    d = traps.design(poses, W, A_RANGE, B_RANGE, alpha_step_rad=STEP)
    a_g, f_hz, ang = hopping.TRAP_DRIVE
    v = float(conveying.steady_state(a_g, f_hz, ang, TRACK.slope_rad, TRACK.mu).speed_m_s)
    t0, c0 = time.perf_counter(), time.process_time()
    r = hopping.robust_dynamic(
        d, part, speed_m_s=v, drive=hopping.TRAP_DRIVE, slope_rad=TRACK.slope_rad, tilt_rad=TRACK.tilt_rad
    )
    return {
        "part": part_name,
        "poses": len(poses),
        "wall_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - c0,
        "trap": None if r is None else (r.alpha, r.beta, r.pose, r.candidates, r.reliable, r.unreliable),
    }


def bench_crossings(runs_per_pose: int, workers: int, part: str, alpha: float, beta: float, out: Path) -> dict:
    """``vtrap check --sim`` (the bowl-trap scenario through the sweep engine) with ``workers`` processes."""
    from feedsim.cli.vtrap import sim_counts
    from feedsim.parts3d.library import load_part3d

    poses = track_poses(load_part3d(part))
    pred = {r["id"]: ("passed" if r["passes"] else "rejected") for r in traps.check(poses, W, alpha, beta)}
    t0 = time.perf_counter()
    counts = sim_counts(part, len(poses), alpha, beta, runs=runs_per_pose, workers=workers, out=out)
    wall = time.perf_counter() - t0
    sweep = counts.pop("sweep")
    n = sweep["runs"]
    agree = sum(c[pred[pid]] for pid, c in counts.items())
    return {"crossings": n, "wall_s": wall, "crossings_per_s": n / wall, "agree": agree, "counts": counts}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[8, 16, 32, 64, 100, 200])
    ap.add_argument("--prisms", type=int, nargs="*", default=[16, 50, 100, 200])
    ap.add_argument("--crossings", type=int, default=2, help="runs per pose of the crossing throughput (0: skip)")
    ap.add_argument("--cross-part", default="box")
    # the box's designed trap on the model's 1-degree track (vtrap design box: dynamic_trap)
    ap.add_argument("--cross-trap", type=float, nargs=2, default=[0.6370, 2.6084], metavar=("ALPHA", "BETA"))
    ap.add_argument("--dynamic", nargs="*", default=["box", "wedge"], help="parts to time the dynamic choice on")
    ap.add_argument("--validate", nargs="*", default=[], help="parts: 20 crossings per pose of the dynamic trap")
    ap.add_argument("--cli", type=int, default=100, help="vertices of the part timed through vtrap design (0: skip)")
    args = ap.parse_args()
    if args.cli:
        load0 = os.getloadavg()[0]
        r = bench_cli_defaults(args.cli)
        load1 = os.getloadavg()[0]
        print(f"vtrap design on the random {args.cli}-vertex part (load average {load0:.1f} -> {load1:.1f}):")
        for label in ("bare_design", "cli_no_dynamic", "cli_defaults"):
            wall, cpu, rc = r[label]
            print(
                f"  {label:15s} {wall:6.1f} s wall {cpu:6.1f} s CPU  CPU / {GOAL_S:g} s goal {cpu / GOAL_S:5.2f}"
                + (f"  (exit {rc})" if rc else "")
            )
        print(f"  defaults / bare design (CPU): {r['cli_defaults'][1] / r['bare_design'][1]:.2f}x")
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
    print("dynamic trap choice (robust_dynamic: 18 + 18 alphas x 4 betas, both C projections)")
    for name in args.dynamic:
        r = bench_dynamic(name)
        print(
            f"  {name:12s} {r['poses']:3d} poses  {r['wall_s']:6.1f} s wall  {r['cpu_s']:6.1f} s CPU  trap {r['trap']}"
        )
    if args.crossings:
        import tempfile

        part, (alpha, beta) = args.cross_part, args.cross_trap
        res = {}
        for workers in (1, 2):
            with tempfile.TemporaryDirectory() as tmp:
                res[workers] = bench_crossings(args.crossings, workers, part, alpha, beta, Path(tmp) / "s.parquet")
            c = res[workers]
            print(
                f"trap validation ({part}, T({alpha:g}, {beta:g}), sweep engine, {workers} worker(s)): "
                f"{c['crossings']} crossings in {c['wall_s']:.1f} s = {c['crossings_per_s']:.2f} crossings/s; "
                f"{c['agree']}/{c['crossings']} met the quasi-static prediction"
            )
        print(
            f"  2 workers / 1 worker: {res[2]['crossings_per_s'] / res[1]['crossings_per_s']:.2f}x "
            f"(on {os.cpu_count()} CPUs; load average {os.getloadavg()[0]:.1f})"
        )
    if args.validate:
        import tempfile

        from feedsim.cli.vtrap import sim_counts

        for name in args.validate:
            r = bench_dynamic(name)
            alpha, beta, fed = r["trap"][:3]
            n = r["poses"]
            t0 = time.perf_counter()
            with tempfile.TemporaryDirectory() as tmp:
                counts = sim_counts(name, n, alpha, beta, runs=20, workers=2, out=Path(tmp) / "v.parquet")
            wall = time.perf_counter() - t0
            counts.pop("sweep")
            print(f"validation {name} T({alpha:.4f}, {beta:.4f}) fed pose {fed}: {20 * n} crossings in {wall:.0f} s")
            for pid in sorted(counts):
                print(f"  pose {pid}: {counts[pid]}")
    print(f"load average (1, 5, 15 min): {os.getloadavg()}")


if __name__ == "__main__":
    main()
