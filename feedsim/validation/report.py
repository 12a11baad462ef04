"""``feedsim sweep report``: pass rates with Wilson intervals and |predicted - simulated| histograms."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from feedsim import outputs
from feedsim.errors import InputError
from feedsim.validation import rows as R
from feedsim.validation import statistics
from feedsim.validation.store import read_table


def _numeric_errors(rows: list[dict[str, Any]], name: str) -> tuple[np.ndarray, float | None] | None:
    """|predicted - simulated| of a numeric check (finite values) and its tolerance, else None."""
    pred = [r.get(f"{R.CHECK}{name}.predicted") for r in rows]
    sim = [r.get(f"{R.CHECK}{name}.simulated") for r in rows]
    pairs = [(a, b) for a, b in zip(pred, sim, strict=True) if a is not None and b is not None]
    if not pairs or not all(isinstance(a, (int, float)) and isinstance(b, (int, float)) for a, b in pairs):
        return None
    err = np.abs(np.array([b for _, b in pairs], float) - np.array([a for a, _ in pairs], float))
    tols = [r.get(f"{R.CHECK}{name}.tolerance") for r in rows]
    tols = [t for t in tols if isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t)]
    tol = float(np.median(tols)) if tols else None
    return err[np.isfinite(err)], tol


def _label(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.0f} %"


def write_report(results: Path | str, out: Path | str) -> dict[str, Any]:
    """Draw the report of ``results`` into ``out`` (PNG, SVG or PDF by suffix); returns a summary.

    Returns:
        ``{"out", "results", "scenario", "runs", "pass_rate", "pass_rate_ci95", "checks"}``
        (``checks`` as in ``feedsim sweep --json``).

    Raises:
        InputError: unreadable results, an empty table, or an unwritable ``out``.
    """
    results, out = Path(results), Path(out)
    if not results.is_file():
        raise InputError(f"results {results}: no such file")
    outputs.check_writable(out, suffixes=(".png", ".svg", ".pdf"))
    rows = read_table(results, what="results").to_pylist()
    if not rows:
        raise InputError(f"results {results}: the table has no rows")
    scen = sorted({str(r["scenario"]) for r in rows})
    stats = statistics.summarize(rows)
    names = list(stats["checks"])
    numeric = {n: e for n in names if (e := _numeric_errors(rows, n)) is not None}

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ncols = 2
    nhist = len(numeric)
    hist_rows = math.ceil(nhist / ncols)
    fig = plt.figure(figsize=(11, 2.2 + 0.45 * (len(names) + 1) + 3.0 * hist_rows), layout="constrained")
    grid = fig.add_gridspec(1 + hist_rows, ncols, height_ratios=[0.8 + 0.45 * (len(names) + 1)] + [3.0] * hist_rows)

    # Pass rates with their 95 % Wilson intervals, overall first.
    ax = fig.add_subplot(grid[0, :])
    labels = ["all checks (run passed)"] + names
    rates = [stats["pass_rate"]] + [stats["checks"][n]["pass_rate"] for n in names]
    cis = [stats["pass_rate_ci95"]] + [stats["checks"][n]["ci95"] for n in names]
    counts = [(stats["passed"], stats["runs"])]
    for n in names:
        col = [r.get(f"{R.CHECK}{n}.passed") for r in rows]
        present = [c for c in col if c is not None]
        counts.append((sum(bool(c) for c in present), len(present)))
    y = np.arange(len(labels))[::-1]
    for yi, rate, ci, (k, n) in zip(y, rates, cis, counts, strict=True):
        if rate is None:
            continue
        color = "tab:green" if rate == 1.0 else ("tab:orange" if rate >= 0.9 else "tab:red")
        ax.barh(yi, rate, color=color, alpha=0.35, height=0.6)
        err = [[max(0.0, rate - ci[0])], [max(0.0, ci[1] - rate)]]
        ax.errorbar(rate, yi, xerr=err, fmt="o", color=color, capsize=4)
        ax.text(
            1.02,
            yi,
            f"{_label(rate)}  ({k}/{n}; 95 % CI {_label(ci[0])} to {_label(ci[1])})",
            va="center",
            fontsize=9,
            transform=ax.get_yaxis_transform(),
        )
    ax.set_yticks(y, labels)
    ax.set_xlim(0, 1)
    ax.set_xlabel("pass rate (bars: fraction passed; whiskers: 95 % Wilson score interval)")
    errs = f", {stats['errors']} raised an error" if stats["errors"] else ""
    ax.set_title(f"sweep of {', '.join(scen)}: {stats['runs']} runs, {stats['passed']} passed{errs}", loc="left")
    ax.grid(axis="x", alpha=0.3)

    # One histogram of |predicted - simulated| per numeric check.
    for i, (name, (err, tol)) in enumerate(numeric.items()):
        hax = fig.add_subplot(grid[1 + i // ncols, i % ncols])
        c = stats["checks"][name]
        zeros = 0
        if err.size == 0:
            hax.text(0.5, 0.5, "no finite errors", ha="center", va="center", transform=hax.transAxes)
        elif float(err.max()) == 0.0:
            hax.bar([0.0], [err.size], width=1.0, color="tab:blue", alpha=0.7)
            hax.set_xticks([0.0])
            hax.text(0.5, 0.8, f"all {err.size} errors are exactly 0", ha="center", transform=hax.transAxes)
        else:
            # Log-spaced bins from the smallest non-zero error to past the tolerance: the
            # spread of the errors and their distance to the tolerance both stay readable.
            positive = err[err > 0]
            top = max(float(err.max()), tol or 0.0)
            bins = np.geomspace(float(positive.min()) / 1.5, top * 1.5, 40)
            hax.hist(positive, bins=bins, color="tab:blue", alpha=0.7, label="runs")
            hax.set_xscale("log")
            zeros = int(err.size - positive.size)
            hax.yaxis.get_major_locator().set_params(integer=True)
            if tol is not None and tol > 0:
                hax.axvline(tol, color="tab:red", linestyle="--", label=f"tolerance {tol:.3g}")
                hax.legend(fontsize=8, loc="upper right")
        hax.set_title(f"{name}: |predicted - simulated|", fontsize=10, loc="left")
        label = (
            f"median {c['abs_error_median']:.3g}, p95 {c['abs_error_p95']:.3g}, max {c['abs_error_max']:.3g}"
            if c["abs_error_median"] is not None
            else "no finite errors"
        )
        if zeros:
            label += f"\n{zeros} of {err.size} runs with error exactly 0 (not drawn on the log axis)"
        hax.set_xlabel(label, fontsize=9)
        hax.set_ylabel("runs")
    outputs.save_figure(fig, out, dpi=110)
    plt.close(fig)
    return {
        "out": str(out),
        "results": str(results),
        "scenario": scen[0] if len(scen) == 1 else scen,
        "runs": stats["runs"],
        "pass_rate": stats["pass_rate"],
        "pass_rate_ci95": stats["pass_rate_ci95"],
        "checks": stats["checks"],
    }
