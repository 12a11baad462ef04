"""Where a sweep's runs execute: a local process pool (default) or a Ray cluster.

Both hand out :class:`~feedsim.validation.worker.Task` objects and yield rows as runs
finish, in completion order, keeping only a few tasks per worker in flight (a stopped
sweep loses only those).  Workers are long-lived processes, so each keeps its own setup
cache (compile once per worker).
"""

from __future__ import annotations

import contextlib
import itertools
import multiprocessing
import os
import statistics
import sys
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from feedsim.errors import InputError
from feedsim.outputs import signals_held
from feedsim.validation import worker

IN_FLIGHT_PER_WORKER = 2  # batches queued per worker: keeps workers busy, bounds what a stop loses
MAX_BATCH = 8  # most runs handed to a worker at once (fewer hand-overs; a stop loses up to this many per slot)
# The local pool sizes its hand-overs to about this much work, from the runs' measured wall times:
# short runs (a 3 ms drop) go 8 at a time, which amortises the ~0.1-1 ms a hand-over costs (more
# on a loaded machine, where the parent must be scheduled to refill the queue); runs of 20 ms and
# more go one at a time, so a stop never loses more than ~2 such batches per worker.
TARGET_BATCH_S = 0.02
POLL_S = 0.2  # the longest a Ctrl-C or SIGTERM waits while the pool is waited on (feedsim.outputs.signals_held)


def batch_size(runs: int, workers: int) -> int:
    """Runs per hand-over: about 8 batches per worker, between 1 and :data:`MAX_BATCH`."""
    return max(1, min(MAX_BATCH, runs // (8 * max(1, workers))))


def batches(tasks: Iterable[worker.Task], size: int) -> Iterator[list[worker.Task]]:
    """``tasks`` in lists of ``size`` (the last one shorter)."""
    it = iter(tasks)
    while chunk := list(itertools.islice(it, size)):
        yield chunk


class AdaptiveBatch:
    """Batch sizes for the local pool: :data:`TARGET_BATCH_S` of work per hand-over.

    Starts at one run per hand-over; once rows come back, the size is TARGET_BATCH_S over the
    median wall time of the last 16 runs, between 1 and :data:`MAX_BATCH`.  ``fixed`` (the
    ``batch`` argument of :func:`feedsim.validation.run_sweep`) overrides it.
    """

    def __init__(self, fixed: int | None = None) -> None:
        self.fixed = fixed
        self._recent: deque[float] = deque(maxlen=16)

    def observe(self, row: dict[str, Any]) -> None:
        """Remember a finished run's ``wall_time_s``."""
        wall = row.get("wall_time_s")
        if isinstance(wall, float) and wall >= 0.0:
            self._recent.append(wall)

    def size(self, remaining: int | None = None, slots: int = 1) -> int:
        """Runs for the next hand-over.

        Args:
            remaining: runs not yet handed out, when known: a hand-over then takes at most
                ``remaining // slots`` of them (at least 1), so the sweep ends on small
                hand-overs and no worker is left with a full batch while the others idle.
            slots: hand-overs in flight at once (workers x :data:`IN_FLIGHT_PER_WORKER`).
        """
        if self.fixed is not None:
            return self.fixed
        if not self._recent:
            return 1
        per_run = statistics.median(self._recent)
        size = max(1, min(MAX_BATCH, int(TARGET_BATCH_S / max(per_run, 1e-6))))
        if remaining is not None:
            size = min(size, max(1, remaining // max(1, slots)))
        return size


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Point file descriptor 1 at stderr for the block (child processes started inside inherit it)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


class LocalExecutor:
    """A pool of ``workers`` processes on this machine (``concurrent.futures``).

    Workers are forked from a fork server that has imported feedsim once, so starting
    them is cheap and they share nothing with the parent's threads.
    """

    name = "local"

    def __init__(self, workers: int) -> None:
        self.workers = int(workers)
        self.batch: int | None = None  # None: sized from the runs' wall times (AdaptiveBatch)
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalExecutor:
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        if ctx.get_start_method() == "forkserver":
            ctx.set_forkserver_preload(["feedsim.validation.worker"])
        with stdout_to_stderr():
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx, initializer=worker.init_worker)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if exc_type is None:
            pool.shutdown(wait=True)
            return
        # Stopped (Ctrl-C, SIGTERM, an error): drop queued runs and end the workers now;
        # the runs they were doing are lost, every finished row is already stored.
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in list((getattr(pool, "_processes", None) or {}).values()):  # no public kill before 3.14
            with contextlib.suppress(Exception):
                proc.kill()

    def map_unordered(self, tasks: Iterable[worker.Task], total: int | None = None) -> Iterator[dict[str, Any]]:
        """Run every task; yield each row as its run finishes.

        ``total``: how many tasks there are, when known (the last hand-overs get smaller).
        """
        assert self._pool is not None, "use LocalExecutor as a context manager"
        todo = iter(tasks)
        sizer = AdaptiveBatch(self.batch)
        pending: set = set()
        limit = self.workers * IN_FLIGHT_PER_WORKER
        handed = 0
        while True:
            while len(pending) < limit:
                remaining = None if total is None else total - handed
                chunk = list(itertools.islice(todo, sizer.size(remaining, limit)))
                if not chunk:
                    break
                handed += len(chunk)
                with signals_held():
                    pending.add(self._pool.submit(worker.run_batch, chunk))
            if not pending:
                return
            done: set = set()
            while not done:
                with signals_held():
                    done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
            for fut in done:
                with signals_held():
                    rows = fut.result()
                for row in rows:
                    sizer.observe(row)
                    yield row


class RayExecutor:
    """Ray tasks on the cluster at ``address``, or on a local Ray instance started here.

    Args:
        workers: CPUs of a local instance (ignored when joining a cluster: its CPUs count).
        address: a running cluster (``ray://host:10001``, ``host:6379`` or ``auto``); None
            starts a local instance with ``workers`` CPUs, shut down at the end.
    """

    name = "ray"

    def __init__(self, workers: int, address: str | None = None) -> None:
        try:
            import ray  # noqa: F401
        except ImportError:
            raise InputError("--executor ray needs Ray: pip install 'feedsim[ray]'") from None
        self.workers = int(workers)
        self.batch = 1
        self.address = address
        self._started = False
        self._remote = None

    def __enter__(self) -> RayExecutor:
        import logging

        import ray

        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage-stats prompt or upload
        os.environ.setdefault("MUJOCO_GL", "egl")
        kwargs: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": False,  # worker output stays in Ray's log files, off our stdout
            "logging_level": logging.ERROR,
            "runtime_env": {"env_vars": {"MUJOCO_GL": os.environ["MUJOCO_GL"], "RAY_USAGE_STATS_ENABLED": "0"}},
        }
        if self.address is None:
            kwargs["num_cpus"] = self.workers
        else:
            kwargs["address"] = self.address
        if not ray.is_initialized():
            try:
                with stdout_to_stderr():
                    ray.init(**kwargs)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                where = f"at {self.address}" if self.address else "locally"
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise InputError(f"--executor ray: cannot start or join Ray {where} ({first})") from None
            self._started = True
        if not self._started:  # joined a cluster (--address, or Ray already running here): use all its CPUs
            self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._remote = ray.remote(num_cpus=1)(worker.run_batch)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        import ray

        if self._started:
            with stdout_to_stderr():
                ray.shutdown()
            self._started = False

    def map_unordered(self, tasks: Iterable[worker.Task], total: int | None = None) -> Iterator[dict[str, Any]]:
        """Run every task as a Ray task; yield each row as its run finishes (``total`` unused:
        Ray's batch size is fixed up front)."""
        import ray

        assert self._remote is not None, "use RayExecutor as a context manager"
        todo = batches(tasks, self.batch)
        pending: list = []
        limit = self.workers * IN_FLIGHT_PER_WORKER
        try:
            while True:
                while len(pending) < limit:
                    chunk = next(todo, None)
                    if chunk is None:
                        break
                    pending.append(self._remote.remote(chunk))
                if not pending:
                    return
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    yield from ray.get(ref)
        except BaseException:
            for ref in pending:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)
            raise


def make_executor(kind: str, workers: int, address: str | None = None) -> LocalExecutor | RayExecutor:
    """The executor named ``kind`` (``local`` or ``ray``)."""
    if kind == "local":
        if address is not None:
            raise InputError("--address is only used with --executor ray")
        return LocalExecutor(workers)
    if kind == "ray":
        return RayExecutor(workers, address)
    raise InputError(f"--executor {kind!r}: expected local or ray")
