"""Run a sweep: plan, skip what the results file already has, execute, store, summarise."""

from __future__ import annotations

import re
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from feedsim import outputs
from feedsim.errors import InputError
from feedsim.registry import get_scenario
from feedsim.validation import statistics
from feedsim.validation.executors import batch_size, default_workers, make_executor
from feedsim.validation.plan import RunSpec, make_plan
from feedsim.validation.store import ResultsStore
from feedsim.validation.worker import Task

RECORD_CHOICES = ("none", "failures", "all")


@dataclass
class SweepResult:
    """What :func:`run_sweep` returns.

    Attributes:
        summary: the ``feedsim sweep --json`` object.
        rows: this sweep's rows (skipped ones included), in plan order.
    """

    summary: dict[str, Any]
    rows: list[dict[str, Any]] = field(default_factory=list)


def recordings_dir(out: Path) -> Path:
    """Where ``--record`` keeps MCAPs: ``<out without suffix>.recordings/`` beside the table."""
    return out.with_name(out.stem + ".recordings")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_")[:40] or "x"


def recording_name(scenario: str, spec: RunSpec, varied: list[str]) -> str:
    """``<scenario>-seed<S>[-key=value...].mcap`` (the keys the sweep varies or sets)."""
    parts = [f"{scenario}-seed{spec.seed}"]
    for k in varied:
        parts.append(f"{_slug(k)}={_slug(spec.overrides[k])}")
    return "-".join(parts) + ".mcap"


def run_sweep(
    scenario: str,
    seeds: range,
    *,
    out: Path | str,
    sets: Mapping[str, str] | None = None,
    grid: Mapping[str, list[str]] | None = None,
    workers: int | None = None,
    executor: str = "local",
    address: str | None = None,
    record: str = "none",
    progress: bool | None = None,
    flush_interval_s: float = 2.0,
    batch: int | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepResult:
    """Run ``scenario`` for every seed in ``seeds`` and every ``grid`` point; rows go to ``out``.

    Args:
        seeds: the seeds (``--seeds A:B`` is ``range(A, B)``).
        out: the ``.parquet`` results file; rows already in it are skipped.
        sets: ``--set`` strings applied to every run.
        grid: ``--grid`` values; every combination is run.
        workers: processes (local) or CPUs of a local Ray instance; default one per core.
        executor: ``local`` or ``ray``.
        address: Ray cluster to join (``--executor ray`` only).
        record: ``none``, ``failures`` (keep the MCAPs of runs whose checks failed) or ``all``.
        progress: draw a progress bar on stderr (default: when stderr is a terminal).
        batch: runs handed to a worker at once (default: for the local pool about 20 ms of work,
            from the runs' measured wall times, at most 8 runs; for Ray about 8 batches per
            worker, at most 8 runs each).
        on_row: called with each new row as it is stored (tests, custom progress).

    Raises:
        InputError: unknown scenario or parameter, bad value, bad ``--out``...
    """
    t0 = time.perf_counter()
    sc = get_scenario(scenario)
    if record not in RECORD_CHOICES:
        raise InputError(f"--record {record!r}: expected one of {', '.join(RECORD_CHOICES)}")
    if workers is None:
        workers = default_workers()
    if workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    out = Path(out)
    plan = make_plan(sc, seeds, dict(sets or {}), {k: list(v) for k, v in (grid or {}).items()})
    ex = make_executor(executor, workers, address)
    if batch is not None and batch < 1:
        raise InputError(f"batch must be >= 1, got {batch}")
    rec_dir = recordings_dir(out)
    if record != "none":
        if rec_dir.exists() and not rec_dir.is_dir():
            raise InputError(f"--record: {rec_dir} exists and is not a folder")
        outputs.check_writable(out, suffixes=(".parquet",))  # before creating the folder beside it
    store = ResultsStore(out, sc.name, {p.name: p.type for p in sc.params}, flush_interval_s=flush_interval_s)
    bar = None
    try:
        if record != "none":
            rec_dir.mkdir(exist_ok=True)
            outputs.check_writable(rec_dir / "probe.mcap", what="--record folder")
        varied = sorted(set(plan.sets) | set(plan.grid))
        todo = [s for s in plan.runs if not store.has(s.key)]
        skipped = len(plan.runs) - len(todo)
        tasks = (
            Task(
                scenario=sc.name,
                seed=s.seed,
                overrides=s.overrides,
                params=s.params,
                recording=None if record == "none" else str(rec_dir / recording_name(sc.name, s, varied)),
                keep=record,
            )
            for s in todo
        )
        # Local: hand-overs sized to ~20 ms of work from the runs' wall times (AdaptiveBatch);
        # Ray: batches of up to 8 amortise its ~1 ms per task.
        if batch is not None:
            ex.batch = int(batch)
        else:
            ex.batch = None if executor == "local" else batch_size(len(todo), workers)
        if todo:
            if progress is None:
                progress = sys.stderr.isatty()
            with ex:
                if progress:
                    from tqdm import tqdm

                    bar = tqdm(
                        total=len(plan.runs),
                        initial=skipped,
                        desc=f"sweep {sc.name}",
                        unit="run",
                        file=sys.stderr,
                        dynamic_ncols=True,
                    )
                for row in ex.map_unordered(tasks, total=len(todo)):
                    store.add(row)
                    if on_row is not None:
                        on_row(row)
                    if bar is not None:
                        bar.update(1)
                        if row.get("error") is None and not row.get("passed"):
                            bar.set_postfix_str("some checks failed", refresh=False)
        store.sort([s.key for s in plan.runs])
    except BaseException:
        store.abandon()
        raise
    finally:
        if bar is not None:
            bar.close()
    store.close()
    rows = [store.get(s.key) for s in plan.runs]
    stats = statistics.summarize(rows)
    summary = {
        "scenario": sc.name,
        "out": str(out),
        "runs": stats["runs"],
        "passed": stats["passed"],
        "failed": stats["failed"],
        "errors": stats["errors"],
        "skipped": skipped,
        "pass_rate": stats["pass_rate"],
        "pass_rate_ci95": stats["pass_rate_ci95"],
        "checks": stats["checks"],
        "executor": ex.name,
        "workers": ex.workers,
        "wall_time_s": time.perf_counter() - t0,
    }
    return SweepResult(summary=summary, rows=rows)
