"""The bowl feeder's track geometry (one frozen dataclass shared by the design tools and the MuJoCo
model generator, ``models/bowl/``, so both use the same numbers) and the straight track's trap drive.

Sources of the values are in ``models/bowl/README.md``.  Metres, radians, hertz.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BowlTrack:
    """Helical track of a vibratory bowl.

    Attributes:
        radius_m: radius of the track wall (the outer wall of the helix), m.
        pitch_m: rise of the helix per turn, m.
        turns: number of turns of the helix.
        width_m: track width (floor 0 <= y <= width in the track frame), m.
        wall_height_m: height of the track wall above the floor, m.
        floor_thickness_m: thickness of the track plate, m.
        tilt_rad: tilt of the floor towards the wall (the wall side is lower), radians.  1 degree:
            enough to keep a part against the wall (at 0 the tetrahedron's fed pose fell off it into the
            trap), while at 3 degrees the tilt's load moves C's gravity projection ~0.65 mm towards the
            wall and shallow wrong poses rode across their traps (``docs/bowl.md``, "The track's tilt").
        vib_angle_rad: angle of the vibration line above the track surface, radians.
        mu: part-track Coulomb friction coefficient.
    """

    radius_m: float = 0.20
    pitch_m: float = 0.04
    turns: float = 1.0
    width_m: float = 0.045
    wall_height_m: float = 0.02
    floor_thickness_m: float = 0.004
    tilt_rad: float = float(np.deg2rad(1.0))
    vib_angle_rad: float = float(np.deg2rad(20.0))
    mu: float = 0.4

    @property
    def slope_rad(self) -> float:
        """Helix angle at the wall: the track's incline (positive: parts climb), radians."""
        return float(np.arctan2(self.pitch_m, 2 * np.pi * self.radius_m))


TRACK = BowlTrack()
DEFAULT_WIDTH_M = TRACK.width_m
# The straight track's trap drive (accel_g, freq_hz, angle_rad): 2.5 g along the vibration line at 20 Hz,
# 20 degrees above the floor, in the sliding regime (< 2.92 g, where hopping begins).  The one definition:
# ``hopping.TRAP_DRIVE`` is this tuple, ``plant.TRAP_DRIVE`` the same values as a ``Drive``.  (The helical
# bowl's drive is a scenario parameter, not a property of the track.)
TRAP_DRIVE: tuple[float, float, float] = (2.5, 20.0, float(np.deg2rad(20.0)))
