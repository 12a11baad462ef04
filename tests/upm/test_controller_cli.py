"""``feedsim upm calibrate``: the §3 accelerometer calibration from the command line."""

from __future__ import annotations

import json

import numpy as np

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


def test_calibrate_rejects_a_bad_spread(capsys):
    assert main(["upm", "calibrate", "--spread", "0.7"]) != 0
    assert "--spread must lie in [0, 0.5)" in capsys.readouterr().err
