"""``--executor ray`` on a local 2-CPU Ray cluster gives the local pool's rows; stdout stays clean."""

from __future__ import annotations

import pytest

ray = pytest.importorskip("ray", reason="the Ray executor is the optional extra feedsim[ray] (CI installs it)")

from feedsim.validation import run_sweep  # noqa: E402


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_ray_cluster_gives_the_local_pool_rows(tmp_path, capfd):
    grid = {"part": ["box", "l-block"]}
    local = run_sweep("drop-test", range(0, 2), grid=grid, out=tmp_path / "local.parquet", workers=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        res = run_sweep("drop-test", range(0, 2), grid=grid, out=tmp_path / "ray.parquet", executor="ray")
        assert ray.is_initialized()  # a cluster the sweep joined is left running
    finally:
        ray.shutdown()
    assert not ray.is_initialized()
    assert (res.summary["executor"], res.summary["workers"], res.summary["runs"]) == ("ray", 2, 4)
    assert _strip(res.rows) == _strip(local.rows)
    assert capfd.readouterr().out == ""  # Ray's start-up and worker logs stay off stdout


@pytest.mark.slow
def test_ray_started_by_the_sweep_is_shut_down(tmp_path):
    res = run_sweep("drop-test", range(0, 2), out=tmp_path / "s.parquet", workers=2, executor="ray")
    assert not ray.is_initialized()
    assert res.summary["passed"] == 2
