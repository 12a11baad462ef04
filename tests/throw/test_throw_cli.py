"""``feedsim throw``: the CLI contract's JSON fields, and every bad-input case of the corpus."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from feedsim.cli import main

_spec = importlib.util.spec_from_file_location(
    "cases_throw", Path(__file__).resolve().parents[1] / "corpus" / "cases_throw.py"
)
cases_throw = importlib.util.module_from_spec(_spec)
sys.modules["cases_throw"] = cases_throw
_spec.loader.exec_module(cases_throw)


def _json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1  # exactly one JSON object
    return json.loads(out)


def test_cycle_contract_fields(capsys):
    p = _json(capsys, ["throw", "cycle", "1jag-triangle", "--grid", "4", "--json"])
    for key in ("part", "stable_edges", "r_grasp", "cycle", "throws_per_cycle", "converged_fraction"):
        assert key in p
    assert p["part"] == "1jag-triangle"
    assert p["stable_edges"] == [0, 1, 2]
    assert set(p["r_grasp"]) == {"0", "1", "2"}
    assert p["cycle"] == [1, 0, 2]  # the paper's Fig. 5 pattern
    assert isinstance(p["throws_per_cycle"], int)
    assert p["sim"] is None


def test_map_contract_fields(capsys):
    p = _json(capsys, ["throw", "map", "1jag-bracket", "--samples", "5", "--json"])
    assert [e["edge"] for e in p["edges"]] == [0, 1, 3, 4]  # edge 2 is unstable
    for e in p["edges"]:
        assert e["r_grasp"] < e["r_flip"] < e["r_max"]
        assert len(e["samples"]) == 5
        for s in e["samples"]:
            assert set(s) == {"r", "edge1", "r1", "kind"}
            assert s["kind"] in ("jog", "flip")


def test_map_and_cycle_report_the_same_r_grasp(capsys):
    # map's r_grasp is Prop. 3.3's R_grasp (as cycle reports it); r_min = max(R_grasp, R_clear) separately
    m = _json(capsys, ["throw", "map", "1jag-triangle", "--samples", "2", "--json"])
    c = _json(capsys, ["throw", "cycle", "1jag-triangle", "--grid", "2", "--json"])
    for e in m["edges"]:
        k = str(e["edge"])
        assert e["r_grasp"] == c["r_grasp"][k]  # the same computation: exactly equal
        assert e["r_min"] == max(c["r_grasp"][k], c["r_clear"][k])


def test_cw_part_file_keeps_given_first_vertex(tmp_path):
    # the triangle written clockwise from (0, 0): edge 0 still starts at the first vertex given, (0, 0)
    from feedsim.throw.part import load_throw_part

    f = tmp_path / "tri_cw.json"
    f.write_text(json.dumps({"vertices": [[0, 0], [0.003, 0.041], [0.048, 0.0]]}))
    cw, ref = load_throw_part(str(f)), load_throw_part("1jag-triangle")
    assert cw.hull_source.tolist() == [0, 2, 1]  # CCW order from the given first vertex
    assert cw.d == pytest.approx(ref.d, abs=1e-15)  # hence the same edge numbering as the built-in
    assert cw.u_l == pytest.approx(ref.u_l, abs=1e-15)


@pytest.mark.parametrize("case", cases_throw.CASES, ids=[c[0] for c in cases_throw.CASES])
def test_bad_input_exits_2_with_one_line(case, tmp_path, capsys):
    cid, argv, fragment = case
    cases_throw.make_files(tmp_path)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2, cid
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, (cid, err)
    assert fragment in lines[0], (cid, lines[0])


def test_bad_input_through_the_console_script():
    # one case end to end in a subprocess: exit status and stderr as a user sees them
    r = subprocess.run(
        [sys.executable, "-m", "feedsim", "throw", "design", "1jag-bracket", "--edge", "2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "unstable" in r.stderr


def test_map_at_a_slow_release_rate_says_there_is_no_flip(capsys, tmp_path):
    # 0.2 rad/s: R_flip ~ 1/theta_dot^2 lies beyond the 5 m search on edges 1 and 2
    argv = ["throw", "map", "1jag-triangle", "--theta-dot", "0.2", "--samples", "3"]
    p = _json(capsys, [*argv, "--json", "--plot", str(tmp_path / "slow.png")])
    assert (tmp_path / "slow.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # the plot copes with no R_flip
    no_flip = [e for e in p["edges"] if e["r_flip"] is None]
    assert no_flip and all(e["r_max"] is None for e in no_flip)
    for e in p["edges"]:
        for q in e["samples"]:  # an undefined sample is null throughout, never a sentinel edge
            assert (q["kind"] is None) == (q["edge1"] is None) == (q["r1"] is None)
            assert q["edge1"] is None or q["edge1"] >= 0
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "nan" not in text
    assert text.count("no flip at this release rate") == len(no_flip)
