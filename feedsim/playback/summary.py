"""Text shown beside the 3-D view: run info, the checks table, the summary line, metric groups.

Pure formatting (no Rerun, no MuJoCo): markdown and plain strings from a recording's metadata
and its final ``summary`` event (``data``: ``metrics``, ``checks``, ``notes``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

EMPTY = "—"  # an empty parameter value (the unit alone would read as a value)

# Metric groups by the unit suffix of the name (longest suffix first): one time-series view each.
_UNIT_GROUPS = (
    ("_rad_s", "angular speed (rad/s)"),
    ("_m_s", "speed (m/s)"),
    ("_rad", "angle (rad)"),
    ("_mm", "length (mm)"),
    ("_m", "length (m)"),
    ("_n", "force (N)"),
    ("_s", "time (s)"),
)


OTHER = "other"  # the group of metrics without a known unit suffix


def metric_group(name: str) -> str:
    """The view a metric is plotted in, from its unit suffix (``part_speed_m_s`` -> speed)."""
    lower = name.lower()
    for suffix, group in _UNIT_GROUPS:
        if lower.endswith(suffix):
            return group
    return OTHER


def metric_groups(names) -> dict[str, list[str]]:
    """``{group: [metric names]}``, groups in first-seen order of the sorted names."""
    out: dict[str, list[str]] = {}
    for n in sorted(names):
        out.setdefault(metric_group(n), []).append(n)
    return out


SCALE_SPLIT = 1e3  # series of one unit whose largest |values| differ more than this get views of their own


def metric_views(series: dict) -> dict[str, list[str]]:
    """``{view title: [metric names]}`` for ``{name: (times_s, values)}``: the unit groups of
    :func:`metric_groups`, each split by scale, so that a series is never drawn beside one over
    :data:`SCALE_SPLIT` times larger (a 2e-5 rad error beside a 1.5 rad angle would be a flat line).

    Within a group the series are taken largest first; a series starts a new view when its
    largest finite |value| is below the current view's largest / :data:`SCALE_SPLIT`.  The first
    view keeps the group's title; the others add their largest |value| (``angle (rad), <= 2.400e-05``).
    Series with no finite non-zero value stay in the group's first view.  Names within a view are
    sorted; the views follow :func:`metric_groups`' order, with the unit-less ``other`` group last.
    """
    out: dict[str, list[str]] = {}
    groups = metric_groups(series)
    for group in sorted(groups, key=lambda g: g == OTHER):  # the unit-less group last (stable otherwise)
        names = groups[group]
        scale = {n: _largest_abs(series[n][1]) for n in names}
        sized = sorted((n for n in names if scale[n] > 0), key=lambda n: (-scale[n], n))
        views: list[tuple[float, list[str]]] = []
        for n in sized:
            if not views or scale[n] < views[-1][0] / SCALE_SPLIT:
                views.append((scale[n], []))
            views[-1][1].append(n)
        flat = [n for n in names if scale[n] == 0]
        if not views:
            views.append((0.0, []))
        views[0][1].extend(flat)
        for k, (top, members) in enumerate(views):
            out[group if k == 0 else f"{group}, <= {fmt(top)}"] = sorted(members)
    return out


def _largest_abs(values: Any) -> float:
    """The largest finite |value| of a series (0 when none is finite; null samples read as NaN)."""
    a = np.abs(np.asarray(values, dtype=float))
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else 0.0


def split_metrics(metrics: dict) -> tuple[dict, dict]:
    """``{name: (times_s, values)}`` split into the time series (two samples or more: plotted)
    and the metrics sampled once (a final value: shown as a table, a plot of one point says nothing)."""
    series = {n: tv for n, tv in metrics.items() if len(tv[0]) > 1}
    once = {n: tv for n, tv in metrics.items() if len(tv[0]) <= 1}
    return series, once


def single_metrics_markdown(once: dict) -> str:
    """The metrics sampled once as a markdown table: name, value, simulated time of the sample
    (no heading: the view's title names it, and the rows get the room)."""
    lines = ["| metric | value | at t (s) |", "|---|---|---|"]
    for name in sorted(once):
        t, v = once[name]
        value = fmt(float(v[0])) if len(v) else EMPTY
        at = fmt(float(t[0])) if len(t) else EMPTY
        lines.append(f"| {_cell(name)} | {_cell(value)} | {_cell(at)} |")
    return "\n".join(lines)


def fmt(value: Any) -> str:
    """A compact, readable value: 4 significant digits for floats, ``—`` for None/empty."""
    if value is None or value == "" or value == []:
        return EMPTY
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        if math.isinf(value):
            return "∞" if value > 0 else "-∞"
        if value != 0 and (abs(value) < 1e-3 or abs(value) >= 1e5):
            return f"{value:.3e}"
        return f"{value:.4g}"
    if isinstance(value, list):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    return str(value)


def summary_of(events: list[dict]) -> dict | None:
    """The ``data`` of the last ``summary`` event, or None."""
    for e in reversed(events):
        if e.get("kind") == "summary":
            return e.get("data") or {}
    return None


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def checks_markdown(summary: dict | None) -> str:
    """The checks as a markdown table (name, predicted, simulated, tolerance, passed)."""
    if summary is None:
        return "# checks\n\nno summary in this recording (the run did not finish)"
    checks = summary.get("checks") or []
    passed = sum(1 for c in checks if c.get("passed"))
    lines = [f"# checks: {passed}/{len(checks)} passed", "", "| check | predicted | simulated | tolerance | passed |",
             "|---|---|---|---|---|"]
    for c in checks:
        mark = "yes" if c.get("passed") else "**NO**"
        lines.append(
            f"| {_cell(str(c.get('name')))} | {_cell(fmt(c.get('predicted')))} | {_cell(fmt(c.get('simulated')))} "
            f"| {_cell(fmt(c.get('tolerance')))} | {mark} |"
        )
    notes = summary.get("notes") or []
    if notes:
        lines += ["", "**notes**", ""] + [f"- {_cell(str(n))}" for n in notes]
    return "\n".join(lines)


def info_markdown(metadata: dict, summary: dict | None) -> str:
    """Scenario, seed, device, parameters (value and unit; ``—`` when empty) and final metrics."""
    md = metadata
    lines = [f"# {md.get('scenario', '?')} (seed {md.get('seed', '?')})", "", f"device: `{md.get('device', '?')}`",
             "", "| parameter | value |", "|---|---|"]
    units = md.get("units", {}) or {}
    for k, v in (md.get("parameters") or {}).items():
        text = fmt(v)
        unit = units.get(k)
        if unit and text != EMPTY:
            text = f"{text} {unit}"
        lines.append(f"| {_cell(k)} | {_cell(text)} |")
    if summary is not None and summary.get("metrics"):
        lines += ["", "| metric | final value |", "|---|---|"]
        for k, v in summary["metrics"].items():
            lines.append(f"| {_cell(k)} | {_cell(fmt(v))} |")
    return "\n".join(lines)


def summary_line(summary: dict) -> str:
    """One line for the event log: checks passed and the metrics."""
    checks = summary.get("checks") or []
    passed = sum(1 for c in checks if c.get("passed"))
    failed = [c.get("name") for c in checks if not c.get("passed")]
    head = f"summary: {passed}/{len(checks)} checks passed"
    if failed:
        head += f" (failed: {', '.join(map(str, failed))})"
    metrics = summary.get("metrics") or {}
    if metrics:
        head += "; " + ", ".join(f"{k} = {fmt(v)}" for k, v in metrics.items())
    return head


def event_line(event: dict) -> str:
    """An event as one log line (the summary spelled out)."""
    if event.get("kind") == "summary":
        return summary_line(event.get("data") or {})
    msg = event.get("message") or ""
    return f"{event.get('kind')}: {msg}" if msg else str(event.get("kind"))
