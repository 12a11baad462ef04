"""Note library and greedy multi-part note planner (first-order model); ``feedsim chladni notes``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.chladni.notes import (
    NotePlanner,
    cost,
    distance_to_polyline,
    note_library,
    path_points,
    plan_notes,
)
from feedsim.cli import main
from feedsim.planar import builtin_part

STARTS = [(0.12, 0.08), (0.25, 0.30), (0.40, 0.12)]
TARGETS = [(0.16, 0.12), (0.22, 0.26), (0.37, 0.16)]


@pytest.fixture(scope="module")
def small_library():
    return note_library(count=16)


@pytest.fixture(scope="module")
def parts():
    return [builtin_part(n) for n in ("square", "triangle", "R20")]


def test_library_notes_have_unit_peak_and_distinct_shapes(small_library):
    assert len(small_library) == 16
    peaks = [f.peak_density() for f in small_library.fields]
    assert peaks == pytest.approx([1.0] * 16, rel=1e-9)
    # the frame is models/chladni's: the plate centre is the origin (plate-frame (0.25, 0.2))
    f = small_library.fields[5]
    plate_frame = type(f)(f.response, f.kappa, table_spacing_m=f.table_spacing_m)
    assert np.allclose(f.force_density(np.array([[0.0, 0.0]])), plate_frame.force_density(np.array([[0.25, 0.2]])))


def test_greedy_plan_lowers_the_cost_every_note(small_library, parts):
    plan = plan_notes(small_library, parts, STARTS, TARGETS, max_notes=6)
    assert len(plan.notes) >= 1
    assert np.all(np.diff(plan.costs) < 0)  # each accepted note was verified to lower the cost
    assert plan.cost_final < 0.8 * plan.cost_initial
    assert all(small_library.freqs_hz.min() <= n.freq_hz <= small_library.freqs_hz.max() for n in plan.notes)
    # the predicted poses are the first-order model's: replay note by note
    planner = NotePlanner(small_library, parts)
    q = plan.poses[0].copy()
    q[:, :2] -= (0.25, 0.2)
    for k, note in zip(plan.note_index, plan.notes, strict=True):
        q = planner.predict(k, q, note.duration_s)
    assert np.allclose(q[:, :2] + (0.25, 0.2), plan.final_positions, atol=1e-6)


def test_cost_and_paths():
    assert cost(np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[0.0, 1.0], [1.0, 1.0]])) == pytest.approx(1.0)
    pts = path_points(np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.04]]), 0.01)
    assert len(pts) == 8 and np.allclose(pts[-1], [0.03, 0.04])
    d = distance_to_polyline(np.array([[0.01, 0.005], [0.05, 0.02]]), np.array([[0.0, 0.0], [0.03, 0.0], [0.03, 0.04]]))
    assert d == pytest.approx([0.005, 0.02])


def test_notes_cli_follows_the_contract(capsys):
    rc = main(
        [
            "chladni",
            "notes",
            "--parts",
            "square,triangle",
            "--starts",
            "0.12,0.08;0.25,0.30",
            "--targets",
            "0.16,0.12;0.22,0.26",
            "--max-notes",
            "2",
            "--json",
        ]
    )
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    data = json.loads(out)
    assert {"notes", "predicted_final"} <= set(data)
    assert 1 <= len(data["notes"]) <= 2
    assert all(set(n) == {"freq_hz", "duration_s"} and n["duration_s"] > 0 for n in data["notes"])
    assert np.array(data["predicted_final"]).shape == (2, 2)
    assert data["cost_final"] < data["cost_initial"]


def test_two_note_look_ahead_returns_a_verified_pair(small_library, parts):
    # with single notes disabled (tries=0) the planner must fall back to a pair whose simulated cost is lower
    planner = NotePlanner(small_library, parts, tries=0, pairs=4)
    q = np.column_stack([np.array(STARTS) - (0.25, 0.2), np.zeros(3)])
    t = np.array(TARGETS) - (0.25, 0.2)
    move = planner.step(q, t)
    assert move is not None and len(move) == 2
    (k1, t1, q1), (k2, t2, q2) = move
    assert np.allclose(planner.predict(k1, q, t1), q1) and np.allclose(planner.predict(k2, q1, t2), q2)
    assert cost(q2, t) < cost(q, t)
