"""Throws per second: the vectorised analytic throw map against the MuJoCo arm, with their ratio.

Run as ``python benchmarks/bench_throw.py [--quick]`` (about 1 min on a quiet 2-core machine, well
under 3 min loaded).  Every figure is a best of N and printed with the 1-minute load average at the
time; the ratio analytic / MuJoCo is of rates measured in this same run.
- analytic: ``throw_map`` over 20,000 states of the triangle's grid in one vectorised call (one
  core: NumPy), best of 5;
- MuJoCo: 40 impulsive throws in one ``mujoco.rollout`` batch on 2 threads (both cores), each
  rolled out until settled, best of 2;
- the batched rollout: ``ThrowPlant.rollout_states`` against ``Plant.rollout``'s batched mode, 40
  throws x 1 s, best of 3;
- the noslip post-pass: MuJoCo's rate with it and without, and the resting creep it removes.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # no display here (mujoco's import would try GLFW)
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import best_of  # noqa: E402  (benchmarks/ on sys.path when run as a script)

from feedsim.contact.throw import STICKING_CATCH  # noqa: E402
from feedsim.throw.part import load_throw_part  # noqa: E402
from feedsim.throw.plant import ThrowPlant  # noqa: E402
from feedsim.throw.throwmap import ThrowSettings, initial_grid, throw_map  # noqa: E402


def _load() -> str:
    return f"load {os.getloadavg()[0]:.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (a smoke run)")
    args = ap.parse_args()
    n_an, n_sim, n_roll = (2, 1, 1) if args.quick else (5, 2, 3)
    part = load_throw_part("1jag-triangle")
    s = ThrowSettings()
    e, r = initial_grid(part, s, 50)
    print(f"1jag-triangle at the paper's settings; {os.cpu_count()} CPUs, {_load()} at the start")

    n = 20000
    idx = np.resize(np.arange(len(r)), n)
    throw_map(part, e[:10], r[:10], s)  # warm-up
    t_an, res = best_of(lambda: throw_map(part, e[idx], r[idx], s), n_an)
    assert res.valid.all()  # every state of the grid is a defined throw: none is skipped cheaply
    an_rate = n / t_an
    print(f"analytic throw map: {an_rate:10,.0f} throws/s ({n} states, one vectorised call, best of {n_an}; {_load()})")

    plant = ThrowPlant.for_part(part, h=s.h)
    m = 40
    pick = np.linspace(0, len(r) - 1, m).round().astype(int)
    plant.throw_batch(e[pick[:2]], r[pick[:2]], s.theta_dot)  # warm-up
    t_sim, sim = best_of(lambda: plant.throw_batch(e[pick], r[pick], s.theta_dot, threads=2), n_sim)
    assert sim.settled.all()
    sim_rate = m / t_sim
    print(
        f"MuJoCo arm:         {sim_rate:10,.1f} throws/s ({m} throws until settled, mujoco.rollout on 2 threads, "
        f"timestep {plant.model.opt.timestep * 1e3:.2f} ms, best of {n_sim}; {_load()})"
    )
    print(
        f"ratio analytic / MuJoCo: {an_rate / sim_rate:,.0f} (same run; analytic on one core, MuJoCo on two; "
        f"goal analytic >= 10,000 throws/s: {'met' if an_rate >= 10_000 else 'not met'})"
    )

    # the batched rollout: ThrowPlant.rollout_states (mujoco.rollout, cached MjData per thread) against
    # Plant.rollout's batched mode (the same call, new MjData each call); 40 throws x 1 s
    s0 = plant.initial_states(e[pick], r[pick], s.theta_dot)
    nstep = int(round(1.0 / plant.model.opt.timestep))
    ctrl = np.zeros((len(s0), nstep, plant.model.nu))
    t_own, _ = best_of(lambda: plant.rollout_states(s0, nstep, threads=2), n_roll)
    t_plant, _ = best_of(lambda: plant.rollout(ctrl, initial_states=s0, return_states=True, nthread=2), n_roll)
    print(
        f"batched 1 s rollouts of {len(s0)} throws, best of {n_roll}: ThrowPlant.rollout_states {t_own:.3f} s, "
        f"Plant.rollout batched {t_plant:.3f} s (ratio {t_plant / t_own:.2f}; {_load()})"
    )
    # the noslip post-pass: its cost per throw and the resting creep it removes
    for label, regime in (
        ("noslip 20 (used)", STICKING_CATCH),
        ("noslip off", STICKING_CATCH.with_solver(noslip_iterations=0)),
    ):
        pl = ThrowPlant.for_part(part, h=s.h, regime=regime)
        pl.throw_batch(e[pick[:2]], r[pick[:2]], s.theta_dot)
        t, _ = best_of(lambda pl=pl: pl.throw_batch(e[pick], r[pick], s.theta_dot, threads=2), n_sim)
        rate = m / t
        tilt = 0.05  # rad (2.9 deg): the friction notes' 3 deg incline
        pl.place_tilted(1, 0.3, tilt)
        st = pl.rollout_states(pl.state()[None], 8000, arm_angle=tilt)
        q = st[:, :, 1 : 1 + pl.model.nq][0][:, pl._qadr]
        along = np.cos(tilt) * q[:, 0] + np.sin(tilt) * q[:, 1]
        creep = abs(along[-1] - along[2000]) / 1.5
        print(
            f"{label:>17}: {rate:6.1f} throws/s (best of {n_sim}), creep on the arm tilted 2.9 deg "
            f"{creep * 1e6:8.3f} um/s; {_load()}"
        )


if __name__ == "__main__":
    main()
