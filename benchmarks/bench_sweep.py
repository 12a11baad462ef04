"""Sweep engine: parallel efficiency, per-run overhead beyond the physics, Ray vs the local pool.

One run prints every figure and ratio (best of ``--reps`` interleaved repetitions each):

1. ``feedsim sweep drop-test --seeds 0:N`` with 1 and with 2 local workers: wall time (pool
   start-up included) and steady-state time per run (from the end of the first hand-over to the
   last row, over the runs finished in between); parallel efficiency =
   steady(1) / (2 x steady(2)), goal >= 0.85.
2. Per-run overhead beyond the physics with the model compiled once per worker, goal <= 20 %:

   - *physics* = the bare ``mj_step`` loop the run needs.  For every seed the run's release
     state and step count are taken from an in-process run, and the same steps are replayed
     from a reset ``MjData`` as one ``mujoco.mj_step(model, data, nstep)`` call, timed alone.
     The replay must end in the run's final ``qpos`` bit for bit, so it is exactly the run's
     physics and nothing else: no recorded frames, no divergence checks, no Python between
     steps, no start-up ``mj_forward``.
   - *worker wall per run* = the 1-worker sweep's steady-state time per run: everything the
     worker spends on a run (physics, frames, divergence checks, the scenario's own code, the
     row, the hand-over), measured where the rows arrive.
   - overhead = (worker wall per run - physics) / physics.

   In-process figures (the worker's loop without the pool) split it: the loop's wall and CPU
   time per run, and the fixed cost of a run without steps (``max_time_s=0``); the rest is per
   recorded frame.  CPU times (``time.process_time``) are steadier than wall times on a loaded
   machine.  For contrast: ``feedsim run``'s path (setup compiled every run).
3. Ray (a local instance with 2 CPUs, joined by the sweep) vs the local pool with 2 workers on
   the same sweep: ratio of steady-state times; Ray's start-up time is reported on its own.

The load average is printed before and after: on a shared machine the figures measure the
machine as much as the engine; compare only ratios from one run of this script.
Usage: python benchmarks/bench_sweep.py [--runs 200] [--reps 3] [--no-ray]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from feedsim.registry import get_scenario  # noqa: E402
from feedsim.runner import run_scenario  # noqa: E402
from feedsim.sim.simulation import Simulation  # noqa: E402
from feedsim.validation import run_sweep  # noqa: E402
from feedsim.validation.worker import Task, run_task  # noqa: E402

SCENARIO = "drop-test"


def steady_s_per_run(stamps: list[float]) -> float:
    """Seconds per run between the end of the first hand-over and the last row.

    Rows of one hand-over arrive together (within a millisecond); the runs finished after the
    first burst are counted, so batches of several runs are timed as fairly as single runs.
    """
    j = 0
    while j + 1 < len(stamps) and stamps[j + 1] - stamps[j] < 1e-3:
        j += 1
    if j + 1 >= len(stamps):
        raise ValueError("need rows after the first hand-over")
    return (stamps[-1] - stamps[j]) / (len(stamps) - 1 - j)


def descendants_cpu_s() -> float | None:
    """CPU seconds (user + system, all threads) used so far by this process's descendants.

    Read from ``/proc/<pid>/stat`` (Linux; clock ticks, so 10 ms resolution at 100 Hz): the
    local pool's workers and its fork server.  None where ``/proc`` is not there.
    """
    try:
        tick = os.sysconf("SC_CLK_TCK")
        parent, cpu = {}, {}
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parent[int(entry)] = int(fields[1])
            cpu[int(entry)] = (int(fields[11]) + int(fields[12])) / tick
    except (OSError, ValueError, IndexError):
        return None
    me, total = os.getpid(), 0.0
    for pid in cpu:
        p = parent.get(pid)
        while p is not None and p not in (0, 1, me):
            p = parent.get(p)
        if p == me:
            total += cpu[pid]
    return total


def timed_sweep(out: Path, runs: int, **kwargs) -> dict:
    """Run a sweep; wall time, time to the first row, steady-state seconds per run and, for the
    local pool, the workers' CPU seconds per run over the same window."""
    stamps: list[float] = []
    cpu: list[float | None] = []

    def on_row(_row) -> None:
        stamps.append(time.perf_counter())
        if len(stamps) == 1 or len(stamps) == runs:  # the window's ends (see steady_s_per_run)
            cpu.append(descendants_cpu_s())

    t0 = time.perf_counter()
    res = run_sweep(SCENARIO, range(runs), out=out, progress=False, on_row=on_row, **kwargs)
    wall = time.perf_counter() - t0
    assert res.summary["runs"] == runs and res.summary["skipped"] == 0 and res.summary["errors"] == 0
    j = 0
    while j + 1 < len(stamps) and stamps[j + 1] - stamps[j] < 1e-3:
        j += 1
    worker_cpu = None if None in cpu else (cpu[1] - cpu[0]) / (runs - 1 - j)
    return {
        "wall_s": wall,
        "first_row_s": stamps[0] - t0,
        "steady_s_per_run": steady_s_per_run(stamps),
        "worker_cpu_s_per_run": worker_cpu,
        "summary": res.summary,
        "rows": res.rows,
    }


def tasks_for(runs: int, overrides: dict[str, str] | None = None) -> list[Task]:
    overrides = dict(overrides or {})
    params = get_scenario(SCENARIO).resolve(overrides).as_dict()
    return [Task(SCENARIO, seed, overrides, params) for seed in range(runs)]


def capture_runs(runs: int) -> list[tuple]:
    """(model, qpos0, steps, final qpos) of every run, from the worker's own code in this process."""
    captured: list[tuple] = []
    real_run = Simulation.run

    def recording_run(self, *args, **kwargs):
        q0 = self.model.qpos0.copy()  # the run's release pose (drop-test writes it before simulate)
        steps0 = self._steps
        out = real_run(self, *args, **kwargs)
        captured.append((self.model, q0, self._steps - steps0, self.data.qpos.copy()))
        return out

    Simulation.run = recording_run
    try:
        for task in tasks_for(runs):
            run_task(task)
    finally:
        Simulation.run = real_run
    assert len(captured) == runs
    return captured


def bare_physics(captured: list[tuple]) -> tuple[float, float, int]:
    """Wall and CPU seconds per run of the bare ``mj_step`` replay of every run, and steps per run."""
    model = captured[0][0]
    data = mujoco.MjData(model)
    wall = cpu = 0.0
    saved = model.qpos0.copy()
    try:
        for m, q0, steps, q_end in captured:
            assert m is model
            model.qpos0[:] = q0
            mujoco.mj_resetData(model, data)
            c, t = time.process_time(), time.perf_counter()
            mujoco.mj_step(model, data, nstep=steps)
            wall += time.perf_counter() - t
            cpu += time.process_time() - c
            assert np.array_equal(data.qpos, q_end), "the replay is not the run's trajectory"
    finally:
        model.qpos0[:] = saved
    n = len(captured)
    return wall / n, cpu / n, sum(c[2] for c in captured) // n


def in_process(tasks: list[Task]) -> tuple[float, float]:
    """Wall and CPU seconds per run of the worker's loop (``run_task``) in this process."""
    c, t = time.process_time(), time.perf_counter()
    for task in tasks:
        run_task(task)
    return (time.perf_counter() - t) / len(tasks), (time.process_time() - c) / len(tasks)


def fresh_seconds_per_run(runs: int) -> float:
    """``feedsim run``'s path: scene loaded and compiled for every run."""
    t0 = time.perf_counter()
    for seed in range(runs):
        run_scenario(SCENARIO, seed=seed, record=False)
    return (time.perf_counter() - t0) / runs


def strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def best(results: list[dict]) -> dict:
    """The repetition with the least steady-state time per run (least disturbed by other load)."""
    return min(results, key=lambda r: r["steady_s_per_run"])


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--reps", type=int, default=3, help="interleaved repetitions; the best of each is reported")
    ap.add_argument("--no-ray", action="store_true")
    args = ap.parse_args()
    n = args.runs
    print(f"load average before: {load()}; cores: {os.cpu_count()}")
    tasks = tasks_for(n)
    no_steps = tasks_for(min(n, 50), {"max_time_s": "0"})
    in_process(tasks[:4])  # compile once, as a worker does
    captured = capture_runs(n)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        timed_sweep(tmp / "warm.parquet", 4, workers=2)  # start the fork server (imports feedsim once)
        ones, twos, ones_b1, phys, inproc, fixed = [], [], [], [], [], []
        for rep in range(args.reps):  # interleaved, so slow phases of the machine hit every variant
            ones.append(timed_sweep(tmp / f"w1-{rep}.parquet", n, workers=1))
            phys.append(bare_physics(captured))
            twos.append(timed_sweep(tmp / f"w2-{rep}.parquet", n, workers=2))
            inproc.append(in_process(tasks))
            ones_b1.append(timed_sweep(tmp / f"w1b1-{rep}.parquet", n, workers=1, batch=1))
            fixed.append(in_process(no_steps))
        one, two, one_b1 = best(ones), best(twos), best(ones_b1)
        assert strip(one["rows"]) == strip(two["rows"]) == strip(one_b1["rows"])
        phys_wall, phys_cpu = min(p[0] for p in phys), min(p[1] for p in phys)
        steps = phys[0][2]
        ip_wall, ip_cpu = min(p[0] for p in inproc), min(p[1] for p in inproc)
        fx_wall, fx_cpu = min(p[0] for p in fixed), min(p[1] for p in fixed)

        eff = one["steady_s_per_run"] / (2 * two["steady_s_per_run"])
        eff_wall = one["wall_s"] / (2 * two["wall_s"])
        for label, r in (("1 worker ", one), ("2 workers", two)):
            print(
                f"sweep of {n} drop-tests, {label}: wall {r['wall_s']:.2f} s (first row after "
                f"{r['first_row_s']:.2f} s), steady {1e3 * r['steady_s_per_run']:.3f} ms/run"
            )
        print(
            f"parallel efficiency 2 vs 1 workers: {eff:.2f} steady state, {eff_wall:.2f} on wall time "
            f"incl. start-up (goal >= 0.85)"
        )
        print(
            f"1 worker, one run per hand-over (batch=1): steady {1e3 * one_b1['steady_s_per_run']:.3f} ms/run "
            f"({one_b1['steady_s_per_run'] / one['steady_s_per_run']:.2f}x the default adaptive hand-overs)"
        )
        per_phys = phys_wall
        overhead = (one["steady_s_per_run"] - per_phys) / per_phys
        print(
            f"physics (bare mj_step replay of each run, {steps} steps/run, bit-identical end state): "
            f"{1e3 * phys_wall:.3f} ms/run wall, {1e3 * phys_cpu:.3f} ms/run CPU"
        )
        print(
            f"per-run overhead beyond physics, sweep with compile-once (1 worker): {100 * overhead:.0f} % "
            f"(worker wall {1e3 * one['steady_s_per_run']:.3f} ms/run vs physics {1e3 * per_phys:.3f}; goal <= 20 %)"
        )
        cpu_ones = [r["worker_cpu_s_per_run"] for r in ones if r["worker_cpu_s_per_run"] is not None]
        if cpu_ones:
            wc = min(cpu_ones)
            print(
                f"the same in CPU time (steadier under load): 1 worker's CPU {1e3 * wc:.3f} ms/run "
                f"(/proc, 10 ms ticks) vs physics CPU {1e3 * phys_cpu:.3f}: {100 * (wc / phys_cpu - 1):.0f} % overhead"
            )
        print(
            f"in-process worker loop (no pool): {1e3 * ip_wall:.3f} ms/run wall "
            f"({100 * (ip_wall / phys_wall - 1):+.0f} % over the physics), {1e3 * ip_cpu:.3f} ms/run CPU "
            f"(+{100 * (ip_cpu / phys_cpu - 1):.0f} %); of which a run without steps (max_time_s=0: "
            f"scenario, simulation start, row) {1e3 * fx_wall:.3f} ms wall / {1e3 * fx_cpu:.3f} ms CPU, "
            f"the rest ({1e3 * max(0.0, ip_cpu - phys_cpu - fx_cpu):.3f} ms CPU) per recorded frame"
        )
        print(
            f"hand-over and parent (sweep's steady time vs the in-process loop): "
            f"{1e3 * (one['steady_s_per_run'] - ip_wall):+.3f} ms/run (negative where the two met different load)"
        )
        fresh = fresh_seconds_per_run(min(n, 30))
        print(
            f"feedsim run path (setup every run, in-process): {1e3 * fresh:.2f} ms/run = "
            f"{fresh / one['steady_s_per_run']:.1f}x the compile-once sweep's time per run"
        )

        if not args.no_ray:
            try:
                import ray
            except ImportError:
                print("ray: not installed (pip install 'feedsim[ray]'), skipped")
                print(f"load average after: {load()}")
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
                f"(first row after {r['first_row_s']:.2f} s), steady {1e3 * r['steady_s_per_run']:.3f} ms/run"
            )
            print(
                f"ray / local pool (2 workers): {r['steady_s_per_run'] / two['steady_s_per_run']:.2f} steady state, "
                f"{r['wall_s'] / two['wall_s']:.2f} on wall time (Ray start-up excluded)"
            )
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
