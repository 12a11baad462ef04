"""One results row per run: the flat form of ``feedsim run --json`` (see docs/sweeps.md).

Columns: ``scenario``, ``seed``, ``param.<name>`` (every parameter), ``passed``, ``error``
(None, or the one-line message of a run that raised), ``wall_time_s``, ``sim_time_s``,
``recording`` (the MCAP kept for the run, else None), ``notes`` (JSON text),
``check.<name>.passed``, ``check.<name>.predicted``, ``check.<name>.simulated``,
``check.<name>.tolerance`` (numbers where the value is a number, else JSON text), and
``metric.<name>`` (numbers and booleans as they are, anything else as JSON text).

A row holds only ``None``, bool, int, float and str, so it goes to Parquet, to a JSON
journal line and back unchanged.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from feedsim.jsonable import jsonable

FIXED_COLUMNS = ("scenario", "seed", "passed", "error", "wall_time_s", "sim_time_s", "recording", "notes")
PARAM = "param."
CHECK = "check."
METRIC = "metric."
CHECK_FIELDS = ("passed", "predicted", "simulated", "tolerance")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def json_text(v: Any) -> str:
    """``v`` as compact JSON (non-finite numbers become null, as in ``--json``)."""
    t = type(v)
    if t is bool:  # the common cells of a row, without json.dumps (same text)
        return "true" if v else "false"
    if t is str:
        return _json_str(v)
    if t is list and not v:
        return "[]"
    return json.dumps(jsonable(v), separators=(",", ":"), allow_nan=False)


@lru_cache(maxsize=1024)
def _json_str(v: str) -> str:
    # A check's tolerance text is the same in every run of a sweep.
    return json.dumps(v, allow_nan=False)


def check_cell(v: Any) -> float | str | None:
    """A check's predicted/simulated/tolerance value: a float if numeric, else JSON text (None stays None)."""
    if v is None:
        return None
    t = type(v)
    if t is float:
        return v
    if t is not bool and _is_number(v):
        return float(v)
    return json_text(v)


def metric_cell(v: Any) -> bool | int | float | str | None:
    """A metric value: bool, int, float and None as they are, anything else JSON text."""
    t = type(v)
    if t is float or t is int:
        return v
    if v is None or isinstance(v, (bool, np.bool_)):
        return None if v is None else bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return json_text(v)


def param_cell(v: Any) -> bool | int | float | str:
    t = type(v)
    if t is float or t is int or t is str or t is bool:
        return v
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return str(v)


def one_line(exc: BaseException) -> str:
    """``Type: first line of the message``."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def from_summary(summary: Mapping[str, Any], *, recording: str | None = None) -> dict[str, Any]:
    """The row of a finished run (``summary``: what :func:`feedsim.runner.run_scenario` returned)."""
    row: dict[str, Any] = {
        "scenario": summary["scenario"],
        "seed": int(summary["seed"]),
        "passed": bool(summary["passed"]),
        "error": None,
        "wall_time_s": float(summary["wall_time_s"]),
        "sim_time_s": float(summary["sim_time_s"]),
        "recording": recording,
        "notes": json_text(list(summary.get("notes", []))),
    }
    for k, v in summary["parameters"].items():
        row[PARAM + k] = param_cell(v)
    for c in summary["checks"]:
        row[f"{CHECK}{c['name']}.passed"] = bool(c["passed"])
        for f in ("predicted", "simulated", "tolerance"):
            row[f"{CHECK}{c['name']}.{f}"] = check_cell(c[f])
    for k, v in summary["metrics"].items():
        row[METRIC + k] = metric_cell(v)
    return row


def error_row(scenario: str, seed: int, params: Mapping[str, Any], message: str, wall_time_s: float) -> dict[str, Any]:
    """The row of a run that raised (no checks, no metrics)."""
    row: dict[str, Any] = {
        "scenario": scenario,
        "seed": int(seed),
        "passed": False,
        "error": message,
        "wall_time_s": float(wall_time_s),
        "sim_time_s": None,
        "recording": None,
        "notes": None,
    }
    for k, v in params.items():
        row[PARAM + k] = param_cell(v)
    return row


def row_params(row: Mapping[str, Any]) -> dict[str, Any]:
    """The parameter values of a row, by name."""
    return {k[len(PARAM) :]: v for k, v in row.items() if k.startswith(PARAM)}


def check_names(columns: Iterable[str]) -> list[str]:
    """Names of the checks that have a ``check.<name>.passed`` column, in column order."""
    out = []
    for c in columns:
        if c.startswith(CHECK) and c.endswith(".passed"):
            out.append(c[len(CHECK) : -len(".passed")])
    return out


def column_order(rows: Sequence[Mapping[str, Any]], param_names: Sequence[str]) -> list[str]:
    """Fixed columns, parameters (declaration order), then checks and metrics in first-seen order."""
    cols = list(FIXED_COLUMNS) + [PARAM + n for n in param_names]
    seen = set(cols)
    checks: list[str] = []
    metrics: list[str] = []
    for r in rows:
        for k in r:
            if k in seen:
                continue
            seen.add(k)
            (checks if k.startswith(CHECK) else metrics).append(k)
    return cols + checks + metrics


def decode(cell: Any) -> Any:
    """A JSON-text cell back to its value (numbers, booleans and None pass through)."""
    if isinstance(cell, str):
        try:
            return json.loads(cell)
        except ValueError:
            return cell
    return cell


def same_number(a: Any, b: Any) -> bool:
    """Equal, with NaN equal to NaN (and to None, as ``--json`` writes NaN as null)."""
    if a is None or b is None:
        return (a is None or (isinstance(a, float) and math.isnan(a))) and (
            b is None or (isinstance(b, float) and math.isnan(b))
        )
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b
