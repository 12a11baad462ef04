"""Throws per second: the vectorised analytic throw map against the MuJoCo arm (both cores).

Prints both rates and their ratio.  Analytic: one ``throw_map`` call over 20,000 states of the
triangle.  MuJoCo: a batch of impulsive throws inside ``mujoco.rollout`` (2 threads), each rolled
out until settled.
"""

from __future__ import annotations

import os
import time

import numpy as np

from feedsim.contact.throw import STICKING_CATCH
from feedsim.throw.part import load_throw_part
from feedsim.throw.plant import ThrowPlant
from feedsim.throw.throwmap import ThrowSettings, initial_grid, throw_map


def main() -> None:
    part = load_throw_part("1jag-triangle")
    s = ThrowSettings()
    e, r = initial_grid(part, s, 50)
    n = 20000
    idx = np.resize(np.arange(len(r)), n)
    throw_map(part, e[:10], r[:10], s)  # warm-up
    t = time.perf_counter()
    throw_map(part, e[idx], r[idx], s)
    an_rate = n / (time.perf_counter() - t)
    plant = ThrowPlant.for_part(part, h=s.h)
    m = 40
    pick = np.linspace(0, len(r) - 1, m).round().astype(int)
    plant.throw_batch(e[pick[:2]], r[pick[:2]], s.theta_dot)  # warm-up
    t = time.perf_counter()
    plant.throw_batch(e[pick], r[pick], s.theta_dot, threads=2)
    sim_rate = m / (time.perf_counter() - t)
    print(f"analytic throw map: {an_rate:,.0f} throws/s ({n} states, one vectorised call)")
    print(
        f"MuJoCo arm:         {sim_rate:,.1f} throws/s ({m} throws, mujoco.rollout, 2 threads, "
        f"timestep {plant.model.opt.timestep * 1e3:.2f} ms)"
    )
    print(f"ratio analytic / MuJoCo: {an_rate / sim_rate:,.0f}")
    # the batched rollout: ThrowPlant.rollout_states (mujoco.rollout, cached MjData per thread) against
    # Plant.rollout's batched mode (the same call, new MjData each call); best of 3, 40 throws x 1 s
    s0 = plant.initial_states(e[pick], r[pick], s.theta_dot)
    nstep = int(round(1.0 / plant.model.opt.timestep))
    ctrl = np.zeros((len(s0), nstep, plant.model.nu))

    def best(f) -> float:
        out = []
        for _ in range(3):
            t = time.perf_counter()
            f()
            out.append(time.perf_counter() - t)
        return min(out)

    t_own = best(lambda: plant.rollout_states(s0, nstep, threads=2))
    t_plant = best(lambda: plant.rollout(ctrl, initial_states=s0, return_states=True, nthread=2))
    print(
        f"batched 1 s rollouts of {len(s0)} throws: ThrowPlant.rollout_states {t_own:.3f} s, "
        f"Plant.rollout batched {t_plant:.3f} s (ratio {t_plant / t_own:.2f}); load {os.getloadavg()}"
    )
    # the noslip post-pass: its cost per throw and the resting creep it removes
    for label, regime in (
        ("noslip 20 (used)", STICKING_CATCH),
        ("noslip off", STICKING_CATCH.with_solver(noslip_iterations=0)),
    ):
        pl = ThrowPlant.for_part(part, h=s.h, regime=regime)
        pl.throw_batch(e[pick[:2]], r[pick[:2]], s.theta_dot)
        t = time.perf_counter()
        pl.throw_batch(e[pick], r[pick], s.theta_dot, threads=2)
        rate = m / (time.perf_counter() - t)
        tilt = 0.05  # rad (2.9 deg): the friction notes' 3 deg incline
        pl.place_tilted(1, 0.3, tilt)
        st = pl.rollout_states(pl.state()[None], 8000, arm_angle=tilt)
        q = st[:, :, 1 : 1 + pl.model.nq][0][:, pl._qadr]
        along = np.cos(tilt) * q[:, 0] + np.sin(tilt) * q[:, 1]
        creep = abs(along[-1] - along[2000]) / 1.5
        print(f"{label:>17}: {rate:6.1f} throws/s, creep on the arm tilted 2.9 deg {creep * 1e6:8.3f} um/s")


if __name__ == "__main__":
    main()
