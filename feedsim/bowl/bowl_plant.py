"""The helical bowl's MuJoCo helpers beyond :mod:`feedsim.bowl.plant` (which builds and drives the bowl):
a part placed resting on the helix in a track pose, and where a part is (its zone) in the bowl frame.

Frames: the bowl body's frame (origin at the centre of the bottom surface, z the bowl axis); track
poses as :mod:`feedsim.bowl.poses` (floor z = 0, wall y = 0, C at x = 0).  Metres, radians, wxyz.
"""

from __future__ import annotations

import mujoco
import numpy as np
from dm_control import mjcf

from feedsim.bowl import helix
from feedsim.bowl.poses import TrackPose
from feedsim.bowl.track import BowlTrack
from feedsim.parts3d.part import Part3D
from feedsim.sim.scene import add_part


def add_part_on_helix(
    root: mjcf.RootElement, part: Part3D, pose: TrackPose, name: str, *, track: BowlTrack, theta: float
) -> None:
    """Add ``part`` resting on the helix in ``pose`` with C at angle ``theta`` (bowl at rest, phase 0)."""
    pos, R = helix.pose_on_helix(track, pose.transform, np.asarray(part.mesh.vertices), theta)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    add_part(root, part, name=name, pos=pos, quat_wxyz=q)


def part_polar(data: mujoco.MjData, name: str) -> tuple[float, float, np.ndarray]:
    """(r m, theta rad in [0, 2 pi), bowl-frame position (3,)) of body ``name``'s centre of mass."""
    R = data.body("bowl").xmat.reshape(3, 3)
    x = R.T @ (data.body(name).xipos - data.body("bowl").xpos)
    return float(np.hypot(x[0], x[1])), float(np.arctan2(x[1], x[0]) % (2 * np.pi)), x


def part_zone(data: mujoco.MjData, name: str, track: BowlTrack, trap: helix.HelixTrap) -> str:
    """:func:`feedsim.bowl.helix.zone_of` of body ``name`` now."""
    r, th, x = part_polar(data, name)
    return helix.zone_of(track, trap, r, th, float(x[2]))


TRAP_WALL_MU = 0.2
"""Friction of the polished straight insert and its lead-in (:func:`polish_trap_wall`).  Measured on the
1-degree track (l-block fed pose on the round wall 12 degrees before the trap's zone; docs/bowl.md): at
the track's mu 0.4 it keeps its round-wall heading on the lead-in, spins nose-out and falls into the
pit; at 0.1, 0.2 and 0.3 it turns onto the chord and crosses (from 20 degrees upstream it crosses at
0.2 and 0.4 alike)."""


def polish_trap_wall(root: mjcf.RootElement, track: BowlTrack, mu: float = TRAP_WALL_MU) -> int:
    """Give the trap's straight wall insert and lead-in wedges (the wall pieces after the round wall's
    segments, :func:`feedsim.bowl.helix.wall_pieces`) Coulomb friction ``mu`` against the parts: priority
    1, so MuJoCo takes their friction instead of the larger of the pair.  Returns how many geoms changed."""
    n_round = len(helix.wall_pieces(track))
    k = 0
    for g in root.find_all("geom"):
        name = g.name or ""
        if name.startswith("wall") and name.endswith("_collision") and int(name[4:].split("_")[0]) >= n_round:
            g.priority = 1
            g.friction = [mu, 0.005, 0.0001]
            k += 1
    return k
