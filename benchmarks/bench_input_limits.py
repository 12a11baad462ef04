"""Benchmark: the documented input size envelope (docs/cli.md, "Limits"), time and memory at the limits.

Each measurement runs in a fresh child process under an address-space cap (``RLIMIT_AS``), so
an unbounded regression fails the measurement instead of the machine.  Reported per row: wall
time and CPU time of the measured call (CPU time is the figure to trust on a shared machine),
and the peak resident memory the call added over the child's baseline after its imports
(``ru_maxrss`` high-water mark).  Ratios are to the goals of issue 9:

- a 10,000-vertex polygon validated in <= 1 s and <= 200 MB;
- a 300k-face mesh's stable poses in <= 10 s.

Baseline in the same run: trimesh's own ``compute_stable_poses`` (what feedsim called before)
on the largest mesh that finishes within ``--baseline-budget`` seconds, against feedsim's
vectorised version on the same mesh.

Usage: .venv/bin/python benchmarks/bench_input_limits.py [--quick] [--baseline-budget 60]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import textwrap

GOAL_POLY_S, GOAL_POLY_MB, GOAL_MESH_S = 1.0, 200.0, 10.0

CHILD = textwrap.dedent(
    """
    import json, math, os, resource, sys, time
    import numpy as np
    os.environ.setdefault("MUJOCO_GL", "egl")
    import trimesh
    from feedsim.planar.loader import load_part_file
    from feedsim.parts3d import load_part3d
    from feedsim.parts3d.stable import stable_poses

    kind, n, workdir = sys.argv[1], int(sys.argv[2]), sys.argv[3]

    def circle(n, cross=False):
        v = [[0.02 * math.cos(2 * math.pi * i / n), 0.02 * math.sin(2 * math.pi * i / n)] for i in range(n)]
        if cross:
            v[n // 2], v[n // 2 + 1] = v[n // 2 + 1], v[n // 2]
        path = os.path.join(workdir, f"poly{n}{'x' if cross else ''}.json")
        with open(path, "w") as fh:
            json.dump({"vertices": v}, fh)
        return path

    def mesh_file(n):
        if kind.startswith("ico"):
            m = trimesh.creation.icosphere(subdivisions=n, radius=0.02)
        else:
            m = trimesh.creation.cylinder(radius=0.05, height=0.03, sections=n)
        path = os.path.join(workdir, f"{kind}{n}.stl")
        m.export(path)
        return path

    out = {}
    if kind in ("poly", "polycross"):
        path = circle(n, cross=kind == "polycross")
        call = lambda: load_part_file(path)
    elif kind == "squeeze":
        from feedsim.chladni import models
        part = load_part_file(circle(n))
        call = lambda: models.equilibria(part, "field")
    elif kind in ("ico", "cyl", "ico-trimesh", "cyl-trimesh"):
        path = mesh_file(n)
        if kind.endswith("trimesh"):
            part = load_part3d(path)
            call = lambda: part.mesh.compute_stable_poses(center_mass=part.com, sigma=0.0, n_samples=1)
        else:
            def call():
                part = load_part3d(path)
                return part, stable_poses(part)
    else:
        raise SystemExit(f"unknown kind {kind}")
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    c0, t0 = time.process_time(), time.perf_counter()
    error = None
    try:
        result = call()
    except Exception as exc:
        from feedsim.errors import InputError
        if not (kind == "polycross" and isinstance(exc, InputError)):
            error = f"{type(exc).__name__}: {exc}"
        result = None
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if kind == "polycross":
        size = "refused, crossing located" if error is None else None
    elif kind == "poly" or result is None:
        size = n
    elif kind == "squeeze":
        size = len(result.stable)
    elif kind.endswith("trimesh"):
        size = len(result[1])
    else:
        size = len(result[1])
    faces = len(trimesh.load(path).faces) if kind in ("ico", "cyl", "ico-trimesh", "cyl-trimesh") else None
    print(json.dumps({"wall_s": wall, "cpu_s": cpu, "added_mb": (peak - base) / 1024, "peak_mb": peak / 1024,
                      "result": size, "faces": faces, "error": error}))
    """
)


def measure(kind: str, n: int, workdir: str, *, memory_mb: int = 4000, timeout_s: float = 300) -> dict:
    """Run one measurement in a capped child; returns its figures (``error`` set on failure)."""
    import resource

    def cap() -> None:
        limit = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    try:
        r = subprocess.run(
            [sys.executable, "-c", CHILD, kind, str(n), workdir],
            capture_output=True, text=True, timeout=timeout_s, preexec_fn=cap,
        )
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout_s:g} s"}
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
    if r.returncode != 0 or not lines:
        tail = (r.stderr.strip().splitlines() or ["?"])[-1]
        return {"error": f"exit {r.returncode}: {tail}"}
    return json.loads(lines[-1])


def row(label: str, m: dict, goal_s: float | None = None, goal_mb: float | None = None) -> None:
    if m.get("error"):
        print(f"{label:<52} {m['error']}")
        return
    ratio_s = f"{m['wall_s'] / goal_s:6.2f}x" if goal_s else "      -"
    ratio_c = f"{m['cpu_s'] / goal_s:6.2f}x" if goal_s else "      -"
    ratio_m = f"{m['added_mb'] / goal_mb:6.2f}x" if goal_mb else "      -"
    extra = f"faces {m['faces']}, " if m.get("faces") else ""
    print(f"{label:<52} {m['wall_s']:8.2f} {m['cpu_s']:8.2f} {m['added_mb']:9.0f} {ratio_s} {ratio_c} {ratio_m}  "
          f"{extra}result {m['result']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the rows at the largest sizes")
    ap.add_argument("--baseline-budget", type=float, default=60.0, help="seconds for trimesh's baseline")
    args = ap.parse_args()
    import tempfile

    from feedsim.parts3d.limits import MAX_FACES
    from feedsim.planar.limits import MAX_VERTICES, SQUEEZE_MAX_VERTICES

    with tempfile.TemporaryDirectory() as work:
        print(f"{'measurement':<52} {'wall s':>8} {'cpu s':>8} {'added MB':>9} {'t/goal':>7} {'cpu/goal':>7} "
              f"{'MB/goal':>7}")
        print("-- planar part validation (feedsim parts, every loader); goal <= 1 s, <= 200 MB at 10,000 vertices")
        for n in (10_000,) if args.quick else (10_000, MAX_VERTICES):
            row(f"circle, {n} vertices (simple)", measure("poly", n, work), GOAL_POLY_S, GOAL_POLY_MB)
            row(f"circle, {n} vertices (one crossing located)", measure("polycross", n, work), GOAL_POLY_S,
                GOAL_POLY_MB)
        print(f"-- squeeze equilibria at its limit ({SQUEEZE_MAX_VERTICES} vertices) and below")
        for n in (64, 128) if args.quick else (64, 128, SQUEEZE_MAX_VERTICES):
            row(f"circle, {n} vertices: equilibria (result: stable count)", measure("squeeze", n, work))
        print(f"-- mesh load + stable poses; goal <= 10 s at 300k faces; limit {MAX_FACES} faces")
        sizes = [("ico", 5), ("ico", 6)] if args.quick else [("ico", 5), ("ico", 6), ("ico", 7), ("cyl", 100_000)]
        for kind, n in sizes:
            row(f"{'icosphere' if kind == 'ico' else 'cylinder'} ({kind} {n}): load + stable poses",
                measure(kind, n, work), GOAL_MESH_S)
        print("-- baseline: trimesh.compute_stable_poses (feedsim before) vs feedsim, same mesh")
        for sub in (4, 5):
            ours = measure("ico", sub, work)
            theirs = measure("ico-trimesh", sub, work, timeout_s=args.baseline_budget)
            row(f"icosphere {sub}: feedsim (load + poses)", ours)
            row(f"icosphere {sub}: trimesh compute_stable_poses only", theirs)
            if not theirs.get("error") and not ours.get("error"):
                print(f"{'':<52} trimesh / feedsim wall time: {theirs['wall_s'] / ours['wall_s']:.1f}x")


if __name__ == "__main__":
    main()
