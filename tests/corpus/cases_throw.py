"""Bad-input cases for ``feedsim throw``: each row is (case id, argv, a fragment of the one-line error).

Every case must exit with status 2, one line on stderr, no traceback.  ``{tmp}`` in an argument is
replaced by a fresh temporary folder (malformed part files are written there by :func:`make_files`).
"""

from __future__ import annotations

from pathlib import Path

CYCLE = ["throw", "cycle"]
MAP = ["throw", "map"]
DESIGN = ["throw", "design"]

CASES: list[tuple[str, list[str], str]] = [
    ("cycle-unknown-part", [*CYCLE, "no-such-part"], "unknown part"),
    ("cycle-missing-file", [*CYCLE, "{tmp}/missing.json"], "no such file"),
    ("cycle-malformed-file", [*CYCLE, "{tmp}/garbage.json"], "malformed JSON"),
    ("cycle-self-intersecting", [*CYCLE, "{tmp}/bowtie.json"], "part file"),
    ("cycle-mesh-part", [*CYCLE, "{tmp}/part.stl"], "3-D mesh"),
    ("cycle-nan-theta-dot", [*CYCLE, "1jag-triangle", "--theta-dot", "nan"], "--theta-dot: must be finite, got 'nan'"),
    ("cycle-zero-theta-dot", [*CYCLE, "1jag-triangle", "--theta-dot", "0"], "theta-dot"),
    ("cycle-negative-theta-dot", [*CYCLE, "1jag-triangle", "--theta-dot", "-1.4"], "theta-dot"),
    (
        "cycle-text-theta-dot",
        [*CYCLE, "1jag-triangle", "--theta-dot", "fast"],
        "--theta-dot: expected a number, got 'fast'",
    ),
    ("cycle-positive-g", [*CYCLE, "1jag-triangle", "--g", "2.2"], "g must be < 0"),
    ("cycle-inf-h", [*CYCLE, "1jag-triangle", "--h", "inf"], "--h: must be finite, got 'inf'"),
    ("cycle-h-below-com", [*CYCLE, "1jag-triangle", "--h", "-0.5"], "--h"),
    ("cycle-zero-mu", [*CYCLE, "1jag-triangle", "--mu", "0"], "mu"),
    ("cycle-grid-too-small", [*CYCLE, "1jag-triangle", "--grid", "1"], "--grid: must be in [2, 500], got 1"),
    ("cycle-unwritable-plot", [*CYCLE, "1jag-triangle", "--plot", "/nonexistent-dir/x.png"], "--plot"),
    ("cycle-plot-not-png", [*CYCLE, "1jag-triangle", "--plot", "{tmp}/x.txt"], "--plot"),
    ("map-nan-h", [*MAP, "1jag-bracket", "--h", "nan"], "--h: must be finite, got 'nan'"),
    ("map-negative-samples", [*MAP, "1jag-bracket", "--samples", "-3"], "--samples: must be in [2, 5000], got -3"),
    ("map-unwritable-plot", [*MAP, "1jag-bracket", "--plot", "/proc/x.png"], "--plot"),
    ("design-missing-edge", [*DESIGN, "1jag-bracket"], "--edge"),
    ("design-edge-out-of-range", [*DESIGN, "1jag-bracket", "--edge", "7"], "out of range"),
    ("design-negative-edge", [*DESIGN, "1jag-bracket", "--edge", "-1"], "out of range"),
    ("design-unstable-edge", [*DESIGN, "1jag-bracket", "--edge", "2"], "unstable"),
    (
        "design-reversed-theta-range",
        [*DESIGN, "1jag-triangle", "--edge", "1", "--theta-dot-range", "2,1"],
        "--theta-dot-range: need A < B, got '2,1'",
    ),
    (
        "design-zero-theta-range",
        [*DESIGN, "1jag-triangle", "--edge", "1", "--theta-dot-range", "0,1"],
        "--theta-dot-range",
    ),
    (
        "design-nan-h-range",
        [*DESIGN, "1jag-triangle", "--edge", "1", "--h-range", "nan,0.01"],
        "--h-range: must be finite",
    ),
    (
        "design-one-number-h-range",
        [*DESIGN, "1jag-triangle", "--edge", "1", "--h-range", "0.01"],
        "--h-range: expected two numbers A,B",
    ),
    ("design-unknown-part", [*DESIGN, "nope", "--edge", "0"], "unknown part"),
    (
        "design-negative-sim-seed",
        [*DESIGN, "1jag-triangle", "--edge", "1", "--sim-seed", "-1"],
        "--sim-seed: must be in [0, 2^31 - 1], got -1",
    ),
    ("design-plot-not-png", [*DESIGN, "1jag-triangle", "--edge", "1", "--plot", "{tmp}/x.txt"], "--plot"),
]


def make_files(tmp: Path) -> None:
    """Write the malformed inputs the cases refer to."""
    (tmp / "garbage.json").write_text("{not json", encoding="utf-8")
    (tmp / "bowtie.json").write_text('{"vertices": [[0, 0], [0.02, 0.02], [0.02, 0], [0, 0.02]]}', encoding="utf-8")
    (tmp / "part.stl").write_bytes(b"solid x\nendsolid x\n")
