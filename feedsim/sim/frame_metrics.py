"""Time series every recording carries: the speed of each body that can move, per recorded frame.

A scenario's own metrics (tracking error, chips sorted, ...) are logged where the scenario knows
them; these come from the state alone, so a recording of any scenario plots how its parts moved
without the scenario writing a line.  Cost: a few vectorised NumPy operations over the moving
bodies per frame (no MuJoCo call).
"""

from __future__ import annotations

import mujoco
import numpy as np


class BodySpeeds:
    """``<body>_speed_m_s``: the speed of each body with a joint of its own, at every recorded frame.

    The speed is that of the body's frame origin (``xpos``, world, m/s), from MuJoCo's com-based
    body velocities (``cvel``, taken at the root's subtree centre of mass): ``|v + ω × (xpos - c)|``.
    It belongs to the same state as the frame's ``/tf`` poses.  Bodies without a joint (the world,
    welded children, mocap bodies) are left out; unnamed bodies are called ``body<i>``.

    Args:
        model: the simulated model.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.ids = np.flatnonzero(model.body_jntnum > 0)
        self._roots = model.body_rootid[self.ids]
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(i)) or f"body{i}" for i in self.ids]
        self.names = tuple(f"{n}_speed_m_s" for n in names)

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, float]:
        """The speeds now, by metric name (empty if no body can move)."""
        if not len(self.ids):
            return {}
        cvel = data.cvel[self.ids]
        arm = data.xpos[self.ids] - data.subtree_com[self._roots]
        speeds = np.linalg.norm(cvel[:, 3:] + np.cross(cvel[:, :3], arm), axis=1)
        return dict(zip(self.names, speeds.tolist(), strict=True))
