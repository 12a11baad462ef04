"""``vtrap check``'s per-interval ``kind``/``kinds`` against a brute-force scan of single placements."""

from __future__ import annotations

import json

import numpy as np
from vtrap_brute import placement_safe

from feedsim.bowl import traps
from feedsim.bowl.poses import track_poses
from feedsim.cli import main
from feedsim.parts3d.library import load_part3d

KINDS = ("forward", "backward", "topple_a", "topple_b")


def test_check_kind_is_one_documented_kind_met_first(capsys):
    alpha, beta, width = 1.0, 2.0, 0.045
    assert main(["vtrap", "check", "l-block", "--alpha", str(alpha), "--beta", str(beta), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    poses = {p.id: p for p in track_poses(load_part3d("l-block"))}
    merged = 0
    for r in d["poses"]:
        for u in r["unsafe"]:
            if u["kind"] == "off_track":
                continue
            assert u["kind"] in KINDS and u["kind"] in u["kinds"]
            assert u["kinds"] == [k for k in KINDS if k in u["kinds"]]  # each once, in the documented order
            merged += len(u["kinds"]) > 1
            prep = traps.prepare(poses[r["id"]], width)
            a, b = u["x0_from"], u["x0_to"]
            x_end = b - 1e-4 * (b - a)  # 1e-4 of the interval: inside its last stretch, a kind of its own
            # the x0_to end: the placement the part meets first (independent shapely check: it is unsafe)
            assert traps.placement_state(prep, alpha, beta, x_end) == u["kind"]
            assert not placement_safe(prep.features.geometry(), prep.c, alpha, beta, x_end)
    assert merged >= 1  # this trap has merged intervals (poses 4 and 6): the case the rewrite is for


def test_check_unsafe_intervals_match_brute_force(capsys):
    alpha, beta, width = 1.0, 2.0, 0.045
    poses = track_poses(load_part3d("l-block"))
    for p in poses:
        prep = traps.prepare(p, width)
        if not prep.on_track:
            continue
        for a, b, _ in traps.unsafe_intervals(prep, alpha, beta):
            xs = np.linspace(a, b, 401)[1:-1]
            g = prep.features.geometry()
            # every placement strictly inside a reported unsafe interval is unsafe (grid: 1/400 of it)
            assert not any(placement_safe(g, prep.c, alpha, beta, float(x)) for x in xs), (p.id, a, b)
        # and the placements between reported intervals are safe: the l-block's pose 4 was once reported
        # unsafe from -6.95 mm where it is safe up to -3.70 mm (a lost root of a linear topple test)
        iv = traps.unsafe_intervals(prep, alpha, beta)
        xs = np.linspace(-0.06, 0.06, 1201)  # 0.1 mm grid over the track's whole reach
        inside = np.zeros(xs.shape, bool)
        for a, b, _ in iv:
            inside |= (xs >= a - 1e-9) & (xs <= b + 1e-9)  # 1e-9 m: the intervals' end tolerance
        g = prep.features.geometry()
        assert all(placement_safe(g, prep.c, alpha, beta, float(x)) for x in xs[~inside]), p.id
