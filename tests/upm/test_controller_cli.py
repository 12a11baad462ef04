"""``feedsim upm calibrate``: the §3 accelerometer calibration from the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.cli import main


def test_calibrate_json_recovers_the_seeded_coils(capsys):
    rc = main(["upm", "calibrate", "--seed", "3", "--spread", "0.2", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    p = json.loads(out)
    assert p["coils"] == ["X1", "X2", "Y1", "Y2"]
    gain, true_gain = np.array(p["gain"]), np.array(p["true_gain"])
    assert np.ptp(true_gain) > 0.05  # the seeded coils really differ
    np.testing.assert_allclose(gain, true_gain, rtol=5e-3)  # measured 0.05 % (0.2 m/s^2 noise)
    np.testing.assert_allclose(p["tau_s"], p["true_tau_s"], rtol=2e-2)  # measured 0.3 %


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--spread", "0.7"], "--spread: must be in [0, 0.45], got 0.7"),
        (["--noise", "-1"], "--noise: must be in [0, 100] m/s^2, got -1"),
        (["--noise", "nan"], "--noise: must be finite"),
        (["--noise", "inf"], "--noise: must be finite"),
        (["--noise", "abc"], "--noise: expected a number"),
        (["--seed", "-1"], "--seed: must be in [0, 2^63 - 1], got -1"),
        (["--seed", "x"], "--seed: expected an integer"),
    ],
)
def test_calibrate_rejects_bad_numbers_in_one_line(capsys, argv, message):
    assert main(["upm", "calibrate", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--condim", "1"], "--condim: must be 3, 4 or 6"),
        (["--condim", "x"], "--condim: must be 3, 4 or 6"),
        (["--amplitude", "0"], "--amplitude: must be in (0, 1] m/s"),
        (["--load-factor", "0.5"], "--load-factor: must be in [1, 100]"),
        (["--load-factor", "nan"], "--load-factor: must be finite"),
    ],
)
def test_crosstalk_rejects_bad_options_in_one_line(capsys, argv, message):
    assert main(["upm", "crosstalk", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
