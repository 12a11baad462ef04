"""Throws per second: the vectorised analytic throw map against the MuJoCo arm (both cores).

Prints both rates and their ratio.  Analytic: one ``throw_map`` call over 20,000 states of the
triangle.  MuJoCo: a batch of impulsive throws inside ``mujoco.rollout`` (2 threads), each rolled
out until settled.
"""

from __future__ import annotations

import time

import numpy as np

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
    print(f"MuJoCo arm:         {sim_rate:,.1f} throws/s ({m} throws, mujoco.rollout, 2 threads, "
          f"timestep {plant.model.opt.timestep * 1e3:.2f} ms)")
    print(f"ratio analytic / MuJoCo: {an_rate / sim_rate:,.0f}")


if __name__ == "__main__":
    main()
