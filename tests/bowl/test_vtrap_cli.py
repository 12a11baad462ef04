"""``feedsim vtrap design|check`` and ``feedsim bowl convey``: contract fields, consistency, bad input."""

from __future__ import annotations

import json
import math

import pytest

from feedsim.bowl.track import TRACK
from feedsim.cli import main

# Bad input: tests/corpus/cases_vtrap.py, run by tests/corpus/test_corpus.py.


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_design_contract_fields(capsys):
    rc, out, err = _run(
        capsys, ["vtrap", "design", "l-block", "--alpha-range", "0.6,1.2", "--dynamic-alphas", "2", "--json"]
    )
    assert rc == 0, err
    d = json.loads(out)
    assert {"part", "width", "poses", "solutions", "dynamic_trap"} <= set(d)
    t = d["dynamic_trap"]
    assert {"pose", "alpha", "beta", "reliable", "min_tip_ratio", "beta_margin_rad", "rejections"} <= set(t)
    assert t["pose"] in d["fed_poses"] and t["tilt_rad"] == pytest.approx(TRACK.tilt_rad)
    assert d["width"] == pytest.approx(0.045)
    assert all({"id", "floor_features", "com"} <= set(p) for p in d["poses"])
    assert all({"pose", "alpha", "beta_min", "beta_max"} <= set(s) for s in d["solutions"])
    alphas = sorted(s["alpha"] for s in d["solutions"])
    assert max(b - a for a, b in zip(alphas[:-1], alphas[1:], strict=True)) <= math.radians(0.5) + 1e-12
    # check agrees: a trap in the middle of a solution interval passes exactly its pose
    s = d["solutions"][len(d["solutions"]) // 2]
    beta = 0.5 * (s["beta_min"] + s["beta_max"])
    rc, out, err = _run(
        capsys, ["vtrap", "check", "l-block", "--alpha", repr(s["alpha"]), "--beta", repr(beta), "--json"]
    )
    assert rc == 0, err
    c = json.loads(out)
    assert [p["id"] for p in c["poses"] if p["passes"]] == [s["pose"]]
    # every rejected pose carries the dynamic criterion, the fed pose its stability margin
    for p in c["poses"]:
        if p["passes"]:
            assert p["stability_margin_m"] is not None
        elif p["on_track"]:
            assert p["tip_ratio"] is not None and p["rejection_reliable"] == (p["tip_ratio"] >= 2.0)


def test_design_with_hopping_is_a_subset(capsys):
    argv = ["vtrap", "design", "box", "--alpha-range", "0.6,0.8", "--dynamic-alphas", "0", "--json"]
    rc, out, _ = _run(capsys, argv)
    quasi = json.loads(out)["solutions"]
    rc, out, err = _run(capsys, [*argv, "--jump", "0.004", "--slide", "0.001"])
    assert rc == 0, err
    d = json.loads(out)
    assert d["hopping"]["solutions_quasi_static"] == quasi
    assert 0 <= d["hopping"]["beta_min_tolerance_rad"] <= d["beta_tolerance_rad"]  # beta_min to the stated bound
    qa = {s["alpha"]: s for s in quasi}
    for s in d["solutions"]:
        assert s["alpha"] in qa and qa[s["alpha"]]["beta_min"] <= s["beta_min"] <= s["beta_max"]


def test_convey_fields(capsys):
    rc, out, err = _run(
        capsys,
        [
            "bowl",
            "convey",
            "--accel-g",
            "3.5",
            "--freq",
            "60",
            "--angle-deg",
            "20",
            "--slope-deg",
            "3",
            "--mu",
            "0.4",
            "--json",
        ],
    )
    assert rc == 0, err
    d = json.loads(out)
    assert d["motion"] == "hop" and d["speed_m_s"] > 0 and d["jump_m"] != 0 and d["sim"] is None
    assert set(d) >= {"motion", "speed_m_s", "jump_m", "slide_m", "sim"}


def test_check_text_gives_no_tip_ratio_off_the_track(capsys):
    """An off-track pose is rejected for sure: the text says so without a tip ratio (audit finding 15)."""
    rc, out, err = _run(capsys, ["vtrap", "check", "l-block", "--alpha", "0.637", "--beta", "2.7979", "--json"])
    assert rc == 0, err
    off = [p["id"] for p in json.loads(out)["poses"] if not p["on_track"]]
    assert off, "the l-block has a pose too wide for the 45 mm track"
    rc, out, err = _run(capsys, ["vtrap", "check", "l-block", "--alpha", "0.637", "--beta", "2.7979"])
    assert rc == 0, err
    for pid in off:
        line = next(ln for ln in out.splitlines() if ln.strip().startswith(f"pose {pid}:"))
        assert "not stable on the track" in line and "tip ratio" not in line
    assert "tip ratio" in out  # the on-track rejections still give theirs
