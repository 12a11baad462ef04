"""upm-sort: 8 poker chips, 4 light and 4 dark, sorted to opposite halves of the UPM (§4).

Start: chips at seeded random, non-overlapping positions in ``[-start_half_m, start_half_m]^2``.
Controller (round robin, as the paper: "the controller simply pushes chips to the appropriate
side"): for each chip in turn, aimed with the tracked poses (pipelined: the frame taken while the
previous jet ran),

* a chip outside the safe box ``|x|, |y| <= safe_half_m`` (cross-talk or a collision pushed it
  there) gets a jet back into the box, sorted or not;
* an unsorted chip gets a jet towards ``(side * goal_x_m, y)`` with ``y`` clipped to
  ``+-goal_y_m``; light chips go to x > 0, dark chips to x < 0; where a chip of the other shade
  is in the way, the jet aims first at a waypoint beside it (``pass_clearance_m`` rim to rim;
  :mod:`feedsim.upm.sort_planner`: oncoming chips in one lane otherwise push each other back);
* sorted chips inside the box are left alone.

No jet aims a chip outside the safe box (the controller stops pushing at that margin from the
edges).  A chip is sorted once it lies on its side with ``|x| >= done_x_m`` and inside the safe
box.  The sort time is the simulated time at which every chip still on the plate is sorted.  Chips that fall off are
reported (goal: none).

Prediction: the flat-disc Coulomb model of each jet's displacement of the focused chip and of
the others (no collisions); simulation: the MuJoCo rollout through the voice-coil model.
"""

from __future__ import annotations

import numpy as np

from feedsim.contact.upm import MU_PART
from feedsim.errors import InputError
from feedsim.scenario import Check, Param, Scenario, ScenarioResult
from feedsim.upm import parts, runs
from feedsim.upm import sort_planner as planner
from feedsim.upm.discs import CHIP_LIGHT

GOAL_TIME_S = 30.0  # the goal (the paper sorts in about 30 s)
CHIP_R = CHIP_LIGHT.radius_m
START_GAP_M = 0.01  # chips start at least 1 cm apart (rim to rim)
EDGE_INSET_M = 0.01  # a chip outside the safe box is sent back to 1 cm inside it
MIN_JET_DISTANCE_M = 1e-4  # a chip closer than this to its goal gets no jet
REFRESH_S = 0.01  # with a stale pipelined frame and nothing to do, rest this long and re-track


def run(ctx) -> ScenarioResult:
    p = ctx.params
    n = p.n_chips
    if p.goal_x_m <= p.done_x_m:
        raise InputError(f"goal_x_m ({p.goal_x_m}) must exceed done_x_m ({p.done_x_m})")
    shades = np.array(["light" if i % 2 == 0 else "dark" for i in range(n)])
    layout = runs.random_layout(ctx.rng, n, p.start_half_m, 2 * CHIP_R + START_GAP_M, what="chips")
    side = np.where(shades == "light", 1.0, -1.0)

    def add(root):
        for i in range(n):
            parts.add_chip(root, name=f"chip{i}_{shades[i]}", xy_m=layout[i], shade=shades[i])
        return [f"chip{i}_{shades[i]}" for i in range(n)]

    settings = runs.jet_settings(p, safe_half_m=p.safe_half_m)
    run_ = runs.prepare_run(ctx, add, settings=settings, coil_spread=p.coil_spread, tracking_noise_m=p.tracking_noise_m)
    sim, plant, man = run_.sim, run_.plant, run_.manipulator
    goals = planner.SortGoals(
        done_x_m=p.done_x_m,
        goal_x_m=p.goal_x_m,
        goal_y_m=p.goal_y_m,
        safe_half_m=p.safe_half_m,
        edge_inset_m=EDGE_INSET_M,
        chip_radius_m=CHIP_R,
        clearance_m=p.pass_clearance_m,
    )
    t0 = sim.time_s
    fell = np.zeros(n, bool)
    edge_jets = 0
    sorted_at = None

    def all_sorted() -> bool:
        return bool(np.all(planner.is_sorted(plant.part_xy(), side, goals) | fell))

    while sim.time_s - t0 < p.max_time_s and sorted_at is None:
        progressed = False
        for i in range(n):
            if fell[i] or sim.time_s - t0 >= p.max_time_s:
                continue
            frame = man.frame()
            xy = frame[i]
            goal = planner.chip_goal(frame, side, i, goals)
            if goal is None:
                continue
            err = goal - xy
            dist = float(np.hypot(*err))
            if dist < MIN_JET_DISTANCE_M:
                continue
            edge_jets += int(np.any(np.abs(xy) > p.safe_half_m))
            pairs = man.pairs_for(dist)
            runs.predict_jet(ctx, plant, i, goal, xy, err / dist, pairs, p.metres_per_pair)
            man.jet(i, xy, err / dist, pairs)
            now_xy = plant.part_xy()  # metrics over time: chips on their side (final: chips_sorted)
            sim.metrics(
                chips_sorted=float(np.sum((side * now_xy[:, 0] > 0) & ~fell)),
                max_abs_coordinate_m=float(np.max(np.abs(now_xy[~fell]))) if (~fell).any() else float("nan"),
            )
            progressed = True
            lost = ~plant.parts_on_plate() & ~fell
            if lost.any():
                sim.event("fell_off", parts=[plant.part_names[k] for k in np.flatnonzero(lost)])
            fell |= lost
            if all_sorted():
                sorted_at = sim.time_s - t0
                break
        if not progressed:  # every chip sorted by the tracked frame
            if all_sorted():
                sorted_at = sim.time_s - t0
            else:
                man.settle(REFRESH_S)  # stale pipelined frame: let it refresh
                man.refresh_frame()
    elapsed = sim.time_s - t0
    xy = plant.part_xy()
    n_sorted = int(np.sum((side * xy[:, 0] > 0) & ~fell))
    max_abs = float(np.max(np.abs(xy[~fell]))) if (~fell).any() else float("nan")
    pred_metrics, pred_checks, pred_note = runs.prediction_report(
        man.history,
        p.n_predict,
        p.rho_m,
        MU_PART,
        plant.params.timestep_s,
        settings.freq_hz,
        radius_m=CHIP_R,
        coast_s=settings.gap_s,
        gravity_m_s2=plant.gravity_m_s2(),
        part="chip",
        # Flat-disc Coulomb vs MuJoCo, focused chip: measured within 3.5 % on seeds 0-7 (0.5-2.5 %
        # but seed 0's 3.5 %; docs/upm.md, "Sort: oncoming chips"); 5 % leaves room for the chip
        # collisions the model does not have.
        along_rel_tol=0.05,
        # Cross-talk ratio: measured within 0.019 on seeds 0-7 (chip-chip contacts add 0.003-0.019);
        # 0.03 absolute is 1.6x that.
        crosstalk_tol=0.03,
    )
    sort_time = float(sorted_at) if sorted_at is not None else float("inf")
    metrics = {
        "sort_time_s": sort_time,
        "elapsed_sim_s": float(elapsed),
        "chips_sorted": float(n_sorted),
        "chips_fell_off": float(fell.sum()),
        "edge_recovery_jets": float(edge_jets),
        "max_abs_coordinate_m": max_abs,
        "jets": float(len(man.history)),
        **pred_metrics,
    }
    checks = [
        Check("sort_time_s", GOAL_TIME_S, sort_time, f"<= {GOAL_TIME_S} s", bool(sort_time <= GOAL_TIME_S)),
        Check("no_chip_fell_off", 0, int(fell.sum()), 0, bool(not fell.any())),
        Check("chips_on_correct_half", n - int(fell.sum()), n_sorted, 0, bool(n_sorted == n - int(fell.sum()))),
        *pred_checks,
    ]
    notes = [
        f"{len(man.history)} jets ({edge_jets} bringing chips back from the edge band); sorted in "
        f"{sort_time:.1f} s simulated (paper: about 30 s); {int(fell.sum())} chip(s) fell off the plate.",
        pred_note,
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
        Param("start_half_m", float, 0.15, unit="m", help="chips start in [-h, h]^2", minimum=0.03, maximum=0.15),
        Param(
            "done_x_m",
            float,
            0.05,
            unit="m",
            help="a chip is sorted at |x| >= this on its side",
            minimum=0.0,
            maximum=0.15,
        ),
        Param("goal_x_m", float, 0.1, unit="m", help="jets aim at x = +-this", minimum=0.0, maximum=0.15),
        Param("goal_y_m", float, 0.12, unit="m", help="jets keep |y| <= this", minimum=0.0, maximum=0.15),
        Param(
            "pass_clearance_m",
            float,
            planner.PASS_CLEARANCE_M,
            unit="m",
            help="rim-to-rim clearance of a detour past an oncoming chip of the other shade (0: none)",
            minimum=0.0,
            maximum=0.1,  # a 10 cm detour is wider than the 16 cm focus circle's half
        ),
        Param(
            "safe_half_m",
            float,
            0.155,
            unit="m",
            help="jets bring chips back inside |x|, |y| <= this",
            minimum=0.05,
            maximum=0.18,
        ),
        *runs.jet_params(amplitude_m_s=0.4, rho_m=0.08, max_pairs=4, metres_per_pair=0.006, what="chip"),
        *runs.hardware_params(n_predict=12, max_time_s=60.0),
    ),
    run=run,
)
