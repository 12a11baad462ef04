"""Monte-Carlo: rest-pose frequencies of simulated drops vs trimesh's quasi-static probabilities.

For each built-in part, a sweep of N seeded drops (drop-test on the sweep engine, no
recordings, one worker per core) from two heights: 0 m (released just clear of the plate:
the quasi-static situation the prediction models) and the scenario default.  Prints predicted
and simulated frequency per stable-pose height class and their total-variation distance, with
the sampling-noise scale sqrt(K / N) / 2 for comparison.
Usage: python benchmarks/bench_drop_statistics.py [--drops 200] [--workers N] [--parts box ...]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from feedsim.parts3d import builtin_names  # noqa: E402
from feedsim.validation.drop_statistics import drop_rest_pose_study  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drops", type=int, default=200)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--parts", nargs="*", default=builtin_names())
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for part in args.parts:
            for height, label in ((0.0, "drop 0 mm"), (None, "default drop")):
                t0 = time.perf_counter()
                c, s = drop_rest_pose_study(
                    part,
                    range(args.drops),
                    drop_height_m=height,
                    workers=args.workers,
                    out=Path(tmp) / f"{part}-{label.replace(' ', '_')}.parquet",
                )
                wall = time.perf_counter() - t0
                print(
                    f"{part:<14} {label:<13} TV = {c.tv:.3f} (noise scale {c.noise_scale:.3f}, "
                    f"ratio {c.tv / c.noise_scale:.2f})  predicted {np.round(c.predicted, 3).tolist()}  "
                    f"simulated {np.round(c.simulated, 3).tolist()}  "
                    f"[{c.drops} drops, {s['errors']} errors, {s['workers']} workers, {wall:.1f} s]",
                    flush=True,
                )


if __name__ == "__main__":
    main()
