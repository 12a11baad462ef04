"""Sweep engine: parallel efficiency, per-run overhead beyond the physics, Ray vs the local pool.

One run prints every figure and ratio:

1. ``feedsim sweep drop-test --seeds 0:N`` with 1 and with 2 local workers: wall time (pool
   start-up included) and steady-state throughput (runs/s between the first and the last
   row); parallel efficiency = throughput(2) / (2 x throughput(1)), goal >= 0.85.
2. Per-run overhead beyond the physics with the model compiled once per worker: the sweep's
   steady-state time per run (1 worker) against the time spent inside ``mujoco.mj_step`` for
   the same runs (measured in this process with a timing wrapper), goal <= 20 %; and, for
   contrast, the per-run time of ``feedsim run``'s path (setup compiled every run).
3. Ray (a local instance with 2 CPUs, joined by the sweep) vs the local pool with 2 workers on
   the same sweep: ratio of steady-state times; Ray's start-up time is reported on its own.

The load average is printed before and after: on a shared machine the 2-worker figures
measure the machine as much as the engine.
Usage: python benchmarks/bench_sweep.py [--runs 200] [--no-ray]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from feedsim.runner import SetupCache, run_scenario  # noqa: E402
from feedsim.validation import run_sweep  # noqa: E402


def timed_sweep(out: Path, runs: int, **kwargs) -> dict:
    """Run a sweep; wall time, time to the first row and steady-state seconds per run."""
    stamps: list[float] = []
    t0 = time.perf_counter()
    res = run_sweep(
        "drop-test", range(runs), out=out, progress=False, on_row=lambda r: stamps.append(time.perf_counter()), **kwargs
    )
    wall = time.perf_counter() - t0
    assert res.summary["runs"] == runs and res.summary["skipped"] == 0 and res.summary["errors"] == 0
    steady = (stamps[-1] - stamps[0]) / (len(stamps) - 1)
    return {
        "wall_s": wall,
        "first_row_s": stamps[0] - t0,
        "steady_s_per_run": steady,
        "summary": res.summary,
        "rows": res.rows,
    }


def physics_seconds(runs: int) -> tuple[float, float, int, dict[str, float]]:
    """Time inside mj_step, wall time, steps, and other timed parts, for ``runs`` drop-tests in this process.

    The setup is reused (as in a sweep worker).  Besides ``mj_step`` the wrappers time the two
    other fixed costs of a run in ``feedsim.sim``: a fresh ``MjData`` per run and the divergence
    check at every recorded frame.
    """
    import feedsim.sim.divergence as divergence

    spent = {"mj_step": 0.0, "MjData": 0.0, "divergence check": 0.0}
    steps = [0]
    real_step, real_data, real_check = mujoco.mj_step, mujoco.MjData, divergence.DivergenceMonitor.check

    def timed_step(m, d, nstep=1):
        t = time.perf_counter()
        real_step(m, d, nstep=nstep)
        spent["mj_step"] += time.perf_counter() - t
        steps[0] += nstep

    def timed_data(m):
        t = time.perf_counter()
        d = real_data(m)
        spent["MjData"] += time.perf_counter() - t
        return d

    def timed_check(self, m, d):
        t = time.perf_counter()
        real_check(self, m, d)
        spent["divergence check"] += time.perf_counter() - t

    cache = SetupCache()
    run_scenario("drop-test", seed=0, record=False, cache=cache)  # compile once, as a worker does
    mujoco.mj_step, mujoco.MjData, divergence.DivergenceMonitor.check = timed_step, timed_data, timed_check
    try:
        t0 = time.perf_counter()
        for seed in range(runs):
            run_scenario("drop-test", seed=seed, record=False, cache=cache)
        wall = time.perf_counter() - t0
    finally:
        mujoco.mj_step, mujoco.MjData, divergence.DivergenceMonitor.check = real_step, real_data, real_check
    return spent["mj_step"], wall, steps[0], spent


def fresh_seconds_per_run(runs: int) -> float:
    """``feedsim run``'s path: scene loaded and compiled for every run."""
    t0 = time.perf_counter()
    for seed in range(runs):
        run_scenario("drop-test", seed=seed, record=False)
    return (time.perf_counter() - t0) / runs


def strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def best(results: list[dict]) -> dict:
    """The repetition with the least steady-state time per run (least disturbed by other load)."""
    return min(results, key=lambda r: r["steady_s_per_run"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--reps", type=int, default=3, help="interleaved repetitions; the best of each is reported")
    ap.add_argument("--no-ray", action="store_true")
    args = ap.parse_args()
    n = args.runs
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; cores: {os.cpu_count()}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        timed_sweep(tmp / "warm.parquet", 4, workers=2)  # start the fork server (imports feedsim once)
        ones, twos, ones_b8, phys = [], [], [], []
        for rep in range(args.reps):  # interleaved, so slow phases of the machine hit every variant
            ones.append(timed_sweep(tmp / f"w1-{rep}.parquet", n, workers=1))
            twos.append(timed_sweep(tmp / f"w2-{rep}.parquet", n, workers=2))
            ones_b8.append(timed_sweep(tmp / f"w1b8-{rep}.parquet", n, workers=1, batch=8))
            phys.append(physics_seconds(n))
        one, two, one_b8 = best(ones), best(twos), best(ones_b8)
        assert strip(one["rows"]) == strip(two["rows"]) == strip(one_b8["rows"])
        eff = one["steady_s_per_run"] / (2 * two["steady_s_per_run"])
        eff_wall = one["wall_s"] / (2 * two["wall_s"])
        for label, r in (("1 worker ", one), ("2 workers", two)):
            print(
                f"sweep of {n} drop-tests, {label}: wall {r['wall_s']:.2f} s (first row after "
                f"{r['first_row_s']:.2f} s), steady {1e3 * r['steady_s_per_run']:.2f} ms/run"
            )
        print(
            f"parallel efficiency 2 vs 1 workers: {eff:.2f} steady state, {eff_wall:.2f} on wall time "
            f"incl. start-up (goal >= 0.85)"
        )
        print(
            f"1 worker, 8 runs per hand-over: steady {1e3 * one_b8['steady_s_per_run']:.2f} ms/run "
            f"({one_b8['steady_s_per_run'] / one['steady_s_per_run']:.2f}x one run per hand-over)"
        )

        phys_s, wall_inproc, steps, parts = min(phys, key=lambda t: t[1])
        per_phys = phys_s / n
        overhead = (one["steady_s_per_run"] - per_phys) / per_phys
        inproc_overhead = (wall_inproc / n - per_phys) / per_phys
        inner = sum(r["wall_time_s"] for r in one["rows"]) / n
        fresh = fresh_seconds_per_run(min(n, 50))
        print(
            f"physics (inside mj_step): {1e3 * per_phys:.2f} ms/run ({steps / n:.0f} steps/run); "
            f"in-process run with reused setup {1e3 * wall_inproc / n:.2f} ms/run "
            f"(overhead {100 * inproc_overhead:.0f} % of the physics, of which a fresh MjData "
            f"{1e3 * parts['MjData'] / n:.2f} ms, divergence checks {1e3 * parts['divergence check'] / n:.2f} ms)"
        )
        print(
            f"per-run overhead beyond physics, sweep with compile-once (1 worker): {100 * overhead:.0f} % "
            f"(goal <= 20 %)"
        )
        print(
            f"sweep engine alone: steady time per run vs the run's own wall time in the worker "
            f"({1e3 * inner:.2f} ms): +{100 * (one['steady_s_per_run'] / inner - 1):.0f} %"
        )
        print(
            f"feedsim run path (setup every run, in-process): {1e3 * fresh:.2f} ms/run = "
            f"{fresh / one['steady_s_per_run']:.1f}x the compile-once sweep's time per run"
        )

        if not args.no_ray:
            try:
                import ray
            except ImportError:
                print("ray: not installed (pip install 'feedsim[ray]'), skipped")
                return
            t0 = time.perf_counter()
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
            startup = time.perf_counter() - t0
            try:
                rays = [timed_sweep(tmp / f"ray-{rep}.parquet", n, executor="ray") for rep in range(args.reps)]
            finally:
                ray.shutdown()
            r = best(rays)
            assert strip(r["rows"]) == strip(two["rows"])
            print(f"ray start-up (ray.init, 2 CPUs): {startup:.2f} s")
            print(
                f"ray sweep of {n} (batches of {min(8, max(1, n // 16))}): wall {r['wall_s']:.2f} s "
                f"(first row after {r['first_row_s']:.2f} s), steady {1e3 * r['steady_s_per_run']:.2f} ms/run"
            )
            print(
                f"ray / local pool (2 workers): {r['steady_s_per_run'] / two['steady_s_per_run']:.2f} steady state, "
                f"{r['wall_s'] / two['wall_s']:.2f} on wall time (Ray start-up excluded)"
            )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
