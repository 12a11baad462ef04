"""Manipulation-grammar planner: vectorised transition table vs one pose at a time; validation throughput.

One run prints every figure and its ratio:

1. Transition table (Proposition 13) of R20 with the vocabulary A B C D (m = 4 operators, 8
   equilibria, 2 perturbed starts each: 64 two-field simulations): one vectorised batch
   (:meth:`GrammarPlanner.transition_table`) vs a loop simulating one start and one operator at a
   time with the same first-order simulator; both tables must be equal.
2. Validation throughput, first order: R20's plan from N random initial poses in one batch
   (initial poses per second of CPU time) and the fraction ending in the unique pose.
3. Validation throughput, MuJoCo: ``chladni-grammar`` runs (``feedsim run`` path, one process):
   initial poses per second of CPU time.
4. Validation throughput on both cores, measured: the same ``chladni-grammar`` R20 sweep (the sweep
   engine, ``feedsim sweep``'s path) with 1 worker and with 2 workers in this run, initial poses per
   second of wall time, in all (start-up and each worker's setup included) and in the steady state
   (first row to last), best of ``--repeats``; the ratio 2 workers / 1 worker (2 at best).  Each worker
   computes the scenario's setup (R20's grammar plan) once, so a short sweep favours one worker.

Times 1-3 are CPU time of this process (``time.process_time``), 4 wall time (``time.perf_counter``);
the load average is printed before and after every sweep (under load the 2-worker ratio shows the
cores the machine had free, not the engine's scaling).
Usage: python benchmarks/bench_chladni_grammar.py [--poses 1000] [--mujoco-runs 3] [--sweep-runs 24]
[--repeats 2]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from feedsim.chladni.fields import paper_vocabulary  # noqa: E402
from feedsim.chladni.grammar import GrammarPlanner  # noqa: E402
from feedsim.planar import builtin_part  # noqa: E402


def table_one_at_a_time(planner: GrammarPlanner, eqs) -> list[list[frozenset]]:
    """The transition table by one simulation per (start, operator) (the unvectorised reference)."""
    starts = planner._perturbed(np.array([q for e in eqs for q in e]))
    offsets = np.cumsum([0] + [len(e) for e in eqs])
    table = []
    for e in range(len(starts) // 2):
        row = []
        for li, op in enumerate(planner.operators):
            hits = set()
            for q0 in starts[2 * e : 2 * e + 2]:
                q = planner.simulate(list(op.fields), q0[None, :])[0]
                q[2] = q[2] % planner.period
                k = next(k for k, o in enumerate(eqs[li]) if planner._same(q, o))
                hits.add(int(offsets[li] + k + 1))
            row.append(frozenset(hits))
        table.append(row)
    return table


def timed_sweep(runs: int, workers: int) -> tuple[float, float, int]:
    """One ``chladni-grammar`` R20 sweep of seeds 0..runs-1 into a fresh table: (wall s, steady s from
    the first row to the last, runs passed)."""
    from feedsim.validation import run_sweep

    stamps: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_sweep(
            "chladni-grammar",
            range(runs),
            out=Path(tmp) / "bench.parquet",
            sets={"part": "R20"},
            workers=workers,
            progress=False,
            on_row=lambda _row: stamps.append(time.perf_counter()),
        )
        wall = time.perf_counter() - t0
    assert res.summary["runs"] == runs and res.summary["errors"] == 0, res.summary
    return wall, stamps[-1] - stamps[0], int(res.summary["passed"])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=1000)
    ap.add_argument("--mujoco-runs", type=int, default=3)
    ap.add_argument("--sweep-runs", type=int, default=24)
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    vocab = {k: paper_vocabulary()[k] for k in "ABCD"}
    part = builtin_part("R20")
    planner = GrammarPlanner(part, vocab)
    eqs, _, _, _ = planner.equilibria()

    t0 = time.process_time()
    table_vec, _ = planner.transition_table(eqs)
    t_vec = time.process_time() - t0
    t0 = time.process_time()
    table_one = table_one_at_a_time(planner, eqs)
    t_one = time.process_time() - t0
    same = table_vec == table_one
    sims = 2 * sum(len(e) for e in eqs) * len(planner.operators)
    print(
        f"1. transition table R20/ABCD ({sims} two-field simulations): vectorised {t_vec:.2f} s, one at a time "
        f"{t_one:.2f} s, ratio {t_one / t_vec:.1f}x; tables equal: {same}"
    )

    res = planner.plan()
    final = res.equilibria[res.final - 1].pose
    rng = np.random.default_rng(0)
    n = a.poses
    starts = np.column_stack([rng.uniform(-0.15, 0.15, n), rng.uniform(-0.12, 0.12, n), rng.uniform(0, 2 * math.pi, n)])
    t0 = time.process_time()
    out = planner.simulate([vocab[f] for f in res.plan_fields], starts)
    t_fo = time.process_time() - t0
    dth = np.abs((out[:, 2] - final[2] + math.pi / 2) % math.pi - math.pi / 2)
    ok = (np.hypot(out[:, 0] - final[0], out[:, 1] - final[1]) < 1e-3) & (dth < math.radians(1))
    print(
        f"2. first-order validation of {' '.join(res.plan)} from {n} random poses: {t_fo:.2f} s CPU, "
        f"{n / t_fo:.0f} poses/s; in the unique pose (1 mm, 1 deg): {ok.mean() * 100:.1f} %"
    )

    from feedsim.runner import SetupCache, run_scenario

    cache = SetupCache()
    run_scenario("chladni-grammar", seed=0, overrides={"part": "R20"}, record=False, cache=cache)  # setup once
    t0 = time.process_time()
    passed = 0
    for s in range(1, 1 + a.mujoco_runs):
        r = run_scenario("chladni-grammar", seed=s, overrides={"part": "R20"}, record=False, cache=cache)
        passed += all(c["passed"] for c in r["checks"])
    t_mj = time.process_time() - t0
    print(
        f"3. MuJoCo validation (chladni-grammar R20, setup cached): {a.mujoco_runs} runs in {t_mj:.1f} s CPU, "
        f"{a.mujoco_runs / t_mj:.3f} poses/s per core ({(n / t_fo) / (a.mujoco_runs / t_mj):.0f}x slower than "
        f"first order); passed {passed}/{a.mujoco_runs}"
    )

    n_sw = a.sweep_runs
    best: dict[int, tuple[float, float]] = {}
    for rep in range(a.repeats):
        for w in (1, 2):
            load = os.getloadavg()
            wall, steady, ok = timed_sweep(n_sw, w)
            print(
                f"   sweep {rep + 1}/{a.repeats}, {w} worker(s): {n_sw} runs in {wall:.1f} s wall "
                f"({n_sw / wall:.3f} poses/s; steady {(n_sw - 1) / steady:.3f} poses/s), passed {ok}/{n_sw}, "
                f"load before {load[0]:.1f}"
            )
            prev = best.get(w, (math.inf, math.inf))
            best[w] = (min(prev[0], wall), min(prev[1], steady))
    (w1, s1), (w2, s2) = best[1], best[2]
    print(
        f"4. validation throughput through the sweep engine (chladni-grammar R20, {n_sw} runs, best of {a.repeats}): "
        f"1 worker {n_sw / w1:.3f} poses/s (steady {(n_sw - 1) / s1:.3f}), 2 workers {n_sw / w2:.3f} poses/s "
        f"(steady {(n_sw - 1) / s2:.3f}); ratio 2/1 workers {w1 / w2:.2f}x in all, {s1 / s2:.2f}x steady; "
        f"{os.cpu_count()} cores"
    )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
