"""``feedsim upm force`` and ``jet-map``: contract fields, theory vs numeric, one-line errors."""

from __future__ import annotations

import json
import math

import pytest

from feedsim.cli import main
from feedsim.upm import theory


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_force_json_fields_match_contract(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, err = run(capsys, "upm", "force", "--n1", "2", "--n2", "3", "--psi", "0.1", "--json")
    assert rc == 0 and err == ""
    payload = json.loads(out)
    assert set(payload) == {"theory", "numeric", "sim"}
    assert payload["sim"] is None
    assert payload["theory"] == pytest.approx(theory.theorem1_force(2, 3, 0.1), abs=1e-12)
    # numeric is the independent root-based integral of sign(v): agrees with Theorem 1 to 1e-9
    assert payload["numeric"] == pytest.approx(payload["theory"], abs=1e-9)


def test_force_theory_null_where_no_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = run(capsys, "upm", "force", "--n1", "1", "--n2", "2", "--psi", "0", "--b", "0.5", "--json")
    payload = json.loads(out)
    assert rc == 0 and payload["theory"] is None
    assert payload["numeric"] == pytest.approx(0.2386, abs=5e-4)  # the paper's ~0.24 (4 digits)


def test_force_text_output(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = run(capsys, "upm", "force", "--n1", "1", "--n2", "3", "--psi", "0.4")
    assert rc == 0 and "theory:" in out and "numeric:" in out and "sim:" in out


def test_force_sim_runs_the_gauge(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = run(capsys, "upm", "force", "--n1", "1", "--n2", "2", "--psi", "0", "--b", "0.5", "--sim", "--json")
    payload = json.loads(out)
    assert rc == 0
    assert payload["sim"] == pytest.approx(payload["numeric"], abs=0.02)  # the gauge tolerance


@pytest.mark.parametrize(
    "argv",
    [
        ["upm", "force", "--n1", "0", "--n2", "2", "--psi", "0"],
        ["upm", "force", "--n1", "1.5", "--n2", "2", "--psi", "0"],
        ["upm", "force", "--n1", "1", "--n2", "-3", "--psi", "0"],
        ["upm", "force", "--n1", "1", "--n2", "x", "--psi", "0"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "nan"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "inf"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "1e308"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "-1e7"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "0", "--b", "-0.5"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "0", "--b", "nan"],
        ["upm", "force", "--n1", "1", "--n2", "2", "--psi", "0", "--cycles", "3"],
        ["upm", "force", "--n1", "1", "--n2", "2"],
        ["upm", "force", "--n1", "1000", "--n2", "2", "--psi", "0"],
        ["upm", "jet-map", "--out", "x.png", "--grid", "4"],
        ["upm", "jet-map", "--out", "x.txt"],
        ["upm", "jet-map", "--out", "no/such/dir/x.png"],
        ["upm", "jet-map", "--out", "/proc/j.png"],  # unwritable: refused before any measurement
        ["upm", "jet-map", "--out", "x.png", "--rho", "-1"],
        ["upm", "jet-map", "--out", "x.png", "--rho", "0.01"],
        ["upm", "nosuch"],
    ],
)
def test_bad_input_exits_2_with_one_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    rc, out, err = run(capsys, *argv)
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "Traceback" not in err


def test_upm_help_lists_subcommands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["upm", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "force" in out and "jet-map" in out


def test_numeric_is_finite_for_extreme_phase(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = run(capsys, "upm", "force", "--n1", "3", "--n2", "4", "--psi", "1e6", "--json")
    payload = json.loads(out)
    assert rc == 0 and math.isfinite(payload["numeric"]) and abs(payload["numeric"]) <= 1 / 7 + 1e-9
