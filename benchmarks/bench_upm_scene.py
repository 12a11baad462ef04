"""Benchmark: the 8-chip UPM scene under jet pulses.

Reports the real-time factor (simulated / wall time) of the feedsim open-loop paths and their
ratio to a bare ``mj_step`` loop on the same model, controls and step count (goal <= 1.2x),
all measured in this run:

* ``plant``: :meth:`feedsim.sim.plant.Plant.rollout`, the one open-loop path (``mujoco.rollout``
  in 100 Hz chunks, with the divergence monitor; no recorder);
* ``bare``: ``for n: d.ctrl[:] = u[n]; mj_step(m, d)``.

Run: ``.venv/bin/python benchmarks/bench_upm_scene.py [--jets N]``.
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np

from feedsim.sim.scene import compile_scene
from feedsim.sim.simulation import Simulation
from feedsim.upm import feedforward as fwd
from feedsim.upm import parts
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant


def build(n_chips: int = 8):
    root = parts.load_scene()
    rng = np.random.default_rng(0)
    for i in range(n_chips):
        xy = np.array([-0.12 + 0.08 * (i % 4), -0.06 + 0.12 * (i // 4)]) + rng.uniform(-0.01, 0.01, 2)
        parts.add_chip(root, name=f"chip{i}", xy_m=xy, shade="light" if i % 2 else "dark")
    parts.apply_regime(root)
    return compile_scene(root)


def jet_controls(plant: UpmPlant, n_jets: int) -> np.ndarray:
    """``(nstep, 4)`` commands of ``n_jets`` two-period jets at the chips, with 30 ms rests."""
    calib = fwd.CoilCalibration.nominal(plant.params)
    rows = []
    xy = plant.part_xy()
    for k in range(n_jets):
        ang = 0.7 * k
        traj = tr.jet_trajectory(
            center_xy=xy[k % len(xy)],
            direction_xy=np.array([np.cos(ang), np.sin(ang)]),
            amplitude_m_s=0.12,
            rho_m=0.05,
            n_periods=2,
            timestep_s=plant.params.timestep_s,
        )
        rows.append(fwd.plan_feedforward(traj, plant.params, calib).ctrl)
        rows.append(np.zeros((300, 4)))
    return np.vstack(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jets", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    scene = build()
    m = scene.model
    plant = UpmPlant(Simulation(scene, recorder=None))
    d = plant.data
    plant.sim.step(1000)  # chips settled
    state0 = plant.state()
    ctrl = jet_controls(plant, args.jets)
    nstep = len(ctrl)
    full = plant.coil_controls(ctrl)  # coils plus the parts' constant-load actuators (ignored ctrl)
    sim_s = nstep * m.opt.timestep

    def bare() -> None:
        plant.set_state(state0)
        for n in range(nstep):
            d.ctrl[:] = full[n]
            mujoco.mj_step(m, d)

    def via_plant() -> None:
        plant.set_state(state0)
        plant.rollout(full)

    best = {}
    for name, fn in (("bare", bare), ("plant", via_plant)):
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        best[name] = min(times)
    out = {
        "model": "upm scene, 8 chips",
        "steps": nstep,
        "simulated_s": sim_s,
        "wall_s": best,
        "real_time_factor": {k: sim_s / v for k, v in best.items()},
        "ratio_to_bare": {k: v / best["bare"] for k, v in best.items() if k != "bare"},
        "goal_ratio": 1.2,
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
