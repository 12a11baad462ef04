"""``feedsim chladni modes|figure`` through the CLI core: contract fields, figure file, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.chladni.plate import DEFAULT_PLATE
from feedsim.chladni.plate_modes import plate_modes
from feedsim.cli import main


def _run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_modes_json_follows_the_contract(capsys):
    rc, out, err = _run(capsys, "chladni", "modes", "--setup", "1", "--count", "6", "--json")
    assert rc == 0 and err == ""
    data = json.loads(out)
    assert data["setup"] == 1
    assert set(data["plate"]) == {
        "length_m",
        "width_m",
        "thickness_m",
        "youngs_modulus_pa",
        "poisson_ratio",
        "density_kg_m3",
    }
    assert data["plate"]["length_m"] == DEFAULT_PLATE.length_m
    freqs = [m["freq_hz"] for m in data["modes"]]
    assert [m["index"] for m in data["modes"]] == [1, 2, 3, 4, 5, 6]
    assert freqs == sorted(freqs)
    assert freqs == pytest.approx(plate_modes(1).freq_hz[:6], rel=1e-6)
    # mode 2 is the first torsion mode: one node line along y = b/2 (points [x, y] in metres, on the plate)
    (line,) = data["modes"][1]["node_lines"]
    pts = np.array(line)
    assert pts.shape[1] == 2 and np.allclose(pts[:, 1], 0.2, atol=1e-3)
    for m in data["modes"]:
        for ln in m["node_lines"]:
            a = np.array(ln)
            assert np.all((a[:, 0] >= 0) & (a[:, 0] <= 0.5) & (a[:, 1] >= 0) & (a[:, 1] <= 0.4))


def test_modes_plate_options_scale_frequencies(capsys):
    # Kirchhoff plate: every frequency is proportional to the thickness
    _, out, _ = _run(capsys, "chladni", "modes", "--setup", "2", "--count", "4", "--json")
    _, out2, _ = _run(capsys, "chladni", "modes", "--setup", "2", "--count", "4", "--thickness", "0.006", "--json")
    f1 = np.array([m["freq_hz"] for m in json.loads(out)["modes"]])
    f2 = np.array([m["freq_hz"] for m in json.loads(out2)["modes"]])
    assert json.loads(out2)["plate"]["thickness_m"] == 0.006
    assert f1[0] < 1e-3 and f2[0] < 1e-3  # the rigid rotation about the hinge
    assert f2[1:] == pytest.approx(2 * f1[1:], rel=1e-6)


def test_figure_writes_a_png(capsys, tmp_path):
    out = tmp_path / "fig.png"
    rc, stdout, err = _run(capsys, "chladni", "figure", "--setup", "2", "--freq", "20", "--out", str(out), "--json")
    assert rc == 0 and err == ""
    data = json.loads(stdout)
    assert data["out"] == str(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    # set-up 2 at 20 Hz: the node is the hinge axis
    assert len(data["node_lines"]) == 1 and np.allclose(np.array(data["node_lines"][0])[:, 1], 0.2)


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["chladni", "modes", "--setup", "3"], "--setup"),
        (["chladni", "modes", "--setup", "1", "--thickness", "nan"], "--thickness"),
        (["chladni", "modes", "--setup", "1", "--width", "-0.4"], "width_m"),
        (["chladni", "modes", "--setup", "1", "--count", "0"], "--count"),
        (["chladni", "figure", "--setup", "1", "--freq", "-3", "--out", "x.png"], "frequency"),
        (["chladni", "figure", "--setup", "1", "--freq", "60", "--out", "/nonexistent-dir/x.png"], "--out"),
    ],
)
def test_bad_input_is_one_line_exit_2(capsys, argv, fragment):
    rc, out, err = _run(capsys, *argv)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and fragment in err
