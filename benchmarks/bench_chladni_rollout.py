"""Field-applying rollout of the vibrating plate vs a bare ``mj_step`` loop on the same model.

The plant applies a squeeze field to every part through ``xfrc_applied`` (re-evaluated every
``HOLD_STEPS`` = 5 steps by the vectorised body-frame kernel) and lets MuJoCo step the chunks
(``mj_step(..., nstep)``).  Compared, on the same compiled model and the same start:

- bare: a Python loop of ``mujoco.mj_step(m, d)``, one call per step (the reference of issue 10,
  goal: field rollout <= 1.5x);
- bare-C: one ``mujoco.mj_step(m, d, nstep=N)`` call (no Python at all);
- plant loop, no field: ``run_field(None, settle=False)``: the same chunked loop with the
  simulation's 100 Hz frames (divergence checks), no field: what the field adds is measured
  against it;
- field: ``ChladniPlant.run_field(field, settle=False)`` for the same number of steps (also the
  hold period 1, i.e. the field re-evaluated every step, for contrast).

Scenes: one R20 rectangle (one convex piece) and two fig21 parts (17 convex pieces each).  Times
are this process's CPU time (``time.process_time``), best of ``--repeat`` interleaved repeats, so
that other processes on a shared machine count less; the load average is printed.
Usage: python benchmarks/bench_chladni_rollout.py [--steps 5000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from feedsim.chladni.fields import paper_vocabulary  # noqa: E402
from feedsim.chladni.plant import ChladniPlant, build_scene  # noqa: E402
from feedsim.contact.chladni import HOLD_STEPS  # noqa: E402
from feedsim.planar import builtin_part  # noqa: E402
from feedsim.sim.simulation import Simulation  # noqa: E402


def _plant(parts, poses, hold):
    sc = build_scene(parts, poses)
    return ChladniPlant(Simulation(sc, tf_rate_hz=100.0), parts, hold_steps=hold)


def bench(parts, poses, steps, repeat):
    field = paper_vocabulary()["A"] + paper_vocabulary()["B"]  # moves every part in x and y
    best = {"bare": np.inf, "bare_c": np.inf, "sim": np.inf, "field": np.inf, "field_hold1": np.inf}
    for _ in range(repeat):
        for key in best:
            plant = _plant(parts, poses, 1 if key == "field_hold1" else HOLD_STEPS)
            m, d = plant.model, plant.data
            t0 = time.process_time()
            if key == "bare":
                for _ in range(steps):
                    mujoco.mj_step(m, d)
            elif key == "bare_c":
                mujoco.mj_step(m, d, nstep=steps)
            elif key == "sim":  # the same loop with no field: chunks, frames, divergence checks
                plant.run_field(None, max_time_s=steps * m.opt.timestep, settle=False)
            else:
                plant.run_field(field, max_time_s=steps * m.opt.timestep, settle=False)
            best[key] = min(best[key], time.process_time() - t0)
    return {k: v / steps * 1e6 for k, v in best.items()}  # us per step


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    scenes = {
        "R20 x1": ({"p0": builtin_part("R20")}, {"p0": (0.1, -0.08, 0.7)}),
        "fig21 x2": (
            {"p0": builtin_part("fig21"), "p1": builtin_part("fig21")},
            {"p0": (0.1, -0.08, 0.7), "p1": (-0.12, 0.1, 2.0)},
        ),
    }
    for name, (parts, poses) in scenes.items():
        r = bench(parts, poses, a.steps, a.repeat)
        print(
            f"{name:9s}: bare mj_step loop {r['bare']:7.2f} us/step | one mj_step(nstep) {r['bare_c']:7.2f} | "
            f"plant loop, no field {r['sim']:7.2f} | field (hold {HOLD_STEPS}) {r['field']:7.2f} | "
            f"field (hold 1) {r['field_hold1']:7.2f}"
        )
        print(
            f"{'':9s}  ratio field/bare loop = {r['field'] / r['bare']:.2f} (goal <= 1.5); field/no-field plant "
            f"loop = {r['field'] / r['sim']:.2f} (the field's own cost; the rest is the 100 Hz frame checks); "
            f"field/one-call = {r['field'] / r['bare_c']:.2f}; hold-1 field/bare loop = "
            f"{r['field_hold1'] / r['bare']:.2f}"
        )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
