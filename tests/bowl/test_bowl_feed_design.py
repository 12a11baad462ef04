"""bowl-feed's trap: by default the part's designed trap (``vtrap design PART``'s ``dynamic_trap``),
computed at the start of the run by feedsim's design code; a trap set by the caller needs both angles."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from feedsim.errors import InputError
from feedsim.registry import get_scenario
from feedsim.runner import run_scenario

DEFAULTS = {q.name: q.default for q in get_scenario("bowl-feed").params}


def test_default_trap_is_designed_and_feeds_exactly_its_pose():
    """The default part's designed trap feeds exactly the pose the design names (the quasi-static check,
    independent of the search that chose it).  For the hex prism the design calls pose 1's rejection
    unreliable (tip ratio 1.48): it was rejected 20/20 on the straight track and in the bowl (docs/bowl.md)."""
    from feedsim.bowl.poses import track_poses
    from feedsim.bowl.track import TRACK
    from feedsim.bowl.traps import check
    from feedsim.parts3d import load_part3d
    from scenarios.bowl_feed import designed_trap

    part = load_part3d(DEFAULTS["part"])
    poses = track_poses(part)
    track = replace(TRACK, tilt_rad=DEFAULTS["tilt_rad"])
    dt = designed_trap(part, poses, track, (DEFAULTS["accel_g"], DEFAULTS["freq_hz"], DEFAULTS["angle_rad"]))
    assert dt is not None
    fed = [r["id"] for r in check(poses, track.width_m, dt.alpha, dt.beta) if r["passes"]]
    assert fed == [dt.pose]
    assert 0.0 < dt.alpha < dt.beta < np.pi


@pytest.mark.parametrize("overrides", [{"alpha": "0.6"}, {"beta": "2.6"}, {"alpha": "2.7", "beta": "2.6"}])
def test_a_callers_trap_needs_both_angles_in_order(overrides):
    """alpha alone, beta alone, or alpha >= beta is refused before anything is simulated."""
    with pytest.raises(InputError):
        run_scenario("bowl-feed", seed=0, overrides={**overrides, "duration_s": "0.5", "n_parts": "1"}, record=False)
