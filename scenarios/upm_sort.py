"""upm-sort: 8 poker chips, 4 light and 4 dark, sorted to opposite halves of the UPM (§4).

Start: chips at seeded random, non-overlapping positions on the plate.  Each round applies one
jet per unsorted chip (round robin, poses re-tracked before each jet) towards its side: light
chips to x > 0, dark chips to x < 0.  A chip is sorted once it lies on its side with
``|x| >= done_x_m``.  Chips that fall off the plate are reported and dropped from the task.

Prediction: the Coulomb free-part model of each jet's displacement of the focused chip and of
the others; simulation: the MuJoCo rollout through the voice-coil model.
"""

from __future__ import annotations

import numpy as np

from feedsim.errors import InputError
from feedsim.scenario import Check, Param, Scenario, ScenarioResult
from feedsim.upm import manipulation as mp
from feedsim.upm import parts

GOAL_TIME_S = 30.0  # the goal (the paper sorts in about 30 s)
MU = 0.3  # part friction in models/upm/upm.xml (part_collision class)
CHIP_R = parts.CHIP_LIGHT.radius_m


def random_layout(rng: np.random.Generator, n: int, half_m: float, min_gap_m: float) -> np.ndarray:
    """``(n, 2)`` uniform random chip centres in ``[-half_m, half_m]^2`` at least ``min_gap_m`` apart."""
    pts: list[np.ndarray] = []
    for _ in range(20000):
        c = rng.uniform(-half_m, half_m, 2)
        if all(np.hypot(*(c - q)) >= min_gap_m for q in pts):
            pts.append(c)
            if len(pts) == n:
                return np.array(pts)
    raise InputError(f"cannot place {n} chips {min_gap_m} m apart within +-{half_m} m")


def run(ctx) -> ScenarioResult:
    p = ctx.params
    n = p.n_chips
    shades = np.array(["light" if i % 2 == 0 else "dark" for i in range(n)])
    layout = random_layout(ctx.rng, n, p.start_half_m, 2 * CHIP_R + 0.01)
    side = np.where(shades == "light", 1.0, -1.0)

    def add(root):
        for i in range(n):
            parts.add_chip(root, name=f"chip{i}_{shades[i]}", xy_m=layout[i], shade=shades[i])
        return [f"chip{i}_{shades[i]}" for i in range(n)]

    settings = mp.JetSettings(amplitude_m_s=p.amplitude_m_s, rho_m=p.rho_m, max_pairs=p.max_pairs)
    run_ = mp.prepare_run(
        ctx, add, settings=settings, coil_spread=p.coil_spread, tracking_noise_m=p.tracking_noise_m
    )
    sim, plant, man = run_.sim, run_.plant, run_.manipulator
    t0 = sim.time_s
    fell = np.zeros(n, bool)
    sorted_at = None
    while sim.time_s - t0 < p.max_time_s:
        xy = man.track()
        done = (side * xy[:, 0] >= p.done_x_m) | fell
        if done.all():
            sorted_at = sim.time_s - t0
            break
        goals = np.column_stack([side * p.goal_x_m, np.clip(xy[:, 1], -0.12, 0.12)])
        man.push_towards(goals, active=~done, deadband_m=0.0)
        lost = ~plant.parts_on_plate() & ~fell
        if lost.any():
            sim.event("fell_off", parts=[plant.part_names[i] for i in np.flatnonzero(lost)])
        fell |= lost
    elapsed = sim.time_s - t0
    xy = plant.part_xy()
    n_sorted = int(np.sum((side * xy[:, 0] > 0) & ~fell))
    pa, sa, pc, sc = mp.prediction_checks(
        man.history[: p.n_predict], p.rho_m, MU, plant.params.timestep_s, settings.freq_hz
    )
    sort_time = float(sorted_at) if sorted_at is not None else float("inf")
    metrics = {
        "sort_time_s": sort_time,
        "elapsed_sim_s": float(elapsed),
        "chips_sorted": float(n_sorted),
        "chips_fell_off": float(fell.sum()),
        "jets": float(len(man.history)),
        "focused_along_pred_m": pa,
        "focused_along_sim_m": sa,
        "crosstalk_pred": pc,
        "crosstalk_sim": sc,
        "mean_jet_amplitude_m_s": float(np.mean([r.amplitude_m_s for r in man.history])) if man.history else 0.0,
    }
    checks = [
        Check("sort_time_s", GOAL_TIME_S, sort_time, f"<= {GOAL_TIME_S} s", bool(sort_time <= GOAL_TIME_S)),
        Check("chips_on_correct_half", n - int(fell.sum()), n_sorted, 0, bool(n_sorted == n - int(fell.sum()))),
        # Point-part Coulomb vs MuJoCo chip: chips collide and spin under the rotation; 40 %.
        Check.close("focused_displacement_along_jet_m", pa, sa, 0.4 * abs(pa)),
        # Free-part model ~0.1 vs MuJoCo ~0.3 for pennies (docs/upm.md); chips also collide: 0.3.
        Check.close("crosstalk_ratio", pc, sc, 0.3),
    ]
    notes = [
        f"{len(man.history)} jets; sorted in {sort_time:.1f} s simulated (paper: about 30 s); "
        f"{int(fell.sum())} chip(s) fell off the plate.",
        f"cross-talk: Coulomb free-part model {pc:.2f}, MuJoCo {sc:.2f}.",
    ]
    if fell.any():
        notes.append(f"fell off: {[plant.part_names[i] for i in np.flatnonzero(fell)]}")
    return ScenarioResult(metrics=metrics, checks=checks, notes=notes)


SCENARIO = Scenario(
    name="upm-sort",
    device="upm",
    description="8 poker chips (4 light, 4 dark) sorted to opposite halves by round-robin jets (§4)",
    params=(
        Param("n_chips", int, 8, unit=None, help="number of chips (alternately light and dark)", minimum=2, maximum=16),
        Param("start_half_m", float, 0.15, unit="m", help="chips start in [-h, h]^2", minimum=0.03, maximum=0.18),
        Param("done_x_m", float, 0.05, unit="m", help="a chip is sorted at |x| >= this on its side", minimum=0.0),
        Param("goal_x_m", float, 0.12, unit="m", help="jets aim at x = +-this", minimum=0.0, maximum=0.18),
        Param("amplitude_m_s", float, 0.25, unit="m/s", help="jet |d| (eq. 4)", minimum=0.0),
        Param("rho_m", float, 0.05, unit="m", help="jet focus scale rho (eq. 4)", minimum=1e-3),
        Param("max_pairs", int, 3, unit=None, help="largest pulse, in pairs of jet periods", minimum=1),
        Param("coil_spread", float, 0.15, unit=None, help="coil gain/lag unit variation (+-)", minimum=0.0),
        Param("tracking_noise_m", float, 0.0005, unit="m", help="tracking noise std", minimum=0.0),
        Param("max_time_s", float, 60.0, unit="s", help="simulated time limit", minimum=0.0),
        Param("n_predict", int, 40, unit=None, help="jets compared with the Coulomb prediction", minimum=1),
    ),
    run=run,
)
