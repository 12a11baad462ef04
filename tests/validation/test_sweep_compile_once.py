"""A worker that reuses its compiled model gives the results and recordings of a fresh ``feedsim run``."""

from __future__ import annotations

from feedsim.registry import get_scenario
from feedsim.runner import SetupCache, run_scenario
from feedsim.validation import rows as R
from feedsim.validation import run_sweep, worker


def _drop_wall(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in ("wall_time_s", "recording")}


def test_reused_setup_gives_fresh_results():
    cache = SetupCache()
    for part in ("box", "l-block"):
        for seed in (0, 1, 2):
            reused = run_scenario("drop-test", seed=seed, overrides={"part": part}, record=False, cache=cache)
            fresh = run_scenario("drop-test", seed=seed, overrides={"part": part}, record=False)
            assert _drop_wall(reused) == _drop_wall(fresh), (part, seed)
    assert (cache.misses, cache.hits) == (2, 4)  # one compile per part, then reuse


def test_setup_sees_only_its_parameters():
    sc = get_scenario("drop-test")
    params = sc.resolve({"drop_height_m": "0.02"})
    # drop_height_m is per run: two runs that differ only there share one setup.
    assert sc.setup_key(params) == sc.setup_key(sc.resolve({}))
    assert sc.setup_key(sc.resolve({"friction": "0.3"})) != sc.setup_key(params)


def test_worker_task_reuses_its_cache():
    before = worker.cache_stats()
    spec = get_scenario("drop-test").resolve({}).as_dict()
    rows = [worker.run_task(worker.Task("drop-test", s, {}, spec)) for s in (5, 6)]
    after = worker.cache_stats()
    assert after["hits"] - before["hits"] >= 1
    fresh = run_scenario("drop-test", seed=6, record=False)
    assert rows[1]["metric.settle_time_s"] == fresh["metrics"]["settle_time_s"]
    assert rows[1]["check.rest_com_height_m.simulated"] == R.check_cell(fresh["checks"][3]["simulated"])


def test_record_all_gives_the_bytes_of_feedsim_run(tmp_path):
    out = tmp_path / "rec.parquet"
    res = run_sweep("drop-test", range(0, 3), out=out, workers=1, record="all")
    for row in res.rows:
        path = row["recording"]
        assert path is not None and path.endswith(f"drop-test-seed{row['seed']}.mcap")
        alone = run_scenario("drop-test", seed=row["seed"], out=tmp_path / f"alone{row['seed']}.mcap")
        with open(path, "rb") as a, open(alone["recording"], "rb") as b:
            assert a.read() == b.read(), row["seed"]  # seeds 1, 2 ran on the worker's reused model


def test_record_failures_keeps_only_failed_runs(tmp_path):
    # max_time_s = 0.05 s: the part is still falling, so "settled" fails on every seed.
    res = run_sweep(
        "drop-test", range(0, 2), out=tmp_path / "f.parquet", workers=1, record="failures", sets={"max_time_s": "0.05"}
    )
    assert all(not r["passed"] and r["recording"] for r in res.rows)
    ok = run_sweep("drop-test", range(0, 2), out=tmp_path / "ok.parquet", workers=1, record="failures")
    assert all(r["passed"] and r["recording"] is None for r in ok.rows)
    assert not list((tmp_path / "ok.recordings").glob("*.mcap"))


def test_worker_reuses_one_mjdata_per_shared_model_only():
    """A model seen again (a reused setup) gets one MjData, handed out again every run; a model
    compiled per run is only remembered weakly, so nothing of it stays alive in the cache."""
    import gc
    import weakref

    import mujoco

    cache = SetupCache()
    xml = "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"
    shared = mujoco.MjModel.from_xml_string(xml)
    assert cache.data_for(shared) is None  # first run: the Simulation allocates its own
    data = cache.data_for(shared)
    assert data is not None and data.model is shared
    assert cache.data_for(shared) is data
    once = mujoco.MjModel.from_xml_string(xml)
    assert cache.data_for(once) is None
    gone = weakref.ref(once)
    del once
    gc.collect()
    assert gone() is None


def test_runs_on_a_reused_mjdata_equal_fresh_runs_in_any_order():
    """Seeds in a different order on one worker (the data carries the last run's state) give
    each seed's fresh result: mj_resetData leaves nothing of the previous run."""
    cache = SetupCache()
    order = (4, 1, 4, 0, 1)
    reused = [_drop_wall(run_scenario("drop-test", seed=s, record=False, cache=cache)) for s in order]
    fresh = {s: _drop_wall(run_scenario("drop-test", seed=s, record=False)) for s in set(order)}
    assert cache.data_for(cache.get(get_scenario("drop-test"), get_scenario("drop-test").resolve({})).scene.model)
    for s, r in zip(order, reused, strict=True):
        assert r == fresh[s], s
