"""Corpus rows for ``feedsim upm`` and the UPM scenarios (README.md).

The UPM fixes themselves (bounded ``upm calibrate`` options, bounded ``coil_spread`` and
``tracking_noise_m``, no divergence from absurd amplitudes) are the arch helper's; these rows
hold them to the contract.  Issue 9's defects are tagged ``#N``.
"""

from __future__ import annotations

from corpus_case import DIR, Case

CAL = ("upm", "calibrate")
FORCE = ("upm", "force", "--n1", "1", "--n2", "2", "--psi", "0")
JET = ("upm", "jet-map")
XT = ("upm", "crosstalk")
SORT = ("run", "upm-sort", "--no-record")

CASES: list = [
    # -- upm calibrate (#9) ------------------------------------------------------------------
    ("calibrate-noise-negative", [*CAL, "--noise", "-1"], "--noise: must be in [0, 100] m/s^2, got -1"),
    ("calibrate-noise-nan", [*CAL, "--noise", "nan"], "--noise: must be finite, got 'nan'"),
    ("calibrate-noise-inf", [*CAL, "--noise", "inf"], "--noise: must be finite, got 'inf'"),  # 6: was 9 lines
    ("calibrate-noise-word", [*CAL, "--noise", "abc"], "--noise: expected a number, got 'abc'"),
    ("calibrate-noise-absurd", [*CAL, "--noise", "1e308"], "--noise: must be in [0, 100] m/s^2, got 1e+308"),
    ("calibrate-seed-negative", [*CAL, "--seed", "-1"], "--seed: must be in [0, 2^63 - 1], got -1"),
    ("calibrate-seed-word", [*CAL, "--seed", "x"], "--seed: expected an integer, got 'x'"),  # 12: names the flag
    ("calibrate-seed-huge-float", [*CAL, "--seed", "1e400"], "--seed: expected an integer, got '1e400'"),
    ("calibrate-spread-absurd", [*CAL, "--spread", "5"], "--spread: must be in [0, 0.45], got 5"),
    ("calibrate-spread-nan", [*CAL, "--spread", "nan"], "--spread: must be finite"),
    # -- upm crosstalk ----------------------------------------------------------------------
    ("crosstalk-condim-1", [*XT, "--condim", "1"], "--condim: must be 3, 4 or 6, got '1'"),  # 9: help lists 3, 4, 6
    ("crosstalk-condim-word", [*XT, "--condim", "x"], "--condim: must be 3, 4 or 6, got 'x'"),
    ("crosstalk-amplitude-nan", [*XT, "--amplitude", "nan"], "--amplitude: must be finite"),
    ("crosstalk-unknown-part", [*XT, "--part", "no-such-disc"], "--part"),
    # -- upm force --------------------------------------------------------------------------
    ("force-n1-zero", ["upm", "force", "--n1", "0", "--n2", "2", "--psi", "0"], "--n1: must be in [1, 50], got 0"),
    ("force-n1-word", ["upm", "force", "--n1", "x", "--n2", "2", "--psi", "0"], "--n1: expected an integer, got 'x'"),
    ("force-psi-nan", ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "nan"], "--psi: must be finite"),
    ("force-b-negative", [*FORCE, "--b", "-1"], "--b: must be >= 0, got -1"),
    ("force-missing-psi", ["upm", "force", "--n1", "1", "--n2", "2"], "--psi"),
    # -- upm jet-map: output checked before any work (#8) ------------------------------------
    ("jet-map-proc", [*JET, "--out", "/proc/j.png"], "cannot write in /proc"),  # 8
    ("jet-map-missing-folder", [*JET, "--out", "{tmp}/no/j.png"], "does not exist"),
    Case("jet-map-out-directory", [*JET, "--out", "{tmp}/d.png"], stderr="--out", files={"d.png": DIR}),
    ("jet-map-wrong-suffix", [*JET, "--out", "{tmp}/j.svg"], ".png"),
    ("jet-map-rho-negative", [*JET, "--out", "{tmp}/j.png", "--rho", "-1"], "--rho: must be > 0 m, got -1"),
    ("jet-map-rho-inf", [*JET, "--out", "{tmp}/j.png", "--rho", "inf"], "--rho: must be finite"),
    ("jet-map-extent-absurd", [*JET, "--out", "{tmp}/j.png", "--extent", "1e308"], "--extent"),
    # -- scenarios: finite but absurd numbers (#7, #6, #9) -------------------------------------
    ("sort-tracking-noise-absurd", [*SORT, "--set", "tracking_noise_m=1e308"], "tracking_noise_m"),  # 7
    ("sort-amplitude-absurd", [*SORT, "--set", "amplitude_m_s=1e308", "--set", "max_time_s=0.5"],
     "amplitude_m_s"),  # 6: a diverging run printed 25 lines
    ("sort-coil-spread-absurd", [*SORT, "--set", "coil_spread=1e3"], "coil_spread"),  # 9
    ("sort-chips-zero", [*SORT, "--set", "n_chips=0"], "n_chips"),
    ("sort-chips-word", [*SORT, "--set", "n_chips=many"], "expected int"),
    ("sort-max-time-absurd", [*SORT, "--set", "max_time_s=1e308"], "max_time_s"),
    ("bowtie-loops-nan", ["run", "upm-bowtie", "--no-record", "--set", "loops=nan"], "loops"),
    Case("sort-amplitude-absurd-child", [*SORT, "--set", "amplitude_m_s=1e308", "--set", "max_time_s=0.5"],
         stderr="amplitude_m_s", subprocess=True, slow=True),  # 6: C-level and library stderr included
]
