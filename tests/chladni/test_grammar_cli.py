"""``feedsim grammar plan``: the contract's JSON, the graph files, and one-line errors on bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from feedsim.cli import main
from tests.corpus import cases_grammar


@pytest.fixture()
def fields_file(tmp_path):
    cases_grammar.make_files(tmp_path)
    return tmp_path


def test_plan_json_r30_one_operator(fields_file, capsys):
    assert (
        main(["grammar", "plan", "R30", "--fields", str(fields_file / "good.json"), "--samples", "11", "--json"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    for key in ("part", "plan", "equilibria"):  # the contract's fields
        assert key in out
    assert out["part"] == "R30"
    assert out["plan"] in (["A", "B"], ["B", "A"])  # one operator of {A, B}
    for e in out["equilibria"]:
        assert set(e) >= {"operator", "x", "y", "theta"}
        assert math.hypot(e["x"] - 0.06, e["y"] - 0.04) < 1e-6  # R30 rests on the lines' intersection


def test_plan_writes_dot_and_png(fields_file, capsys, tmp_path):
    dot, png = tmp_path / "g.dot", tmp_path / "g.png"
    rc = main(
        [
            "grammar",
            "plan",
            "R30",
            "--fields",
            str(fields_file / "good.json"),
            "--dot",
            str(dot),
            "--png",
            str(png),
            "--samples",
            "11",
            "--json",
        ]
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["dot"] == str(dot) and dot.read_text().startswith('digraph "grammar R30"')
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("case", cases_grammar.CASES, ids=[c[0] for c in cases_grammar.CASES])
def test_bad_input_one_line_exit_2(case, tmp_path, capsys):
    cases_grammar.make_files(tmp_path)
    _, argv, fragment = case
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert fragment in lines[0], lines[0]


def test_bad_input_as_a_process_no_traceback(tmp_path):
    """One case end to end through the console entry point (the in-process cases share its code path)."""
    cases_grammar.make_files(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-m", "feedsim", "grammar", "plan", "R20", "--fields", str(tmp_path / "nan_angle.json")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "angle must be finite" in proc.stderr
