"""Bad-input cases for ``feedsim chladni modes|figure|notes``: each row is (case id, argv, a fragment
of the one-line error).  Every case must exit with status 2, one line on stderr, no traceback.

``{tmp}`` in an argument is replaced by a fresh temporary folder.
"""

from __future__ import annotations

MODES = ["chladni", "modes"]
FIGURE = ["chladni", "figure", "--setup", "1"]

CASES: list[tuple[str, list[str], str]] = [
    ("modes-bad-setup", [*MODES, "--setup", "3"], "--setup"),
    ("modes-setup-word", [*MODES, "--setup", "clamped"], "--setup"),
    ("modes-missing-setup", [*MODES], "--setup"),
    ("modes-nan-length", [*MODES, "--setup", "1", "--length", "nan"], "--length"),
    ("modes-inf-width", [*MODES, "--setup", "1", "--width", "inf"], "--width"),
    ("modes-negative-thickness", [*MODES, "--setup", "1", "--thickness", "-0.003"], "thickness_m"),
    ("modes-zero-youngs", [*MODES, "--setup", "2", "--youngs", "0"], "youngs_modulus_pa"),
    ("modes-poisson-too-big", [*MODES, "--setup", "1", "--poisson", "0.7"], "poisson_ratio"),
    ("modes-thick-plate", [*MODES, "--setup", "1", "--thickness", "0.2"], "thin-plate"),
    ("modes-negative-density", [*MODES, "--setup", "1", "--density", "-2700"], "density_kg_m3"),
    ("modes-count-zero", [*MODES, "--setup", "1", "--count", "0"], "--count"),
    ("modes-count-word", [*MODES, "--setup", "1", "--count", "ten"], "--count"),
    ("modes-basis-too-small", [*MODES, "--setup", "1", "--basis", "2"], "--basis"),
    ("figure-zero-freq", [*FIGURE, "--freq", "0", "--out", "{tmp}/f.png"], "frequency"),
    ("figure-nan-freq", [*FIGURE, "--freq", "nan", "--out", "{tmp}/f.png"], "--freq"),
    ("figure-huge-freq", [*FIGURE, "--freq", "1e6", "--out", "{tmp}/f.png"], "frequency"),
    ("figure-word-freq", [*FIGURE, "--freq", "sixty", "--out", "{tmp}/f.png"], "--freq"),
    ("figure-unwritable-out", [*FIGURE, "--freq", "60", "--out", "/nonexistent-dir/f.png"], "--out"),
    ("figure-out-is-folder", [*FIGURE, "--freq", "60", "--out", "{tmp}"], "--out"),
    ("figure-bad-suffix", [*FIGURE, "--freq", "60", "--out", "{tmp}/f.txt"], "--out"),
    ("figure-missing-out", [*FIGURE, "--freq", "60"], "--out"),
]
