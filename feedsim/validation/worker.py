"""What runs inside a sweep worker: one scenario run to one results row.

A worker process keeps one :class:`~feedsim.runner.SetupCache`, so a scenario with a
``setup`` hook compiles its model once per worker (per distinct setup parameters) and
every later run on that worker starts from a fresh copy of it.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

from feedsim.runner import SetupCache, run_scenario
from feedsim.validation import rows as R

_CACHE = SetupCache()


@dataclass(frozen=True)
class Task:
    """One run for a worker.

    Attributes:
        scenario: scenario name.
        seed: the run's seed.
        overrides: ``--set`` strings (as ``feedsim run`` gets them).
        params: the resolved parameter values (for the row of a run that raises).
        recording: MCAP path to write, or None for no recording.
        keep: ``all`` keeps the recording, ``failures`` only when a check failed.
    """

    scenario: str
    seed: int
    overrides: dict[str, str]
    params: dict[str, Any]
    recording: str | None = None
    keep: str = "all"


def init_worker() -> None:
    """Process-pool initializer: the worker's stdout goes to stderr (``--json`` stays one object)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        os.dup2(2, 1)
    except OSError:
        pass


def run_task(task: Task) -> dict[str, Any]:
    """Run ``task`` and return its row; a run that raises gives a row with ``error`` set."""
    t0 = time.perf_counter()
    try:
        summary = run_scenario(
            task.scenario,
            seed=task.seed,
            overrides=task.overrides,
            out=task.recording,
            record=task.recording is not None,
            cache=_CACHE,
        )
    except Exception as exc:  # noqa: BLE001 - a failed run is a row, not the end of the sweep
        return R.error_row(task.scenario, task.seed, task.params, R.one_line(exc), time.perf_counter() - t0)
    recording = summary["recording"]
    if recording is not None and task.keep == "failures" and summary["passed"]:
        os.unlink(recording)
        recording = None
    return R.from_summary(summary, recording=recording)


def run_batch(tasks: list[Task]) -> list[dict[str, Any]]:
    """Run several tasks in order (one hand-over to the worker for all of them)."""
    return [run_task(t) for t in tasks]


def cache_stats() -> dict[str, int]:
    """This worker's setup-cache hits and misses (for benchmarks and tests)."""
    return {"hits": _CACHE.hits, "misses": _CACHE.misses, "pid": os.getpid()}
