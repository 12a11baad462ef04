"""Seeded MuJoCo runs of chladni-orient, chladni-sort and chladni-pipeline."""

from __future__ import annotations

import pytest

from feedsim.errors import InputError
from feedsim.runner import run_scenario


def _run(name, seed, **overrides):
    s = run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, record=False)
    return s["metrics"], {c["name"]: c for c in s["checks"]}


def test_sort_small_right_large_left():
    m, checks = _run("chladni-sort", 0)
    assert all(c["passed"] for c in checks.values()), checks
    assert m["small_final_x_m"] > 0 > m["large_final_x_m"]


def test_orient_fig21_two_squeezes():
    m, checks = _run("chladni-orient", 0, part="fig21")
    assert m["squeezes"] == 2
    assert all(c["passed"] for c in checks.values()), checks


def test_pipeline_rejects_a_part_gbafg_cannot_pose():
    with pytest.raises(InputError, match="G B A F G"):
        _run("chladni-pipeline", 0, part="R20", samples=11)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_pipeline_two_parts_each_uniquely_posed(seed):
    m, checks = _run("chladni-pipeline", seed)
    assert m["parts_posed"] == 2
    assert all(c["passed"] for c in checks.values()), checks
