"""Benchmark of the UPM force gauge (``feedsim.upm.gauge``).

Reports (1) the wall time of one gauge measurement (one (n1, n2, psi, b) case, default
settings: model build, references, rollout, readout) and of a batch of cases; (2) the ratio of
the gauge's in-MuJoCo stepping (:meth:`feedsim.sim.plant.Plant.rollout` over precomputed controls) to a per-step
Python loop (set ``ctrl``, ``mj_step``, copy ``sensordata``) on the same model, initial state
and step count, with a check that both give the same trajectory.

Run: ``.venv/bin/python benchmarks/bench_upm_gauge.py``; add ``--sweep`` for the contact-settings
sweep quoted in ``docs/upm-theory.md`` (max |sim - exact| over the eight cases of ``SWEEP_CASES``).
"""

from __future__ import annotations

import json
import math
import sys
import time

import mujoco
import numpy as np

from feedsim.sim.plant import Plant
from feedsim.upm import gauge, gauge_drive, theory

CASE = (1, 2, 0.0, 0.5)
BATCH = [(1, 2, 0.0, 1.0), (1, 2, 0.0, 0.5), (1, 3, 0.3, 1.0), (2, 3, 0.1, 1.0), (1, 4, 0.2, 1.0), (2, 5, 0.0, 1.0)]
REPEATS = 3
SWEEP_CASES = [
    (1, 2, 0.0, 1.0),
    (1, 2, 0.0, 0.5),
    (1, 3, 0.3, 1.0),
    (2, 3, 0.1, 1.0),
    (1, 2, math.pi / 4, 0.7),
    (1, 2, 1.0, 1.0),
    (1, 4, 0.2, 1.0),
    (2, 5, 0.0, 1.0),
]
SWEEP = [
    ("chosen (contact.py)", {}, {}),
    ("MuJoCo default contact", {"solref": (0.02, 1.0), "solimp": (0.9, 0.95, 0.001, 0.5, 2.0)}, {}),
    ("solref timeconst 1e-3", {"solref": (1e-3, 2.0)}, {}),
    ("solref timeconst 4e-4", {"solref": (4e-4, 2.0)}, {}),
    ("solref damping ratio 1", {"solref": (2e-4, 1.0)}, {}),
    ("solref damping ratio 4", {"solref": (2e-4, 4.0)}, {}),
    ("timestep 5e-5, timeconst 1e-4", {"timestep": 5e-5, "solref": (1e-4, 2.0)}, {}),
    ("timestep 5e-5", {"timestep": 5e-5}, {}),
    ("timestep 2e-4, timeconst 4e-4", {"timestep": 2e-4, "solref": (4e-4, 2.0)}, {}),
    ("pyramidal cone", {"cone": "pyramidal"}, {}),
    ("impratio 10 + noslip 5", {"impratio": 10.0, "noslip_iterations": 5}, {}),
    ("solimp default", {"solimp": (0.9, 0.95, 0.001, 0.5, 2.0)}, {}),
    ("load 1 mg (own weight)", {}, {"normal_load_g": 1.0}),
    ("load 30 mg", {}, {"normal_load_g": 30.0}),
    ("load 300 mg", {}, {"normal_load_g": 300.0}),
    ("mu 0.1", {}, {"mu": 0.1}),
    ("mu 0.5", {}, {"mu": 0.5}),
    ("mu 0.5, load 1 mg", {}, {"mu": 0.5, "normal_load_g": 1.0}),
    ("own weight, amplitude 1.3 mm/s", {}, {"normal_load_g": 1.0, "amplitude_m_s": 0.2 / 150}),
    ("rigid hold", {}, {"hold": "rigid"}),
    ("spring 200 Hz", {}, {"spring_hz": 200.0}),
    ("spring, no carriage mass", {}, {"carriage_mass_kg": 0.0}),
    ("poker chip", {}, {"part": "chip"}),
    ("point contact", {}, {"contact": "point"}),
]


def sweep() -> None:
    exact = np.array([theory.mean_force_two_sinusoid(*c) for c in SWEEP_CASES])
    print(f"{'setting':34} {'max|err|':>9} {'mean|err|':>9}  (mu m g, {len(SWEEP_CASES)} cases)")
    for label, overrides, kw in SWEEP:
        cfg = gauge.GaugeConfig(contact_overrides=overrides, **kw)
        err = np.abs(gauge.measure_two_sinusoid(SWEEP_CASES, cfg) - exact)
        print(f"{label:34} {err.max():9.4f} {err.mean():9.4f}", flush=True)


def _best(fn, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    cfg = gauge.GaugeConfig()
    one_s = _best(lambda: gauge.measure_two_sinusoid([CASE], cfg))
    batch_s = _best(lambda: gauge.measure_two_sinusoid(BATCH, cfg))
    sim = float(gauge.measure_two_sinusoid([CASE], cfg)[0])

    # the stepping itself, rollout vs a Python loop, on the gauge's own model and controls
    period_s = 1.0 / cfg.freq_hz
    h = gauge.timestep_s(cfg)
    t_s = gauge.time_grid(cfg, period_s, h)
    plant = Plant.from_root(gauge.build_gauge_mjcf(np.zeros((1, 2)), cfg))
    model = plant.model
    m_diag, kp, kv = gauge_drive.drive_gains(model, h)
    g, w = gauge.two_sinusoid_field(t_s, *CASE, amplitude_m_s=cfg.amplitude_m_s, freq_hz=cfg.freq_hz)
    ref = gauge_drive.reference_from_field(t_s, g, w)
    press = (cfg.normal_load_g - 1.0) * gauge.PARTS[cfg.part].mass_kg * gauge_drive.gravity_m_s2(model)
    ctrl = gauge_drive.controls(model, ref, m_diag, kp, kv, press)
    state0 = gauge_drive.initial_state(model, ref.q[0], ref.v[0], cfg)
    nstep = len(ctrl)

    def run_rollout() -> np.ndarray:  # the gauge's path: Plant.rollout, batched mode, one case
        return plant.rollout(ctrl[None], initial_states=state0[None])[0]

    def run_loop() -> np.ndarray:
        d = mujoco.MjData(model)
        mujoco.mj_setState(model, d, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        out = np.empty((nstep, model.nsensordata))
        for k in range(nstep):
            d.ctrl[:] = ctrl[k]
            mujoco.mj_step(model, d)
            out[k] = d.sensordata
        return out

    same = bool(np.allclose(run_rollout(), run_loop(), rtol=0, atol=1e-12))
    t_roll = _best(run_rollout)
    t_loop = _best(run_loop)
    report = {
        "one_measurement_wall_s": round(one_s, 4),
        "batch_cases": len(BATCH),
        "batch_wall_s": round(batch_s, 4),
        "measured_force_mu_m_g": round(sim, 5),
        "exact_force_mu_m_g": round(theory.mean_force_two_sinusoid(*CASE), 5),
        "steps": nstep,
        "rollout_wall_s": round(t_roll, 4),
        "python_loop_wall_s": round(t_loop, 4),
        "loop_over_rollout_ratio": round(t_loop / t_roll, 2),
        "rollout_us_per_step": round(1e6 * t_roll / nstep, 2),
        "trajectories_identical": same,
        "real_time_factor_rollout": round(nstep * h / t_roll, 2),
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    if "--sweep" in sys.argv[1:]:
        sweep()
    else:
        main()
