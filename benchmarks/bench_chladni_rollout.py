"""Field-applying rollout of the vibrating plate vs a bare ``mj_step`` loop on the same model.

The plant applies a squeeze field to every part through ``xfrc_applied`` (re-evaluated every
``HOLD_STEPS`` = 40 steps by the field's scalar kernel, :class:`feedsim.sim.force_fields.FieldApplier`)
and lets MuJoCo step the chunks (``mj_step(..., nstep)``) between the simulation's 100 Hz frames
(divergence checks).  Compared, on the same compiled model and the same start:

- bare: a Python loop of ``mujoco.mj_step(m, d)``, one call per step, the parts at rest (the
  reference of issue 10, goal: field rollout <= 1.5x);
- bare, same motion: the same loop replaying the field run's own ``xfrc_applied`` (recorded at each
  application, written back at the same steps): the same trajectory, so MuJoCo does the same contact
  work as in the field run - moving parts cost MuJoCo more than parts at rest (fig21: ~20 %);
- bare-C: one ``mujoco.mj_step(m, d, nstep=N)`` call (no Python at all);
- plant loop, no field: ``run_field(None, settle=False)``: the chunked loop with the 100 Hz frames;
- field: ``ChladniPlant.run_field(field, settle=False)`` for the same number of steps (also the
  hold period 1, i.e. the field re-evaluated every step, for contrast).

Also the cost of one field application (``FieldApplier.apply``) and of the field's own kernel
(``wrench_lists``) alone.  Scenes: one R20 rectangle (4 edges) and two fig21 parts (52 edges, 17
convex pieces each).  Times are this process's CPU time (``time.process_time``), best of ``--repeat``
interleaved repeats, so that other processes on a shared machine count less; the load average is
printed.  Usage: python benchmarks/bench_chladni_rollout.py [--steps 5000] [--repeat 3]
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


def _recorded_wrenches(parts, poses, field, steps):
    """``{step: xfrc_applied rows}`` that the field run writes (the same run as the timed one)."""
    plant = _plant(parts, poses, HOLD_STEPS)
    rec = {}
    apply = plant.applier.apply

    def recording_apply():
        apply()
        rec[plant.sim._steps] = plant.data.xfrc_applied[plant.applier.body_ids].copy()

    plant.applier.apply = recording_apply
    plant.run_field(field, max_time_s=steps * plant.model.opt.timestep, settle=False)
    return rec, plant.poses()


def bench(parts, poses, steps, repeat):
    field = paper_vocabulary()["A"] + paper_vocabulary()["B"]  # moves every part in x and y
    rec, end_poses = _recorded_wrenches(parts, poses, field, steps)
    keys = ("bare", "bare_same", "bare_c", "sim", "field", "field_hold1")
    best = dict.fromkeys(keys, np.inf)
    replay_end = None
    for _ in range(repeat):
        for key in keys:
            plant = _plant(parts, poses, 1 if key == "field_hold1" else HOLD_STEPS)
            m, d = plant.model, plant.data
            ids = plant.applier.body_ids
            t0 = time.process_time()
            if key == "bare":
                for _ in range(steps):
                    mujoco.mj_step(m, d)
            elif key == "bare_same":
                xf = d.xfrc_applied
                for i in range(steps):
                    w = rec.get(i)
                    if w is not None:
                        xf[ids] = w
                    mujoco.mj_step(m, d)
            elif key == "bare_c":
                mujoco.mj_step(m, d, nstep=steps)
            elif key == "sim":  # the same loop with no field: chunks, frames, divergence checks
                plant.run_field(None, max_time_s=steps * m.opt.timestep, settle=False)
            else:
                plant.run_field(field, max_time_s=steps * m.opt.timestep, settle=False)
            best[key] = min(best[key], time.process_time() - t0)
            if key == "bare_same":
                replay_end = plant.poses()
    # the replay is the field run's trajectory (else "same motion" would not be the same)
    same = float(np.abs(replay_end - end_poses).max())
    plant = _plant(parts, poses, HOLD_STEPS)
    plant.applier.field = field
    n = 2000
    t_apply = t_kernel = np.inf
    q = [tuple(r) for r in plant.poses().tolist()]
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(n):
            plant.applier.apply()
        t_apply = min(t_apply, (time.process_time() - t0) / n)
        t0 = time.process_time()
        for _ in range(n):
            field.wrench_lists(plant.footprints, q)
        t_kernel = min(t_kernel, (time.process_time() - t0) / n)
    out = {k: v / steps * 1e6 for k, v in best.items()}  # us per step
    return out, same, t_apply * 1e6, t_kernel * 1e6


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
        r, same, t_apply, t_kernel = bench(parts, poses, a.steps, a.repeat)
        print(
            f"{name:9s}: us/step: bare mj_step loop {r['bare']:7.2f} | same motion {r['bare_same']:7.2f} | "
            f"one mj_step(nstep) {r['bare_c']:7.2f} | plant loop, no field {r['sim']:7.2f} | "
            f"field (hold {HOLD_STEPS}) {r['field']:7.2f} | field (hold 1) {r['field_hold1']:7.2f}"
        )
        print(
            f"{'':9s}  ratio field/bare loop = {r['field'] / r['bare']:.2f} (goal <= 1.5); field/bare loop of the "
            f"same motion = {r['field'] / r['bare_same']:.2f} (replay ends {same:.1e} m from the field run); "
            f"field/no-field plant loop = {r['field'] / r['sim']:.2f}; "
            f"field/one-call = {r['field'] / r['bare_c']:.2f}; "
            f"hold-1 field/bare loop = {r['field_hold1'] / r['bare']:.2f}"
        )
        print(
            f"{'':9s}  one application {t_apply:.1f} us cpu, of which the field's kernel {t_kernel:.1f} us "
            f"({t_apply / HOLD_STEPS:.2f} us/step at hold {HOLD_STEPS})"
        )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
