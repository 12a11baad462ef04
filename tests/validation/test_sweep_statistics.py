"""Wilson intervals and sweep summaries against values worked out by hand."""

from __future__ import annotations

import math

import pytest

from feedsim.validation.statistics import summarize, wilson_interval


def test_wilson_interval_known_values():
    # Closed form (Wilson 1927) evaluated by hand with z = 1.96: 0/10 -> [0, 0.2775],
    # 5/10 -> [0.2366, 0.7634], 20/20 -> [0.8389, 1]; 1e-4 covers the 4-digit rounding.
    assert wilson_interval(0, 10) == pytest.approx([0.0, 0.2775], abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx([0.2366, 0.7634], abs=1e-4)
    assert wilson_interval(20, 20) == pytest.approx([0.8389, 1.0], abs=1e-4)
    assert wilson_interval(0, 0) is None
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_wilson_interval_narrows_with_trials():
    w = [wilson_interval(n // 2, n) for n in (10, 100, 1000)]
    widths = [hi - lo for lo, hi in w]
    assert widths[0] > widths[1] > widths[2]
    # ~ 2 * 1.96 * sqrt(0.25 / n) for large n: 0.062 at n = 1000 (1 % agreement).
    assert widths[2] == pytest.approx(2 * 1.96 * math.sqrt(0.25 / 1000), rel=0.01)


def _row(seed, passed, err=None, pred=1.0, sim=1.1, flag=True):
    row = {"scenario": "s", "seed": seed, "passed": passed, "error": err, "param.x": 1.0}
    if err is None:
        row.update(
            {
                "check.close.passed": passed,
                "check.close.predicted": pred,
                "check.close.simulated": sim,
                "check.flag.passed": flag,
                "check.flag.predicted": "true",
                "check.flag.simulated": "true",
            }
        )
    return row


def test_summarize_counts_rates_and_errors():
    rows = [
        _row(0, True, sim=1.1),
        _row(1, True, sim=0.7),
        _row(2, False, sim=1.5, flag=False),
        _row(3, False, err="SimulationError: diverged"),
    ]
    s = summarize(rows)
    assert (s["runs"], s["passed"], s["failed"], s["errors"]) == (4, 2, 1, 1)
    assert s["pass_rate"] == 0.5  # a run that raised did not pass
    assert s["pass_rate_ci95"] == wilson_interval(2, 4)
    close = s["checks"]["close"]
    assert close["pass_rate"] == pytest.approx(2 / 3)  # the run that raised has no checks
    errors = [0.1, 0.3, 0.5]  # |1.1 - 1|, |0.7 - 1|, |1.5 - 1|
    assert close["abs_error_median"] == pytest.approx(0.3)
    assert close["abs_error_max"] == pytest.approx(0.5)
    assert close["abs_error_p95"] == pytest.approx(0.3 + 0.9 * 0.2)  # linear interpolation
    assert max(errors) == pytest.approx(close["abs_error_max"])
    flag = s["checks"]["flag"]
    assert flag["pass_rate"] == pytest.approx(2 / 3)
    assert flag["abs_error_median"] is flag["abs_error_p95"] is flag["abs_error_max"] is None
    assert set(close) == {"pass_rate", "ci95", "abs_error_median", "abs_error_p95", "abs_error_max"}
