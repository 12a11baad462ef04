"""Detect a diverging MuJoCo rollout and say why in one line.

Three signs, checked at every recorded frame (and after every open-loop chunk):
MuJoCo's own warnings (bad qacc/qpos/qvel: MuJoCo then silently resets the
state; full contact/constraint buffers), non-finite state, and kinetic energy
beyond a physical bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from feedsim.errors import SimulationError

# Warnings that mean the trajectory is no longer trustworthy.
_FATAL_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQACC: "bad acceleration (MuJoCo reset the state): the solver diverged",
    mujoco.mjtWarning.mjWARN_BADQPOS: "non-finite or huge positions",
    mujoco.mjtWarning.mjWARN_BADQVEL: "non-finite or huge velocities",
    mujoco.mjtWarning.mjWARN_BADCTRL: "non-finite controls",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "contact buffer full: contacts were dropped",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "constraint buffer full: constraints were dropped",
}
_FATAL_WARNINGS = {int(w): (w.name, what) for w, what in _FATAL_WARNINGS.items()}
_FATAL_INDEX = np.array(list(_FATAL_WARNINGS))


@dataclass(frozen=True)
class DivergenceLimits:
    """Bounds beyond which a rollout counts as diverged.

    Attributes:
        max_speed_m_s: the kinetic energy may not exceed that of the whole
            model's mass moving at this speed (J = 0.5 * total mass * v^2).
    """

    max_speed_m_s: float = 50.0


DEFAULT_LIMITS = DivergenceLimits()


class DivergenceMonitor:
    """Remembers MuJoCo's warning counters and checks a state for divergence."""

    def __init__(self, model: mujoco.MjModel, limits: DivergenceLimits = DEFAULT_LIMITS) -> None:
        self.limits = limits
        total_mass = float(np.sum(model.body_mass))
        self.max_kinetic_j = 0.5 * max(total_mass, 1e-9) * limits.max_speed_m_s**2
        self._seen = np.zeros(int(mujoco.mjtWarning.mjNWARNING), dtype=int)
        self._mv = np.zeros(model.nv)

    def check(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Raise :class:`SimulationError` if ``data`` shows divergence."""
        counts = data.warning.number
        if np.any(counts[_FATAL_INDEX] > self._seen[_FATAL_INDEX]):
            for w, (name, what) in _FATAL_WARNINGS.items():
                if counts[w] > self._seen[w]:
                    self._seen[:] = counts
                    msg = f"simulation diverged at t = {data.time:.6g} s: {what} (MuJoCo warning {name})"
                    raise SimulationError(msg)
        if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            raise SimulationError(f"simulation diverged at t = {data.time:.6g} s: non-finite state")
        if model.nv:
            mujoco.mj_mulM(model, data, self._mv, data.qvel)
            ke = 0.5 * float(self._mv @ data.qvel)
            if ke > self.max_kinetic_j:
                raise SimulationError(
                    f"simulation diverged at t = {data.time:.6g} s: kinetic energy {ke:.3g} J exceeds "
                    f"{self.max_kinetic_j:.3g} J (all mass at {self.limits.max_speed_m_s:g} m/s)"
                )
