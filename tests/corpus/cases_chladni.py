"""Bad-input cases for ``feedsim chladni modes|figure|notes``: each row is (case id, argv, a fragment
of the one-line error).  Every case must exit with status 2, one line on stderr, no traceback.

``{tmp}`` in an argument is replaced by a fresh temporary folder.
"""

from __future__ import annotations

MODES = ["chladni", "modes"]
FIGURE = ["chladni", "figure", "--setup", "1"]
NOTES = ["chladni", "notes", "--parts", "square,R10"]
GOOD_TARGETS = ["--targets", "0.2,0.1;0.3,0.3"]

CASES: list[tuple[str, list[str], str]] = [
    ("modes-bad-setup", [*MODES, "--setup", "3"], "--setup: must be 1 (clamped-free) or 2 (hinged), got '3'"),
    ("modes-setup-word", [*MODES, "--setup", "clamped"], "--setup: must be 1 (clamped-free) or 2 (hinged)"),
    ("modes-missing-setup", [*MODES], "--setup"),
    ("modes-nan-length", [*MODES, "--setup", "1", "--length", "nan"], "--length: must be finite, got 'nan'"),
    ("modes-inf-width", [*MODES, "--setup", "1", "--width", "inf"], "--width: must be finite, got 'inf'"),
    ("modes-negative-thickness", [*MODES, "--setup", "1", "--thickness", "-0.003"], "thickness_m"),
    ("modes-zero-youngs", [*MODES, "--setup", "2", "--youngs", "0"], "youngs_modulus_pa"),
    ("modes-poisson-too-big", [*MODES, "--setup", "1", "--poisson", "0.7"], "poisson_ratio"),
    ("modes-thick-plate", [*MODES, "--setup", "1", "--thickness", "0.2"], "thin-plate"),
    ("modes-negative-density", [*MODES, "--setup", "1", "--density", "-2700"], "density_kg_m3"),
    ("modes-count-zero", [*MODES, "--setup", "1", "--count", "0"], "--count: must be in [1, 40], got 0"),
    ("modes-count-word", [*MODES, "--setup", "1", "--count", "ten"], "--count: expected an integer, got 'ten'"),
    ("modes-basis-too-small", [*MODES, "--setup", "1", "--basis", "2"], "--basis: must be in [4, 20], got 2"),
    ("figure-zero-freq", [*FIGURE, "--freq", "0", "--out", "{tmp}/f.png"], "frequency"),
    ("figure-nan-freq", [*FIGURE, "--freq", "nan", "--out", "{tmp}/f.png"], "--freq: must be finite"),
    ("figure-huge-freq", [*FIGURE, "--freq", "1e6", "--out", "{tmp}/f.png"], "frequency"),
    (
        "figure-word-freq",
        [*FIGURE, "--freq", "sixty", "--out", "{tmp}/f.png"],
        "--freq: expected a number, got 'sixty'",
    ),
    ("figure-unwritable-out", [*FIGURE, "--freq", "60", "--out", "/nonexistent-dir/f.png"], "--out"),
    ("figure-out-is-folder", [*FIGURE, "--freq", "60", "--out", "{tmp}"], "--out"),
    ("figure-bad-suffix", [*FIGURE, "--freq", "60", "--out", "{tmp}/f.txt"], "--out"),
    ("figure-missing-out", [*FIGURE, "--freq", "60"], "--out"),
    (
        "notes-starts-one-number",
        [*NOTES, "--starts", "0.1;0.2,0.2", *GOOD_TARGETS],
        "--starts: point 1: expected two numbers x,y",
    ),
    (
        "notes-starts-word",
        [*NOTES, "--starts", "a,b;0.2,0.2", *GOOD_TARGETS],
        "--starts: point 1: expected a number, got 'a'",
    ),
    ("notes-starts-nan", [*NOTES, "--starts", "nan,0.1;0.2,0.2", *GOOD_TARGETS], "--starts: point 1: must be finite"),
    (
        "notes-starts-empty",
        [*NOTES, "--starts", "", *GOOD_TARGETS],
        "--starts: point 1: expected two numbers x,y, got ''",
    ),
    ("notes-count-mismatch", [*NOTES, "--starts", "0.1,0.1", *GOOD_TARGETS], "same count"),
    ("notes-start-off-plate", [*NOTES, "--starts", "0.1,0.1;0.7,0.2", *GOOD_TARGETS], "off the plate"),
    (
        "notes-negative-target",
        [*NOTES, "--starts", "0.1,0.1;0.2,0.2", "--targets=-0.1,0.1;0.3,0.3"],
        "off the plate",
    ),
    (
        "notes-unknown-part",
        ["chladni", "notes", "--parts", "square,nope", "--starts", "0.1,0.1;0.2,0.2", *GOOD_TARGETS],
        "unknown part",
    ),
    (
        "notes-zero-max-notes",
        [*NOTES, "--starts", "0.1,0.1;0.2,0.2", *GOOD_TARGETS, "--max-notes", "0"],
        "--max-notes: must be in [1, 2000], got 0",
    ),
    (
        "notes-too-many-max-notes",
        [*NOTES, "--starts", "0.1,0.1;0.2,0.2", *GOOD_TARGETS, "--max-notes", "2001"],
        "--max-notes: must be in [1, 2000], got 2001",
    ),
    ("notes-missing-targets", [*NOTES, "--starts", "0.1,0.1;0.2,0.2"], "--targets"),
]
