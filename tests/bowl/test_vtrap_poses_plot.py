"""``vtrap design --poses-plot``: every pose over the recommended trap, at a placement that shows its fate."""

from __future__ import annotations

import json

from feedsim.bowl import traps
from feedsim.bowl.plots import shown_placement
from feedsim.bowl.poses import track_poses
from feedsim.cli import main
from feedsim.parts3d.library import load_part3d


def test_poses_plot_draws_the_recommended_trap(capsys, tmp_path):
    out = tmp_path / "poses.png"
    argv = ["vtrap", "design", "l-block", "--alpha-range", "0.6,1.2", "--dynamic-alphas", "2"]
    assert main([*argv, "--poses-plot", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["poses_plot"] == str(out) and out.stat().st_size > 10_000  # a real figure, not an empty canvas
    t = d["dynamic_trap"]
    poses = track_poses(load_part3d("l-block"))
    rows = {r["id"]: r for r in traps.check(poses, d["width"], t["alpha"], t["beta"])}
    for p in poses:
        prep = traps.prepare(p, d["width"])
        _, state = shown_placement(prep, t["alpha"], t["beta"])
        if not prep.on_track:
            assert state == "off_track"
        elif rows[p.id]["passes"]:
            assert state == "safe"
        else:  # the drawn placement is one where the trap really rejects the pose
            assert state in ("forward", "backward", "topple_a", "topple_b")
    assert rows[t["pose"]]["passes"]
