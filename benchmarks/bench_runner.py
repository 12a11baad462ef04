"""Runner and recording overhead on drop-test (foundation issue, item 8).

Measures, in one run on the same machine:
  bare      a Python loop of mujoco.mj_step over the drop-test model (the baseline)
  runner    feedsim's Simulation.run over the same model and step count, with the
            drop-test's per-frame work (settle predicate, two metrics), no recording
  recorded  the same with an MCAP recorder attached (/tf at 100 Hz, metrics, events), for
            each candidate writer, side by side in the same run (interleaved repeats):
              thread   the recorder before issue 8: per-record encoding on a background
                       thread, mcap package (feedsim.recording.backends.ThreadRecorder)
              process  the same encoding in a forked writer process fed batches of NumPy
                       pose arrays through a pipe (feedsim.recording.backends.ProcessRecorder)
              sdk      the thread writing through foxglove-sdk's MCAP writer (Rust)
                       (feedsim.recording.backends.SdkRecorder)
              bulk-sdk no thread: poses and metrics copied into buffers per frame, /tf and
                       metrics encoded in bulk at commit, then written through foxglove-sdk
                       one message per call (feedsim.recording.backends.BulkSdkRecorder)
              bulk     the default Recorder (kept): the same buffering and bulk encoding (/tf
                       vectorised, metrics by orjson over NumPy arrays), and the Message records
                       of all messages built at once with NumPy into the mcap package's writer
                       (feedsim.recording.mcap_bulk.BulkWriter, zstd level 1); its bytes equal
                       the thread's
and prints runner/bare (goal <= 1.2); per candidate the recording's cost per phase (setup: the
recorder made, metadata, model attachment, first frame; run: the per-frame work; commit: encoding,
MCAP, rename), recorded/runner (goal <= 1.1) in CPU and in wall time, run + commit and setup + run +
commit, as 'best' (best of the repeats over the best of as many runner runs, those measured just
before them) and 'paired' (median of each repeat over the runner run just before it); and whether
each candidate writes the same channels and payloads as the thread and the same bytes twice for
the same seed.  The last line, RESULT, is the default Recorder's CPU-time ratio with the setup
counted (met only if best and paired both are), run + commit, wall time, the figure of the earlier
versions of this benchmark (best over the best of *all* runner runs: more runner runs than
repeats, so biased against the recorder) and the machine's load.
--callgrind adds the instruction ratio (valgrind, two child processes, minutes; independent of
the load): setup + run + commit of a recorded run over a runner run.

The part is dropped and then left to lie for the whole duration (settling is
never declared), so every variant steps exactly the same number of steps.
The process is pinned to one CPU (--no-pin: not); the writer process of the 'process' candidate
shares it, so that candidate's wall time overlaps nothing (its CPU time is the same either way).
The candidates are interleaved repeat by repeat, except the 'process' one: its fork leaves this
process's pages copy-on-write, and the faults that follow would land on the next candidates'
runs, so its repeats come after the others', each after an unmeasured runner run.
Usage: python benchmarks/bench_runner.py [--duration 5] [--repeats 40] [--only bulk,thread] [--callgrind]
       [--no-pin]
"""

from __future__ import annotations

import argparse
import functools
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from feedsim.recording.backends import (  # noqa: E402
    BulkSdkRecorder,
    ProcessRecorder,
    SdkRecorder,
    ThreadRecorder,
)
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


def _clock() -> tuple[float, float]:
    """(wall s, CPU s of this process and its reaped children): CPU time is what the work costs,
    whatever else the machine is running; wall time is what a user waits."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.perf_counter(), time.process_time() + ch.ru_utime + ch.ru_stime


def _faults() -> int:
    """Page faults of this process so far (minor and major)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_minflt + r.ru_majflt


def _since(start: tuple[float, float]) -> tuple[float, float]:
    now = _clock()
    return now[0] - start[0], now[1] - start[1]


def bare(scene: CompiledScene, nstep: int) -> tuple[float, float]:
    m = scene.model
    d = mujoco.MjData(m)
    t0 = _clock()
    for _ in range(nstep):
        mujoco.mj_step(m, d)
    return _since(t0)


def runner(scene: CompiledScene, nstep: int, recorder: Recorder | None) -> tuple[float, ...]:
    """(wall s, CPU s) of the run, of the commit (0 without a recorder) and of the setup before
    the run (MjData and the first mj_forward; with a recorder also its metadata, the model
    attachment and the first frame, whatever a recorder does with them at once)."""
    t_setup = _clock()
    if recorder is not None:
        recorder.write_metadata({"scenario": "bench", "seed": 7, "parameters": {}})
    sim = Simulation(scene, recorder=recorder)
    body = sim.data.body("part")
    setup = _since(t_setup)

    def at_rest(s: Simulation) -> bool:  # the drop-test's per-frame work
        v = float(np.linalg.norm(body.cvel[3:]))
        w = float(np.linalg.norm(body.cvel[:3]))
        s.metrics(part_speed_m_s=v, part_angular_speed_rad_s=w)
        return False

    t0 = _clock()
    sim.run(nstep * sim.timestep_s, until=at_rest)
    sim.event("done")
    run = _since(t0)
    t1 = _clock()
    if recorder is not None:
        recorder.commit()  # a writer process is reaped here: its CPU time counts
    return (*run, *_since(t1), *setup)


CANDIDATES = {"thread": ThreadRecorder, "process": ProcessRecorder, "sdk": SdkRecorder, "bulk-sdk": BulkSdkRecorder,
              "bulk": Recorder}  # fmt: skip
FORKING = {"process"}  # candidates that fork this process: measured after the others (see main)


def _same_content(a: Path, b: Path) -> bool:
    ra, rb = read_recording(a), read_recording(b)
    return (ra.tf_payloads == rb.tf_payloads and ra.events == rb.events and ra.metadata == rb.metadata
            and ra.scene_payload == rb.scene_payload and ra.model_xml == rb.model_xml
            and {k: v[1].tolist() for k, v in ra.metrics.items()} == {k: v[1].tolist() for k, v in rb.metrics.items()})


def _callgrind_child(mode: str, duration: float, part: str) -> None:
    """Under callgrind: one runner (``mode`` runner) or recorded run (Recorder made, setup, run,
    commit) inside ``functools.reduce``, the only code callgrind counts (--toggle-collect)."""
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        scene, _ = _scene(tmp, part)
        nstep = int(round(duration / scene.model.opt.timestep))

        def once(_a: object = None, _b: object = None) -> None:
            if mode == "runner":
                runner(scene, nstep, None)
            else:
                with Recorder(tmp / "cg.mcap") as rec:
                    runner(scene, nstep, rec)

        once()  # warm: lazy imports, caches
        functools.reduce(once, [0], None)


def callgrind_ratio(duration: float, part: str, cpus: set[int] | None = None) -> None:
    """Instructions (callgrind) of a recorded run over a runner run, each with its setup; both
    measured in parallel child processes, allowed ``cpus`` (None: this process's CPUs).  Deterministic:
    unaffected by the machine's load."""
    if shutil.which("valgrind") is None:
        print("  callgrind: valgrind not found, skipped")
        return
    procs = {}
    for mode in ("runner", "recorded"):
        cmd = ["valgrind", "--tool=callgrind", "--toggle-collect=functools_reduce", "--callgrind-out-file=/dev/null",
               sys.executable, __file__, "--callgrind-child", mode, "--duration", str(duration),
               "--part", part]  # fmt: skip
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        unpin = None if cpus is None else (lambda: os.sched_setaffinity(0, cpus))  # (instruction counts: any CPU)
        procs[mode] = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                                       preexec_fn=unpin)  # fmt: skip
    counts = {}
    for mode, proc in procs.items():
        err = proc.communicate()[1]
        found = re.findall(r"Collected\s*:\s*(\d+)", err)
        if proc.returncode != 0 or not found:
            print(f"  callgrind: the {mode} child failed (exit {proc.returncode})")
            return
        counts[mode] = int(found[-1])
    ratio = counts["recorded"] / counts["runner"]
    print(f"  callgrind instructions (setup + run + commit): runner {counts['runner'] / 1e6:.1f} M, recorded "
          f"{counts['recorded'] / 1e6:.1f} M -> recorded / runner = {ratio:.4f}  (goal <= 1.1)")


def _pin() -> tuple[int, set[int]] | None:
    """Keep this process (and a writer process it forks) on one CPU, the last it may use (the
    first takes most interrupts): a move to another CPU mid-run leaves the caches behind, which
    costs the recorder's cold code more than the physics and spreads both.  Returns the CPU and
    the CPUs the process could use before (None where affinity cannot be set)."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    allowed = os.sched_getaffinity(0)
    cpu = max(allowed)
    os.sched_setaffinity(0, {cpu})
    return cpu, allowed


def _stats(rows: list[tuple[float, ...]], before: list[tuple[float, ...]]) -> dict[str, float]:
    """Ratios of one candidate's repeats ``rows`` (runner tuples) over the runner runs measured
    just before each (``before``, as many): for CPU (c) and wall (w) time, run + commit (rc) and
    setup + run + commit (src); best of the repeats over best of the same number of runner runs,
    and the median over repeats of each repeat's ratio to its own runner run (paired)."""
    out: dict[str, float] = {}
    for k, clock in ((1, "c"), (0, "w")):
        rc = [x[k] + x[2 + k] for x in rows]
        src = [x[k] + x[2 + k] + x[4 + k] for x in rows]
        base_rc = [x[k] for x in before]
        base_src = [x[k] + x[4 + k] for x in before]
        out[f"{clock}_rc_best"] = min(rc) / min(base_rc)
        out[f"{clock}_src_best"] = min(src) / min(base_src)
        out[f"{clock}_rc_paired"] = float(np.median(np.divide(rc, base_rc)))
        out[f"{clock}_src_paired"] = float(np.median(np.divide(src, base_src)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=5.0, help="simulated seconds per rollout")
    ap.add_argument("--repeats", type=int, default=40,
                    help="interleaved repeats (at 15 the best-of statistic moved by 0.05-0.2 between runs)")
    ap.add_argument("--part", default="l-block")
    ap.add_argument("--only", default=",".join(CANDIDATES), help="comma-separated candidates (default: all)")
    ap.add_argument("--callgrind", action="store_true", help="also count instructions with valgrind (minutes)")
    ap.add_argument("--no-pin", action="store_true", help="let the scheduler move the process between CPUs")
    ap.add_argument("--callgrind-child", choices=("runner", "recorded"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.callgrind_child:
        _callgrind_child(args.callgrind_child, args.duration, args.part)
        return
    pin = None if args.no_pin else _pin()
    pinned = None if pin is None else pin[0]
    names = [n for n in args.only.split(",") if n]
    if not names or any(n not in CANDIDATES for n in names):
        ap.error(f"--only: choose from {', '.join(CANDIDATES)}")
    if "thread" not in names:
        names.insert(0, "thread")  # the reference for 'same channels and payloads'
    load0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        scene, full_wall = _scene(tmp, args.part)
        nstep = int(round(args.duration / scene.model.opt.timestep))
        t_bare, t_run = [], []  # (wall s, CPU s) per repeat; runner tuples
        t_rec: dict[str, list[tuple[float, ...]]] = {k: [] for k in names}
        t_before: dict[str, list[tuple[float, ...]]] = {k: [] for k in names}  # the runner run just before

        faults: dict[str, list[int]] = {k: [] for k in names}  # page faults of each recorded run (this process)

        def measure(name: str, i: int) -> None:
            before = runner(scene, nstep, None)
            t_run.append(before)
            f0 = _faults()
            t_open = _clock()
            with CANDIDATES[name](tmp / f"{name}{i}.mcap") as rec:  # the temporary file (a process: the fork)
                opened = _since(t_open)
                run = runner(scene, nstep, rec)
                t_rec[name].append((*run[:4], run[4] + opened[0], run[5] + opened[1]))
            faults[name].append(_faults() - f0)
            t_before[name].append(before)

        for i in range(args.repeats):
            t_bare.append(bare(scene, nstep))
            t_run.append(runner(scene, nstep, None))
            for name in names:
                if name not in FORKING:
                    measure(name, i)
        # A fork leaves every writable page of this process write-protected (copy-on-write) after the
        # child has gone: whatever writes a page next takes a fault for it (some 140 per recording of
        # the default when it followed the process candidate in each repeat, against 1-2 without).
        # So the forking candidates come after the others, and an unmeasured runner run absorbs the
        # faults a repeat leaves before the next runner run measured against them.
        for name in (n for n in names if n in FORKING):
            for i in range(args.repeats):
                runner(scene, nstep, None)
                measure(name, i)
        same = {n: _same_content(tmp / "thread0.mcap", tmp / f"{n}0.mcap") for n in names}
        identical = {n: (tmp / f"{n}0.mcap").read_bytes() == (tmp / f"{n}1.mcap").read_bytes() for n in names}
        as_thread = {n: (tmp / f"{n}0.mcap").read_bytes() == (tmp / "thread0.mcap").read_bytes() for n in names}
        sizes = {n: (tmp / f"{n}0.mcap").stat().st_size for n in names}
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    frames = nstep // int(round(0.01 / scene.model.opt.timestep))

    def best(rows, k):  # k = 0 wall, 1 CPU
        return min(x[k] for x in rows)

    def median(rows, k):
        return float(np.median([x[k] for x in rows]))

    print(f"drop-test ({args.part}), {nstep} steps of {scene.model.opt.timestep:g} s, {frames} frames, "
          f"{args.repeats} interleaved repeats, {os.cpu_count()} CPUs, load average {load0:.1f} at the start, "
          f"{load:.1f} at the end; " + ("not pinned" if pinned is None else f"pinned to CPU {pinned}"))
    print("  CPU time: this process's and its reaped children's, all threads (what the work costs, whatever else")
    print("  the machine runs); wall time: what a user waits (a writer thread or process may overlap the run).")
    print(f"  full run_scenario (setup + settle + recording): {full_wall * 1e3:8.1f} ms wall")
    for label, rows in (("bare mj_step loop", t_bare), ("feedsim runner, no recording", t_run)):
        print(f"  {label:29s}: wall best {best(rows, 0) * 1e3:7.1f} ms median {median(rows, 0) * 1e3:7.1f} ms; "
              f"CPU best {best(rows, 1) * 1e3:7.1f} ms median {median(rows, 1) * 1e3:7.1f} ms")
    print(f"  runner overhead  runner / bare = wall {best(t_run, 0) / best(t_bare, 0):.3f}, "
          f"CPU {best(t_run, 1) / best(t_bare, 1):.3f}  (goal <= 1.2)")
    print("  recording cost per phase, CPU ms, median over repeats (setup and run: minus the runner run just before):")
    print("    setup = the recorder made (temporary file), metadata, model attachment, first frame;")
    print("    run = the recorder's per-frame work and its effect on the physics; commit = encoding, MCAP, rename")
    for n in names:
        rows, before = t_rec[n], t_before[n]
        d_setup = float(np.median([r[5] - b[5] for r, b in zip(rows, before, strict=True)]))
        d_run = float(np.median([r[1] - b[1] for r, b in zip(rows, before, strict=True)]))
        commit = median(rows, 3)
        print(f"    {n:8s} setup {d_setup * 1e3:5.2f} | run {d_run * 1e3:5.2f} | commit {commit * 1e3:5.2f} | sum "
              f"{(d_setup + d_run + commit) * 1e3:5.2f} ms against a runner run of {median(before, 1) * 1e3:5.1f} ms"
              f" (+ setup {median(before, 5) * 1e3:4.2f}); page faults {np.median(faults[n]):.0f}")
    print("  recorded / runner per candidate (goal <= 1.1); 'best': best of the repeats over the best of the same")
    print("  number of runner runs (those just before them); 'paired': median over repeats of (candidate / the runner")
    print("  run just before it).  run + commit, then setup + run + commit (what `feedsim run` pays):")
    stats = {n: _stats(t_rec[n], t_before[n]) for n in names}
    for n in names:
        st = stats[n]
        print(f"    {n:8s} CPU run+commit best {st['c_rc_best']:.3f} paired {st['c_rc_paired']:.3f}"
              f" | setup+run+commit best {st['c_src_best']:.3f} paired {st['c_src_paired']:.3f}"
              f" || wall run+commit best {st['w_rc_best']:.3f} paired {st['w_rc_paired']:.3f}"
              f" | setup+run+commit best {st['w_src_best']:.3f} paired {st['w_src_paired']:.3f}")
    for n in names:
        print(f"    {n:8s} {sizes[n] / 1024:.0f} KiB | same channels+payloads as thread: {same[n]}, same bytes per "
              f"seed: {identical[n]}, bytes == thread's: {as_thread[n]}")
    print(f"  (physics per 100 Hz frame: {best(t_bare, 1) / frames * 1e6:.1f} us CPU; the ratios fall as models get "
          "heavier or steps smaller)")
    if "bulk" in names:
        st = stats["bulk"]
        rows = t_rec["bulk"]
        # the statistic of the earlier versions of this benchmark: best of the repeats over the best of
        # every runner run of the session (more runner runs than repeats: biased against the recorder)
        legacy = min(x[1] + x[3] + x[5] for x in rows) / min(x[1] + x[5] for x in t_run)
        head = max(st["c_src_best"], st["c_src_paired"])
        verdict = "met" if head <= 1.1 else "NOT met"
        print(f"RESULT recorded / runner (default Recorder, CPU time, {args.repeats} repeats): setup + run + commit "
              f"best {st['c_src_best']:.3f} paired median {st['c_src_paired']:.3f} (vs the best of all {len(t_run)} "
              f"runner runs {legacy:.3f}); run + commit best {st['c_rc_best']:.3f} paired {st['c_rc_paired']:.3f}; "
              f"wall setup + run + commit paired {st['w_src_paired']:.3f}  (goal <= 1.1 with the setup, the larger "
              f"of best and paired: {verdict}; load average {load0:.1f} -> {load:.1f}; "
              f"{'not pinned' if pinned is None else 'pinned'})")
    if args.callgrind:
        callgrind_ratio(args.duration, args.part, None if pin is None else pin[1])


if __name__ == "__main__":
    main()
