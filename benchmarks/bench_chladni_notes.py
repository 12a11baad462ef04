"""Benchmark: the note library's build and the rates of every part under every note (the tracker's inner step).

Library build, per note, best of ``--repeats`` (CPU time of this process, wall in brackets):

- ``at once``: :func:`feedsim.chladni.notes.note_library` - every forced response from one set of modes and
  every 2 mm field table in real BLAS products (one BLAS thread), what the CLI and the scenario use;
- baseline ``one by one``: ``forced_response`` and ``ModalField._table`` per note (``--baseline-notes`` of
  them, the construction the library used before), per note.

Rates: for the three scenario parts (square, triangle, R20) at fixed poses, the pose rates ``(K, 3, 3)``
under all K notes of the library:

- ``stacked``: :meth:`feedsim.chladni.notes.PathTracker.rates` - the library's tables stacked and a
  fixed 1.5 mm cell quadrature of each part, all notes in one numpy pass (what the tracker uses);
- baseline ``per note``: :meth:`feedsim.chladni.notes.NotePredictor.rates` - the adaptive edge
  quadrature of each note in turn (the predictor's; the reference for the error).

Also times one NNLS duration fit (:meth:`PathTracker.durations`).  Prints the load average.

Usage: .venv/bin/python benchmarks/bench_chladni_notes.py [--notes 256] [--baseline-notes 32] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from _timing import best_of  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

from feedsim.chladni.modal_field import ModalField, forced_response
from feedsim.chladni.notes import LIBRARY_SPACING_M, NotePredictor, PathTracker, _library_drive, note_library
from feedsim.chladni.plate_modes import plate_modes
from feedsim.planar import builtin_part


def _cpu(fn, repeats):
    best = (np.inf, np.inf, None)
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        out = fn()
        c, w = time.process_time() - c, time.perf_counter() - w
        if c < best[0]:
            best = (c, w, out)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--notes", type=int, default=256)
    ap.add_argument("--baseline-notes", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    plate_modes(2)  # the modes are cached per process: not part of either build
    band = (8.0, 800.0)
    c_new, w_new, library = _cpu(lambda: note_library(count=a.notes, band_hz=band), a.repeats)
    freqs = np.geomspace(band[0], band[1], a.baseline_notes)

    def one_by_one():
        for f in freqs:
            resp = forced_response(2, float(f), drive=_library_drive(2))
            ModalField(resp, table_spacing_m=LIBRARY_SPACING_M)._table()

    c_old, w_old, _ = _cpu(one_by_one, a.repeats)
    per_new, per_old = c_new / a.notes, c_old / a.baseline_notes
    print(f"{'library build':<14} {'ms/note cpu':>12} {'(wall)':>9} {'vs one by one':>14}")
    print(f"{'at once':<14} {per_new * 1e3:>12.2f} {w_new / a.notes * 1e3:>9.2f} {per_old / per_new:>13.1f}x")
    print(f"{'one by one':<14} {per_old * 1e3:>12.2f} {w_old / a.baseline_notes * 1e3:>9.2f} {1.0:>13.1f}x")
    print(f"library of {a.notes} notes: {c_new:.2f} s cpu ({w_new:.2f} s wall)")

    parts = [builtin_part(n) for n in ("square", "triangle", "R20")]
    tracker, predictor = PathTracker(library, parts), NotePredictor(library, parts)
    q = np.array([[-0.13, -0.12, 0.0], [0.0, 0.10, 0.5], [0.15, -0.08, -1.0]])
    t_fast, fast = best_of(lambda: tracker.rates(q), a.repeats)
    t_slow, slow = best_of(lambda: predictor.rates(q), a.repeats)
    err = float(np.abs(fast[..., :2] - slow[..., :2]).max() / np.abs(slow[..., :2]).max())
    wanted = np.array([[0.002, 0.002], [-0.002, -0.002], [-0.002, 0.002]])
    t_fit, _ = best_of(lambda: tracker.durations(q, wanted), a.repeats)
    print(f"{'rates':<10} {'s per call':>11} {'notes/s':>10} {'vs per note':>12} {'error / max speed':>18}")
    print(f"{'stacked':<10} {t_fast:>11.4f} {a.notes / t_fast:>10.0f} {t_slow / t_fast:>11.1f}x {err:>18.2e}")
    print(f"{'per note':<10} {t_slow:>11.4f} {a.notes / t_slow:>10.0f} {1.0:>11.1f}x {'reference':>18}")
    print(f"NNLS duration fit (rates included): {t_fit:.4f} s")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
