"""``feedsim sweep SCENARIO ...`` and ``feedsim sweep report RESULTS.parquet`` (docs/cli.md, "Sweeps")."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from feedsim.cli.args import command, positive_int
from feedsim.cli.output import emit
from feedsim.errors import InputError

USAGE = (
    "feedsim sweep SCENARIO --seeds A:B [--set KEY=VALUE ...] [--grid KEY=V1,V2,... ...] [--workers N]\n"
    "                     [--executor local|ray] [--address ADDR] [--record none|failures|all]\n"
    "                     --out RESULTS.parquet [--json]\n"
    "       feedsim sweep report RESULTS.parquet --out REPORT.png [--json]"
)


def register(sub: argparse._SubParsersAction) -> None:
    with command(
        sub,
        "sweep",
        cmd_sweep,
        help="run a scenario over seeds and parameter grids (Parquet results, resumable); `sweep report` plots them",
        usage=USAGE,
        description="Run every (seed, grid point) of SCENARIO once, in parallel; rows go to a Parquet file. "
        "Running the same command again skips the rows already there.",
    ) as p:
        p.add_argument("scenario", metavar="SCENARIO", help="scenario name (`feedsim list`), or `report`")
        p.add_argument("results", nargs="?", metavar="RESULTS.parquet", help="(sweep report only) the results file")
        p.add_argument("--seeds", metavar="A:B", help="seeds A, A+1, ..., B-1 (half-open)")
        p.add_argument(
            "--set",
            dest="sets",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="parameter value for every run (repeatable)",
        )
        p.add_argument(
            "--grid",
            action="append",
            default=[],
            metavar="KEY=V1,V2,...",
            help="parameter values to sweep (repeatable; all combinations are run)",
        )
        p.add_argument(
            "--workers", type=positive_int(), default=None, metavar="N", help="worker processes (default: one per core)"
        )
        p.add_argument(
            "--executor", choices=("local", "ray"), default="local", help="local process pool (default) or Ray"
        )
        p.add_argument(
            "--address",
            default=None,
            metavar="ADDR",
            help="Ray cluster to join (default with --executor ray: start a local one)",
        )
        p.add_argument(
            "--record",
            choices=("none", "failures", "all"),
            default="none",
            help="keep MCAP recordings: none (default), of failed runs, or all "
            "(in RESULTS.recordings/ beside the table)",
        )
        p.add_argument(
            "--out",
            type=Path,
            default=None,
            metavar="RESULTS.parquet | REPORT.png",
            help="results table (sweep) or figure (sweep report)",
        )
        p.add_argument("--no-progress", action="store_true", help="no progress bar even on a terminal")


def _sweep_text(s: dict[str, Any]) -> str:
    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f} %"

    def ci(c):
        return "" if c is None else f" [{pct(c[0])}, {pct(c[1])}]"

    lines = [
        f"sweep {s['scenario']}: {s['runs']} runs ({s['skipped']} already in {s['out']}), "
        f"{s['passed']} passed, {s['failed']} failed, {s['errors']} errors",
        f"  pass rate {pct(s['pass_rate'])}{ci(s['pass_rate_ci95'])} (95 % Wilson interval)",
        f"  {s['executor']} executor, {s['workers']} workers, {s['wall_time_s']:.3g} s wall time",
        "  checks:",
    ]
    for name, c in s["checks"].items():
        err = ""
        if c["abs_error_median"] is not None:
            err = (
                f"  |pred - sim| median {c['abs_error_median']:.3g}, p95 {c['abs_error_p95']:.3g}, "
                f"max {c['abs_error_max']:.3g}"
            )
        lines.append(f"    {name}: {pct(c['pass_rate'])}{ci(c['ci95'])}{err}")
    return "\n".join(lines)


def _report_text(s: dict[str, Any]) -> str:
    return f"wrote {s['out']} ({s['runs']} runs of {s['scenario']}, pass rate {s['pass_rate']})"


def cmd_sweep(args: argparse.Namespace) -> int:
    if args.scenario == "report":
        return cmd_report(args)
    if args.results is not None:
        raise InputError(f"feedsim sweep: unexpected argument {args.results!r} (usage: {USAGE.splitlines()[0]})")
    if args.seeds is None:
        raise InputError("feedsim sweep: --seeds A:B is required")
    if args.out is None:
        raise InputError("feedsim sweep: --out RESULTS.parquet is required")
    from feedsim.validation import run_sweep
    from feedsim.validation.plan import parse_grid, parse_seeds, parse_sets

    result = run_sweep(
        args.scenario,
        parse_seeds(args.seeds),
        out=args.out,
        sets=parse_sets(args.sets),
        grid=parse_grid(args.grid),
        workers=args.workers,
        executor=args.executor,
        address=args.address,
        record=args.record,
        progress=False if args.no_progress else None,  # the bar is on stderr
    )
    emit(result.summary, as_json=args.json, text=_sweep_text)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    if args.results is None:
        raise InputError("feedsim sweep report: expected RESULTS.parquet")
    if args.out is None:
        raise InputError("feedsim sweep report: --out REPORT.png is required")
    extra = [
        f
        for f, v in (("--seeds", args.seeds), ("--set", args.sets), ("--grid", args.grid), ("--address", args.address))
        if v
    ]
    if extra:
        raise InputError(f"feedsim sweep report: {', '.join(extra)} only apply to a sweep")
    from feedsim.validation.report import write_report

    emit(write_report(Path(args.results), args.out), as_json=args.json, text=_report_text)
    return 0
