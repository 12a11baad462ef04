"""Scenarios chladni-notes and chladni-modes: prediction vs MuJoCo, and checks that fail when they disagree."""

from __future__ import annotations

import pytest

from feedsim.chladni import plant as plant_mod
from feedsim.runner import run_scenario


def _run(name, seed=0, **overrides):
    return run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, record=False)


def _check(summary, name):
    return next(c for c in summary["checks"] if c["name"] == name)


def test_chladni_notes_mujoco_follows_the_first_order_predictions():
    s = _run("chladni-notes", library_notes=12, max_notes=3)
    assert s["passed"], s["checks"]
    m = s["metrics"]
    assert 1 <= m["notes_played"] <= 3
    assert m["max_note_position_error_m"] < 1e-3
    assert m["cost_final_m2"] < m["cost_initial_m2"]


def test_chladni_notes_check_fails_when_the_rollout_disagrees(monkeypatch):
    # MuJoCo gets a field 1.5x stronger than the planner predicts with: the per-note check must fail
    original = plant_mod.ChladniPlant.run_field

    def stronger(self, field, **kw):
        return original(self, field.scaled(1.5), **kw)

    monkeypatch.setattr(plant_mod.ChladniPlant, "run_field", stronger)
    s = _run("chladni-notes", library_notes=12, max_notes=2)
    assert not _check(s, "max_note_position_error_vs_first_order_m")["passed"]
    assert not s["passed"]


@pytest.mark.slow
def test_chladni_modes_setup2_parts_rest_on_the_hinge():
    s = _run("chladni-modes", setup=2, parts="square")
    assert s["passed"], s["checks"]
    assert s["metrics"]["max_node_distance_m"] < 2e-3


def test_chladni_modes_check_fails_when_the_rollout_disagrees(monkeypatch):
    # MuJoCo runs a weaker field for a short time: the part is left far from the predicted rest pose
    original = plant_mod.ChladniPlant.run_field

    def weaker(self, field, **kw):
        kw["max_time_s"] = 0.5
        return original(self, field.scaled(0.2), **kw)

    monkeypatch.setattr(plant_mod.ChladniPlant, "run_field", weaker)
    s = _run("chladni-modes", setup=2, parts="square", max_time_s=5.0)
    assert not _check(s, "max_rest_position_error_vs_first_order_m")["passed"]
    assert not s["passed"]
