"""Detect a diverging MuJoCo rollout and say why in one line.

Three signs, checked at every recorded frame (and after every open-loop chunk), i.e. once
per chunk of MuJoCo steps, never per step in Python:

- MuJoCo's own warnings (bad qacc/qpos/qvel: MuJoCo then silently resets the state; bad
  controls; full contact/constraint buffers).  The counters are cumulative, so a warning
  raised at any step of the chunk is caught at the chunk's end.
- Non-finite generalized positions or velocities at the chunk's end (inside the chunk MuJoCo
  itself flags them: ``mj_step`` checks qpos/qvel before integrating, warns and resets).
- Kinetic energy ``0.5 qvel^T M qvel`` at the chunk's end beyond a physical bound.

:meth:`DivergenceMonitor.check` first runs a scalar pre-filter: the warning counters
compared as raw bytes with the last ones seen, and the kinetic energy (MuJoCo's own
``mj_energyVel``, one call; ``data.energy`` is restored afterwards) finite and within the
bound less a relative 1e-9, so a rounding difference from the diagnosis' numpy sum can only
send a borderline state to the diagnosis; a few microseconds.  Only when it trips does the full
per-warning, per-element diagnosis run, which decides what is reported.

The pre-filter misses no state that MuJoCo stepped to (``mj_step``, ``mujoco.rollout``):
non-finite velocities make the energy non-finite (M is positive definite), and a non-finite
position at a chunk's end needs a non-finite or huge velocity in its last integration (energy)
or an already bad position at that step's start, which ``mj_step`` flags itself (counter).  So
it changes the cost, never the outcome, for every stepped state; a position written by hand
(``data.qpos[0] = nan`` right before :meth:`check`) is found by the full diagnosis
(:meth:`diagnose`), or by MuJoCo at the next step.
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
    """Remembers MuJoCo's warning counters and checks a state for divergence.

    Args:
        model: the model the checked data belong to (its total mass sets the energy bound).
        limits: the bounds.
        data: optionally the one ``MjData`` this monitor will check; its warning counters at
            construction become the baseline (a reused, reset ``MjData`` starts at zero).
    """

    def __init__(
        self, model: mujoco.MjModel, limits: DivergenceLimits = DEFAULT_LIMITS, data: mujoco.MjData | None = None
    ) -> None:
        self.limits = limits
        total_mass = float(model.body_mass.sum())
        self.max_kinetic_j = 0.5 * max(total_mass, 1e-9) * limits.max_speed_m_s**2
        self._clean_max_kinetic_j = self.max_kinetic_j * (1.0 - 1e-9)
        # The last counters seen, in MuJoCo's own dtype once a data was seen (compared as raw bytes).
        self._seen = np.zeros(int(mujoco.mjtWarning.mjNWARNING), dtype=int)
        self._data = data
        if data is not None:  # live views of its counters and energies (fixed buffers of the MjData)
            self._counts, self._energy = data.warning.number, data.energy
            self._seen = self._counts.copy()
        self._seen_bytes = self._seen.tobytes()
        self._mv = np.zeros(model.nv)
        self._nv = model.nv

    def clean(self, model: mujoco.MjModel, data: mujoco.MjData) -> bool:
        """The scalar pre-filter: True when a stepped ``data`` shows no sign of divergence.

        No warning counter changed since the last check, and the kinetic energy finite and
        within the bound (NaN fails every comparison).  See the module docstring for why this
        covers non-finite positions of a stepped state.
        """
        if data is self._data:
            counts, energy = self._counts, self._energy
        else:
            counts, energy = data.warning.number, data.energy
        if counts.tobytes() != self._seen_bytes:
            return False
        if self._nv:
            saved = energy[1]  # what MuJoCo left there (its own energy, when enabled)
            mujoco.mj_energyVel(model, data)  # energy[1] = 0.5 qvel' M qvel, M of the last forward
            kinetic_j = energy[1]
            energy[1] = saved
            if not kinetic_j <= self._clean_max_kinetic_j:
                return False
        return True

    def check(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Raise :class:`SimulationError` if ``data`` shows divergence."""
        if self.clean(model, data):
            return
        self.diagnose(model, data)

    def diagnose(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """The full check, for any state: which warning, non-finite state, or energy beyond the bound."""
        counts = data.warning.number
        if np.any(counts[_FATAL_INDEX] > self._seen[_FATAL_INDEX]):
            for w, (name, what) in _FATAL_WARNINGS.items():
                if counts[w] > self._seen[w]:
                    self._seen = np.array(counts)
                    self._seen_bytes = self._seen.tobytes()
                    msg = f"simulation diverged at t = {data.time:.6g} s: {what} (MuJoCo warning {name})"
                    raise SimulationError(msg)
        # No fatal warning is new: only harmless ones (inertia) changed; they are the new baseline.
        self._seen = np.array(counts)
        self._seen_bytes = self._seen.tobytes()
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
