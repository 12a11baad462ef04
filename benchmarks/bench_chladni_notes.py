"""Benchmark: rates of every part under every note (the path tracker's inner step).

For the three scenario parts (square, triangle, R20) at fixed poses, the pose rates ``(K, 3, 3)`` under
all K notes of a library (8..800 Hz, set-up 2) by:

- ``stacked``: :meth:`feedsim.chladni.notes.PathTracker.rates` - the library's tables stacked and a
  fixed 1.5 mm cell quadrature of each part, all notes in one numpy pass (what the tracker uses);
- baseline ``per note``: :meth:`feedsim.chladni.notes.NotePlanner.rates` - the adaptive edge
  quadrature of each note in turn (what the greedy planner uses; the reference for the error).

Also times one NNLS duration fit (:meth:`PathTracker.durations`).  Best of ``--repeats``.

Usage: .venv/bin/python benchmarks/bench_chladni_notes.py [--notes 256] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _timing import best_of  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

from feedsim.chladni.notes import NotePlanner, PathTracker, note_library
from feedsim.planar import builtin_part


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--notes", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    t = time.perf_counter()
    library = note_library(count=a.notes, band_hz=(8.0, 800.0))
    print(f"library: {a.notes} notes built in {time.perf_counter() - t:.1f} s")
    parts = [builtin_part(n) for n in ("square", "triangle", "R20")]
    tracker, planner = PathTracker(library, parts), NotePlanner(library, parts)
    q = np.array([[-0.13, -0.12, 0.0], [0.0, 0.10, 0.5], [0.15, -0.08, -1.0]])
    t_fast, fast = best_of(lambda: tracker.rates(q), a.repeats)
    t_slow, slow = best_of(lambda: planner.rates(q), a.repeats)
    err = float(np.abs(fast[..., :2] - slow[..., :2]).max() / np.abs(slow[..., :2]).max())
    wanted = np.array([[0.002, 0.002], [-0.002, -0.002], [-0.002, 0.002]])
    t_fit, _ = best_of(lambda: tracker.durations(q, wanted), a.repeats)
    print(f"{'path':<10} {'s per call':>11} {'notes/s':>10} {'vs per note':>12} {'error / max speed':>18}")
    print(f"{'stacked':<10} {t_fast:>11.4f} {a.notes / t_fast:>10.0f} {t_slow / t_fast:>11.1f}x {err:>18.2e}")
    print(f"{'per note':<10} {t_slow:>11.4f} {a.notes / t_slow:>10.0f} {1.0:>11.1f}x {'reference':>18}")
    print(f"NNLS duration fit (rates included): {t_fit:.4f} s")


if __name__ == "__main__":
    main()
