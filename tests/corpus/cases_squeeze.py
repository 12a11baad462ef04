"""Corpus rows for ``feedsim squeeze equilibria|plan|plot`` (README.md).

Planar part files (malformed, self-intersecting, too large for the exact analysis) and plot
outputs (checked before any work, written atomically).  Issue 9's defects are tagged ``#N``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from corpus_case import DIR, Case

EQ = ("squeeze", "equilibria")
PLAN = ("squeeze", "plan")
PLOT = ("squeeze", "plot")
PREV = b"an earlier plot, which a failed run must leave alone"


def _polygon(n: int):
    def write(path: Path) -> None:
        v = [[0.02 * math.cos(2 * math.pi * i / n), 0.02 * math.sin(2 * math.pi * i / n)] for i in range(n)]
        path.write_text(json.dumps({"vertices": v}), encoding="utf-8")

    return write


def make_files(tmp: Path) -> None:
    """The malformed part files the short rows name."""
    (tmp / "garbage.json").write_text("{not json", encoding="utf-8")
    (tmp / "bowtie.json").write_text('{"vertices": [[0, 0], [0.02, 0.02], [0.02, 0], [0, 0.02]]}', encoding="utf-8")
    (tmp / "line.json").write_text('{"vertices": [[0, 0], [0.01, 0], [0.02, 0]]}', encoding="utf-8")
    (tmp / "repeat.json").write_text('{"vertices": [[0, 0], [0.02, 0], [0.02, 0], [0, 0.02]]}', encoding="utf-8")
    (tmp / "fields.json").write_text('{"name": "x", "vertices": [[0, 0], [1, 0], [0, 1]], "colour": "red"}',
                                     encoding="utf-8")
    (tmp / "hole-out.json").write_text(json.dumps({"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]],
                                                   "holes": [[[2, 2], [3, 2], [3, 3]]]}), encoding="utf-8")
    (tmp / "part.stl").write_bytes(b"solid x\nendsolid x\n")


CASES: list = [
    ("eq-unknown-part", [*EQ, "no-such-part"], "unknown part"),
    ("eq-missing-file", [*EQ, "{tmp}/missing.json"], "no such file"),
    ("eq-malformed-json", [*EQ, "{tmp}/garbage.json"], "malformed JSON"),
    ("eq-bowtie", [*EQ, "{tmp}/bowtie.json"], "self-intersecting at vertex 2"),
    ("eq-collinear", [*EQ, "{tmp}/line.json"], "all vertices on one line"),
    ("eq-repeated-vertex", [*EQ, "{tmp}/repeat.json"], "repeated vertex"),
    ("eq-unknown-field", [*EQ, "{tmp}/fields.json"], "unknown field 'colour'"),
    ("eq-hole-outside", [*EQ, "{tmp}/hole-out.json"], "outside the outer boundary"),
    ("eq-mesh-part", [*EQ, "{tmp}/part.stl"], "3-D mesh"),
    ("eq-bad-model", [*EQ, "R10", "--model", "magnet"], "--model"),
    ("eq-empty-name", [*EQ, ""], "empty name"),
    Case("eq-directory", [*EQ, "{tmp}/d.json"], stderr="is a directory", files={"d.json": DIR}),  # 12
    Case("eq-deep-json", [*EQ, "{tmp}/deep.json"], stderr="nested too deeply",  # 11
         files={"deep.json": "[" * 50_000 + "]" * 50_000}),
    Case("eq-10k-circle-refused", [*EQ, "{tmp}/c.json"], stderr="at most 256 vertices",  # 1: was killed at 24 GB
         files={"c.json": _polygon(10_000)}, subprocess=True, memory_mb=1500),
    Case("plan-5k-circle-refused", [*PLAN, "{tmp}/c.json"], stderr="at most 256 vertices",  # 1: was 16.6 GB
         files={"c.json": _polygon(5_000)}, subprocess=True, memory_mb=1500, slow=True),
    ("plan-unknown-part", [*PLAN, "no-such-part"], "unknown part"),
    ("plan-bowtie", [*PLAN, "{tmp}/bowtie.json"], "self-intersecting"),
    # -- plot outputs -------------------------------------------------------------------------
    ("plot-missing-out", [*PLOT, "R10"], "--out"),
    ("plot-wrong-suffix", [*PLOT, "R10", "--out", "{tmp}/p.jpg"], ".png or .svg"),
    ("plot-proc", [*PLOT, "R10", "--out", "/proc/p.png"], "cannot write in /proc"),
    ("plot-missing-folder", [*PLOT, "R10", "--out", "{tmp}/no/p.png"], "does not exist"),
    Case("plot-out-directory", [*PLOT, "R10", "--out", "{tmp}/d.png"], stderr="is a directory", files={"d.png": DIR}),
    Case("plot-kept-on-bad-part", [*PLOT, "{tmp}/bowtie.json", "--out", "{tmp}/p.png"], stderr="self-intersecting",
         files={"p.png": PREV}, unchanged=("p.png",)),
    Case("plot-written", [*PLOT, "R10", "--out", "{tmp}/p.svg"], exit=0, stdout="wrote", present=("p.svg",)),
]
