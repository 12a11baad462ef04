"""The local pool's hand-over sizes: ~TARGET_BATCH_S of work each, from the runs' wall times."""

from __future__ import annotations

import pytest

from feedsim.validation import run_sweep
from feedsim.validation.executors import MAX_BATCH, TARGET_BATCH_S, AdaptiveBatch


def test_adaptive_batch_sizes_follow_the_run_time():
    sizer = AdaptiveBatch()
    assert sizer.size() == 1  # nothing measured yet: one run, so the first row comes back soon
    for _ in range(16):
        sizer.observe({"wall_time_s": TARGET_BATCH_S / 4})
    assert sizer.size() == 4
    for _ in range(16):
        sizer.observe({"wall_time_s": 1e-4})  # a 0.1 ms run: capped
    assert sizer.size() == MAX_BATCH
    for _ in range(16):
        sizer.observe({"wall_time_s": 5.0})  # long runs go one at a time (a stop loses little)
    assert sizer.size() == 1
    sizer.observe({"wall_time_s": None})  # an error row without a time is ignored
    assert sizer.size() == 1
    assert AdaptiveBatch(fixed=3).size() == 3


def test_adaptive_batch_shrinks_at_the_end_of_the_sweep():
    """The last hand-overs take at most their share of what is left, so no worker ends the sweep
    alone on a full batch while the others idle."""
    sizer = AdaptiveBatch()
    for _ in range(16):
        sizer.observe({"wall_time_s": 1e-4})
    assert sizer.size(remaining=200, slots=4) == MAX_BATCH
    assert sizer.size(remaining=20, slots=4) == 5
    assert sizer.size(remaining=3, slots=4) == 1
    assert AdaptiveBatch(fixed=8).size(remaining=3, slots=4) == 8  # an explicit batch is kept


@pytest.mark.parametrize("batch", [None, 3])
def test_batched_local_sweep_gives_the_one_at_a_time_rows(tmp_path, batch):
    def strip(rows):
        return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]

    seeds = range(0, 7)
    one = run_sweep("drop-test", seeds, out=tmp_path / "one.parquet", workers=1, batch=1, progress=False)
    other = run_sweep("drop-test", seeds, out=tmp_path / f"b{batch}.parquet", workers=2, batch=batch, progress=False)
    assert strip(other.rows) == strip(one.rows)
