"""Monte-Carlo: rest-pose frequencies of simulated drops vs trimesh's quasi-static probabilities.

For each built-in part, N seeded drops (drop-test, no recording) from two heights: 0 m
(released just clear of the plate: the quasi-static situation the prediction models) and
the scenario default.  Prints predicted and simulated frequency per stable-pose height
class and their total-variation distance, with the sampling-noise scale sqrt(K / N) / 2
for comparison.  Usage: python benchmarks/bench_drop_statistics.py [--drops 200]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from feedsim.parts3d import builtin_names, load_part3d  # noqa: E402
from feedsim.parts3d.stable import stable_poses  # noqa: E402
from feedsim.parts3d.statistics import group_by_height, total_variation  # noqa: E402
from feedsim.runner import run_scenario  # noqa: E402


def drop_frequencies(part: str, drops: int, height_m: float | None) -> np.ndarray:
    """Rest-pose index frequencies over ``drops`` seeded drops."""
    poses = stable_poses(load_part3d(part))
    counts = np.zeros(len(poses))
    overrides = {"part": part}
    if height_m is not None:
        overrides["drop_height_m"] = str(height_m)
    for seed in range(drops):
        s = run_scenario("drop-test", seed=seed, overrides=overrides, record=False)
        counts[s["metrics"]["rest_pose_index"]] += 1
    return counts / drops


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drops", type=int, default=200)
    ap.add_argument("--parts", nargs="*", default=builtin_names())
    args = ap.parse_args()
    for part in args.parts:
        poses = stable_poses(load_part3d(part))
        h = np.array([p.height_m for p in poses])
        classes, pred = group_by_height(h, np.array([p.probability for p in poses]))
        noise = 0.5 * np.sqrt(len(classes) / args.drops)
        for height, label in ((0.0, "drop 0 mm"), (None, "default drop")):
            t0 = time.perf_counter()
            _, sim = group_by_height(h, drop_frequencies(part, args.drops, height))
            wall = time.perf_counter() - t0
            tv = total_variation(pred, sim)
            print(f"{part:<12} {label:<13} TV = {tv:.3f} (noise scale {noise:.3f})  "
                  f"predicted {np.round(pred, 3).tolist()}  simulated {np.round(sim, 3).tolist()}  "
                  f"[{args.drops} drops, {wall:.1f} s]")


if __name__ == "__main__":
    main()
