"""Runner and recording overhead on drop-test (foundation issue, item 8).

Measures, in one run on the same machine:
  bare      a Python loop of mujoco.mj_step over the drop-test model (the baseline)
  runner    feedsim's Simulation.run over the same model and step count, with the
            drop-test's per-frame work (settle predicate, two metrics), no recording
  recorded  the same with the MCAP recorder attached (/tf at 100 Hz, metrics, events)
and prints runner/bare (goal <= 1.2) and recorded/runner (goal <= 1.1).

The part is dropped and then left to lie for the whole duration (settling is
never declared), so every variant steps exactly the same number of steps.
Usage: python benchmarks/bench_runner.py [--duration 5] [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from feedsim.recording.reader import read_recording  # noqa: E402
from feedsim.recording.writer import Recorder  # noqa: E402
from feedsim.runner import run_scenario  # noqa: E402
from feedsim.sim.scene import CompiledScene  # noqa: E402
from feedsim.sim.simulation import Simulation  # noqa: E402


def _scene(tmp: Path, part: str) -> tuple[CompiledScene, float]:
    t0 = time.perf_counter()
    summary = run_scenario("drop-test", seed=7, overrides={"part": part}, out=tmp / "ref.mcap")
    full_wall = time.perf_counter() - t0
    rec = read_recording(summary["recording"])
    model = mujoco.MjModel.from_xml_string(rec.model_xml, rec.assets)
    return CompiledScene(model, rec.model_xml, rec.assets), full_wall


def bare(scene: CompiledScene, nstep: int) -> float:
    m = scene.model
    d = mujoco.MjData(m)
    t0 = time.perf_counter()
    for _ in range(nstep):
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0


def runner(scene: CompiledScene, nstep: int, recorder: Recorder | None) -> float:
    sim = Simulation(scene, recorder=recorder)
    body = sim.data.body("part")

    def at_rest(s: Simulation) -> bool:  # the drop-test's per-frame work
        v = float(np.linalg.norm(body.cvel[3:]))
        w = float(np.linalg.norm(body.cvel[:3]))
        s.metrics(part_speed_m_s=v, part_angular_speed_rad_s=w)
        return False

    t0 = time.perf_counter()
    sim.run(nstep * sim.timestep_s, until=at_rest)
    sim.event("done")
    if recorder is not None:
        recorder.commit()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=5.0, help="simulated seconds per rollout")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--part", default="l-block")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        scene, full_wall = _scene(tmp, args.part)
        nstep = int(round(args.duration / scene.model.opt.timestep))
        t_bare, t_run, t_rec = [], [], []
        for i in range(args.repeats):
            t_bare.append(bare(scene, nstep))
            t_run.append(runner(scene, nstep, None))
            with Recorder(tmp / f"r{i}.mcap") as rec:
                t_rec.append(runner(scene, nstep, rec))
        b, r, w = min(t_bare), min(t_run), min(t_rec)
        size = (tmp / "r0.mcap").stat().st_size
    print(f"drop-test ({args.part}), {nstep} steps of {scene.model.opt.timestep:g} s, best of {args.repeats}")
    print(f"  full run_scenario (setup + settle + recording): {full_wall * 1e3:8.1f} ms")
    print(f"  bare mj_step loop                             : {b * 1e3:8.1f} ms  ({nstep / b:,.0f} steps/s)")
    print(f"  feedsim runner, no recording                  : {r * 1e3:8.1f} ms  ({nstep / r:,.0f} steps/s)")
    print(f"  feedsim runner, recording to MCAP             : {w * 1e3:8.1f} ms  ({size / 1024:.0f} KiB)")
    frames = nstep // int(round(0.01 / scene.model.opt.timestep))
    print(f"  runner overhead    runner / bare    = {r / b:.3f}  (goal <= 1.2)")
    print(f"  recording overhead recorded / runner = {w / r:.3f}  (goal <= 1.1)")
    print(f"  recording cost per 100 Hz frame      = {(w - r) / frames * 1e6:.1f} us "
          f"(physics per frame: {b / frames * 1e6:.1f} us; the ratio falls as models get heavier or steps smaller)")


if __name__ == "__main__":
    main()
