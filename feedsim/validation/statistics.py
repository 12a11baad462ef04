"""Pass rates with Wilson intervals and |predicted - simulated| quantiles over sweep rows (pure)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from feedsim.validation import rows as R

Z95 = 1.959963984540054  # two-sided 95 % normal quantile


def wilson_interval(successes: int, trials: int, z: float = Z95) -> list[float] | None:
    """Wilson score interval ``[lo, hi]`` for a binomial proportion; None when ``trials == 0``.

    Unlike the normal approximation it stays inside [0, 1] and is sensible at 0 or n successes
    (e.g. 20 of 20 gives [0.839, 1.0]).
    """
    if trials <= 0:
        return None
    if not 0 <= successes <= trials:
        raise ValueError(f"successes must be in [0, {trials}], got {successes}")
    n, p = float(trials), successes / trials
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At 0 or n successes the bound is exactly 0 or 1 (rounding would leave it a hair inside).
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == trials else min(1.0, centre + half)
    return [lo, hi]


def _numeric(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_stats(rows: Sequence[Mapping[str, Any]], name: str) -> dict[str, Any]:
    """``pass_rate``, ``ci95`` and ``abs_error_median/p95/max`` of check ``name``.

    Rows without the check (runs that raised) are left out.  The errors are null when the
    check is not numeric (any predicted/simulated cell is text) or has no finite error.
    """
    passed = [r.get(f"{R.CHECK}{name}.passed") for r in rows]
    present = [p for p in passed if p is not None]
    k, n = sum(bool(p) for p in present), len(present)
    pred = [r.get(f"{R.CHECK}{name}.predicted") for r in rows]
    sim = [r.get(f"{R.CHECK}{name}.simulated") for r in rows]
    pairs = [(a, b) for a, b in zip(pred, sim, strict=True) if a is not None and b is not None]
    numeric = bool(pairs) and all(_numeric(a) and _numeric(b) for a, b in pairs)
    med = p95 = mx = None
    if numeric:
        err = np.abs(np.array([b for _, b in pairs], float) - np.array([a for a, _ in pairs], float))
        err = err[np.isfinite(err)]
        if err.size:
            med, p95, mx = float(np.median(err)), float(np.percentile(err, 95)), float(err.max())
    return {
        "pass_rate": k / n if n else None,
        "ci95": wilson_interval(k, n),
        "abs_error_median": med,
        "abs_error_p95": p95,
        "abs_error_max": mx,
    }


def summarize(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Counts, overall pass rate with its Wilson interval, and per-check statistics.

    ``passed``: runs whose checks all passed; ``errors``: runs that raised; ``failed``: the
    rest.  The overall pass rate is ``passed / runs`` (a run that raised did not pass).
    """
    n = len(rows)
    errors = sum(1 for r in rows if r.get("error") is not None)
    passed = sum(1 for r in rows if r.get("error") is None and bool(r.get("passed")))
    names: list[str] = []
    for r in rows:
        for c in R.check_names(r):
            if c not in names:
                names.append(c)
    return {
        "runs": n,
        "passed": passed,
        "failed": n - passed - errors,
        "errors": errors,
        "pass_rate": passed / n if n else None,
        "pass_rate_ci95": wilson_interval(passed, n),
        "checks": {c: check_stats(rows, c) for c in names},
    }
