"""The jet's mean force measured by the MuJoCo gauge against eq. 2 (issue 4, item 5)."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.upm import gauge, jets

TOL = 0.02  # mu m g, |sim - eq. 2| (vector norm) at every point: the tolerance
RHO = 0.05  # m: focus scale; the penny (9.5 mm radius) touches through a point foot
DIRECTION = (0.0, 1.0)


def _check(points: np.ndarray) -> np.ndarray:
    res = gauge.measure_jet_map(points, direction_xy=DIRECTION, rho_m=RHO, config=gauge.GaugeConfig(contact="point"))
    model = jets.jet_force_map(points, center_xy=(0.0, 0.0), direction_xy=DIRECTION, rho_m=RHO)
    assert res.tracking_error_m_s < 1e-3  # the plate follows eq. 4 to 0.5 % of |d|
    assert np.allclose(res.normal, 1.0, atol=0.01)  # each part carries its load in the mean
    return np.linalg.norm(res.force - model, axis=1)


def test_jet_map_subset() -> None:
    pts = np.array([[0.0, 0.0], [RHO / 2, 0.0], [0.0, RHO / 2], [-RHO / 2, -RHO / 2], [RHO, RHO / 2]])
    err = _check(pts)
    assert np.all(err <= TOL), np.round(err, 4)


@pytest.mark.slow
def test_jet_map_25_points() -> None:
    ax = np.linspace(-RHO, RHO, 5)
    pts = np.array([[x, y] for y in ax for x in ax])
    err = _check(pts)
    assert len(pts) >= 25 and np.all(err <= TOL), np.round(err, 4)


@pytest.mark.slow
def test_jet_map_other_direction_and_rho() -> None:
    rho, d = 0.04, (np.cos(0.7), np.sin(0.7))
    pts = np.array([[0.0, 0.0], [0.025, 0.0], [-0.02, 0.02], [0.0, -0.04], [0.04, 0.04]])
    res = gauge.measure_jet_map(pts, direction_xy=d, rho_m=rho, config=gauge.GaugeConfig(contact="point"))
    err = np.linalg.norm(res.force - jets.jet_force_map(pts, center_xy=(0, 0), direction_xy=d, rho_m=rho), axis=1)
    assert np.all(err <= TOL), np.round(err, 4)


def test_jet_map_rejects_touching_parts() -> None:
    with pytest.raises(ValueError):
        gauge.measure_jet_map(np.array([[0.0, 0.0], [0.01, 0.0]]), rho_m=RHO)


def test_jet_map_cli_writes_figure(tmp_path, capsys) -> None:
    import json

    from feedsim.cli import main

    out = tmp_path / "fig2.png"
    assert main(["upm", "jet-map", "--out", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(payload["points"]) >= 25 and payload["max_error"] <= TOL
    assert payload["focus_radius_m"] == pytest.approx(2 * payload["rho_m"])
    sim, model = np.array(payload["sim"]), np.array(payload["theory"])
    assert np.linalg.norm(sim - model, axis=1).max() == pytest.approx(payload["max_error"])
