"""Seeded runs of the UPM scenarios asserting what they must achieve.

Small configurations run by default (a few seconds of simulated time each); the full-size
runs (8 chips on seeds 0-7, the issue's seeds; one bowtie loop, the default jets-vs-rotations task) are marked
``slow``.
"""

from __future__ import annotations

import math

import pytest

from feedsim.runner import run_scenario
from feedsim.upm.plate import PLATE_HALF_SIZE_M


def _run(name, seed, **overrides):
    s = run_scenario(name, seed=seed, overrides={k: str(v) for k, v in overrides.items()}, record=False)
    return s["metrics"], {c["name"]: c for c in s["checks"]}


def test_bowtie_short_run_tracks_the_moving_goals():
    m, checks = _run("upm-bowtie", 1, loops=0.04, n_predict=6)
    assert m["loops_completed"] >= 0.04 - 1e-9
    assert m["fell_off"] == 0
    assert m["rms_tracking_error_m"] < 0.005  # the goal (full loop: see docs/upm.md)
    assert m["rms_spacing_error_m"] < 0.005  # equidistant within the tracking goal
    assert m["loop_time_s"] < 120.0  # goals did not stall (paper: ~60 s; measured 65 s at 11 mm/s)
    assert checks["focused_displacement_along_jet_m"]["passed"]
    assert checks["crosstalk_ratio"]["passed"]


def test_sort_four_chips_reach_their_halves_away_from_the_edges(tmp_path):
    s = run_scenario(
        "upm-sort",
        seed=2,
        overrides={"n_chips": "4", "start_half_m": "0.1", "max_time_s": "15", "n_predict": "4"},
        out=tmp_path / "sort.mcap",
    )
    m, checks = s["metrics"], {c["name"]: c for c in s["checks"]}
    assert (tmp_path / "sort.mcap").stat().st_size > 0
    assert m["chips_fell_off"] == 0
    assert m["chips_sorted"] == 4
    assert m["sort_time_s"] <= 15.0  # 8 chips take 10-29 s (seeds 0-7); 4 chips from +-0.1 m less
    assert checks["chips_on_correct_half"]["passed"]
    # Chips end inside the safe box plus one pulse's overshoot, far from the 0.203 m edge.
    assert m["max_abs_coordinate_m"] < PLATE_HALF_SIZE_M - 0.03
    assert checks["crosstalk_ratio"]["passed"]  # flat-disc Coulomb vs MuJoCo within 0.1


def test_sort_is_deterministic_to_the_recording_byte(tmp_path):
    kw = {"n_chips": "2", "start_half_m": "0.06", "max_time_s": "1.5", "n_predict": "2"}
    a = run_scenario("upm-sort", seed=5, overrides=kw, out=tmp_path / "a.mcap")
    b = run_scenario("upm-sort", seed=5, overrides=kw, out=tmp_path / "b.mcap")
    assert a["metrics"] == b["metrics"]
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()
    from feedsim.recording.reader import read_recording

    regime = read_recording(tmp_path / "a.mcap").metadata["contact_regime"]
    assert regime["name"] == "upm-free-parts"
    assert regime["numerical_devices"] == [{"name": "normal_load_scaling", "factor": 20.0}]


def test_jets_beat_rotations_on_time_and_crosstalk(tmp_path):
    kw = {"n_parts": "2", "move_m": "0.015", "max_time_s": "6", "n_predict": "4"}
    s = run_scenario("upm-jets-vs-rotations", seed=0, overrides=kw, out=tmp_path / "jr.mcap")
    m, checks = s["metrics"], {c["name"]: c for c in s["checks"]}
    from feedsim.recording.reader import read_recording

    preds = read_recording(tmp_path / "jr.mcap").predictions
    # each penny's goal and move, once per method, recorded for the viewer
    goals = [p for p in preds if p["label"] == "goal"]
    assert sorted(p["name"] for p in goals) == ["penny0", "penny0", "penny1", "penny1"]
    assert {p["kind"] for p in preds if p["label"] == "move"} == {"trajectory"}
    assert math.isfinite(m["time_jets_s"])
    assert m["time_jets_s"] < m["time_rotations_s"]
    assert m["crosstalk_jets_sim"] < 0.5 * m["crosstalk_rotations_sim"]  # measured 0.17 vs 0.9 (4 parts)
    assert m["rotation_condition_number_first"] > 1.0
    assert checks["crosstalk_jets"]["passed"] and checks["crosstalk_rotations"]["passed"]
    assert m["fell_off_jets"] == 0 and m["fell_off_rotations"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))  # seeds 0-7: the set the UPM figures were measured on (docs/upm.md)
def test_sort_full_size_meets_the_goal(seed):
    m, checks = _run("upm-sort", seed)
    assert m["sort_time_s"] <= 30.0  # the goal
    assert m["chips_fell_off"] == 0
    assert all(c["passed"] for c in checks.values())


@pytest.mark.slow
def test_bowtie_full_loop():
    m, checks = _run("upm-bowtie", 0)
    assert m["loops_completed"] >= 1.0 - 1e-9
    assert m["rms_tracking_error_m"] <= 0.005
    assert m["fell_off"] == 0
    assert all(c["passed"] for c in checks.values())


@pytest.mark.slow
def test_jets_vs_rotations_default_task():
    m, checks = _run("upm-jets-vs-rotations", 0)
    assert checks["jets_faster_than_rotations"]["passed"]
    assert checks["jets_less_crosstalk_than_rotations"]["passed"]


@pytest.mark.parametrize("name", ["upm-sort", "upm-bowtie", "upm-jets-vs-rotations"])
def test_every_numeric_parameter_has_physical_bounds(name):
    from feedsim.registry import get_scenario

    for p in get_scenario(name).params:
        if p.type in (int, float):
            assert p.minimum is not None and p.maximum is not None, p.name
            assert p.minimum <= p.default <= p.maximum, p.name


@pytest.mark.parametrize(
    "sets, message",
    [
        (["amplitude_m_s=1e308", "max_time_s=0.5"], "parameter amplitude_m_s: must be <= 1"),
        (["tracking_noise_m=1e308"], "parameter tracking_noise_m: must be <= 0.01"),
        (["coil_spread=0.7"], "parameter coil_spread: must be <= 0.45"),
        (["rho_m=nan"], "parameter rho_m: must be finite"),
    ],
)
def test_out_of_range_parameters_are_one_line_exit_2(capsys, sets, message):
    from feedsim.cli import main

    argv = ["run", "upm-sort", "--no-record"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and message in err
