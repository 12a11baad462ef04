"""Scenarios chladni-notes and chladni-modes: prediction vs MuJoCo, and checks that fail when they disagree."""

from __future__ import annotations

import pytest

from feedsim.chladni import plant as plant_mod
from feedsim.runner import run_scenario


def _run(name, seed=0, **overrides):
    return run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, record=False)


def _check(summary, name):
    return next(c for c in summary["checks"] if c["name"] == name)


PREDICTION_CHECKS = (
    "max_note_position_error_vs_first_order_m",
    "max_note_orientation_error_vs_first_order_rad",
    "tracking_rms_vs_first_order_loop_m",
    "tracking_max_vs_first_order_m",
    "end_distance_max_vs_first_order_loop_m",
)


def test_chladni_notes_mujoco_follows_the_first_order_predictions():
    # a short run (small library, 6 notes): the paths are not finished, so only the prediction checks apply
    s = _run("chladni-notes", library_notes=24, max_notes=6)
    for name in PREDICTION_CHECKS:
        assert _check(s, name)["passed"], _check(s, name)
    m = s["metrics"]
    assert m["notes_played"] == 6 and m["predicted_notes"] == 6
    assert m["max_note_position_error_m"] < 1e-3
    assert m["tracking_error_max_m"] < 3e-3  # the parts start on their paths and move <= a few mm per note


@pytest.mark.slow
def test_chladni_notes_three_parts_reach_their_path_ends():
    # the default run (256 notes, 8..800 Hz): measured RMS 0.99 mm, max 2.5 mm, ends <= 0.5 mm (seed 0)
    s = _run("chladni-notes")
    assert s["passed"], s["checks"]
    assert s["metrics"]["end_distance_max_m"] <= 2e-3 and s["metrics"]["tracking_error_rms_m"] <= 3e-3


def test_chladni_notes_check_fails_when_the_rollout_disagrees(monkeypatch):
    # MuJoCo gets a field 3x stronger than the planner predicts with (notes move ~1-3 mm): the per-note check must fail
    original = plant_mod.ChladniPlant.run_field

    def stronger(self, field, **kw):
        return original(self, field.scaled(3.0), **kw)

    monkeypatch.setattr(plant_mod.ChladniPlant, "run_field", stronger)
    s = _run("chladni-notes", library_notes=24, max_notes=4)
    assert not _check(s, "max_note_position_error_vs_first_order_m")["passed"]
    assert not s["passed"]


def test_chladni_modes_setup2_parts_rest_on_the_hinge():
    # in CI: 2.4 s CPU (26 s simulated, one part).  At rest across the hinge (normal speed <= 5e-6 m/s for
    # 0.2 s), where the first-order model puts it;
    # measured (seed 0): after 26 s, 0.18 mm from the hinge, still creeping along it at 8.5 um/s
    s = _run("chladni-modes", setup=2, parts="square")
    assert s["passed"], s["checks"]
    assert s["metrics"]["max_node_distance_m"] < 2e-3  # the part's centre on the hinge (its radius is 14 mm)
    # the creep along the hinge is the first-order model's too (not a MuJoCo artefact): 10 % of it
    m = s["metrics"]
    assert m["max_creep_speed_along_node_m_s"] == pytest.approx(m["predicted_max_creep_speed_along_node_m_s"], rel=0.1)


@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=pytest.mark.slow), pytest.param(2, marks=pytest.mark.slow)])
def test_chladni_modes_setup1_parts_rest_on_the_node_line(seed):
    # seed 0 in CI: 2.1 s CPU (18 s simulated, two parts)
    # set-up 1 at 60 Hz, triangle and trapezoid: measured (seeds 0-2) on the line after 14-18 s, 0.13-0.18 mm
    # from it, MuJoCo within 0.11 mm and 6e-4 rad of the first-order model after the same time
    s = _run("chladni-modes", seed=seed)
    assert s["passed"], s["checks"]
    m = s["metrics"]
    assert m["max_node_distance_m"] < 2e-3
    assert m["max_creep_speed_along_node_m_s"] == pytest.approx(m["predicted_max_creep_speed_along_node_m_s"], rel=0.1)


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
