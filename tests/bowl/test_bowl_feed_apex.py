"""bowl-feed's default part (the hex prism) at its designed trap with the apex upstream of the straight
insert's middle (``trap_apex_m``): single parts placed on the round wall upstream of the lead-in.

Why the apex moved: the bowl's twist conveys along circles, so on the straight insert the drive points
into the wall upstream of its middle and away from it downstream (asin(x / R)).  With the apex at the
middle, the fed pose crossing the pit drifted 2-4 mm off the insert (its designed trap tolerates ~1 mm:
critical beta 2.383 rad at 1 mm off against beta 2.3826) and fell (measured: 2 of 3 starts); 20 mm
upstream it crossed from all 6 starts tried (docs/bowl.md)."""

from __future__ import annotations

import pytest

from tests.bowl.test_bowl_feed import DEFAULTS, _bowl_with_part, _zone_after

HEX = "hex-prism"


def test_hex_unreliable_rejection_leaves_the_track_at_the_trap():
    """Pose 1 (on a side, the rejection the dynamic criterion calls unreliable: tip ratio 1.48) does not
    cross: it tips into the pit (measured: off the track towards the centre at 4.0 s; 6 s allowed)."""
    plant, trap = _bowl_with_part(1, part_name=HEX, apex_x_m=DEFAULTS["trap_apex_m"], theta_deg=240.0)
    zone, _ = _zone_after(plant, trap, 6.0)
    assert zone in ("pit", "centre")


@pytest.mark.slow
@pytest.mark.parametrize("theta_deg", [234.0, 240.0, 246.0])
def test_hex_fed_pose_crosses_with_the_apex_upstream(theta_deg):
    """The fed pose (2, lying flat) from the round wall crosses at bowl-feed's apex (20 mm upstream of the
    insert's middle): measured past the trap's zone at 4.5-5.5 s from starts at 234-249 degrees, C 12.8-17.1
    mm off the insert within 30 mm of the apex (13 mm: flat on the wall); 12 s allowed."""
    plant, trap = _bowl_with_part(2, part_name=HEX, apex_x_m=DEFAULTS["trap_apex_m"], theta_deg=theta_deg)
    zone, _ = _zone_after(plant, trap, 12.0)
    assert zone == "past_trap"


@pytest.mark.slow
@pytest.mark.parametrize("theta_deg", [242.0, 246.0])
def test_hex_fed_pose_falls_with_the_apex_at_the_insert_middle(theta_deg):
    """Why the apex moved: with it at the insert's middle the same fed pose leaves the insert past the apex
    (C up to 35-53 mm off it) and falls through the pit (measured from both starts, at 3.5-3.8 s; 8 s
    allowed)."""
    plant, trap = _bowl_with_part(2, part_name=HEX, apex_x_m=0.0, theta_deg=theta_deg)
    zone, _ = _zone_after(plant, trap, 8.0)
    assert zone in ("pit", "centre")
