"""A device's MuJoCo side: named access, full state, and the one open-loop rollout path.

:class:`Plant` wraps a :class:`feedsim.sim.simulation.Simulation` (the model, its data and,
inside a scenario, the recording).  A device's ``plant.py`` subclasses it and adds accessors
by meaning (``plate_pose()``, ``arm_angle()``) built on the named views here, never on raw
``qpos`` indices.

Frames and units: world frame, z up, metres, seconds, radians; quaternions in MuJoCo's order
``(w, x, y, z)``.  Poses and velocities are MuJoCo's derived quantities: after ``mj_step`` they
describe the state at the start of that step; :meth:`Plant.rollout` and :meth:`Plant.set_state`
end with ``mj_forward``, so there they describe the current state.

Open-loop control goes through :meth:`Plant.rollout` only: the controls run inside
``mujoco.rollout`` (no per-step Python), chunked at the simulation's recorded frames so the
recording and the divergence checks see every frame, exactly as stepping would.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from feedsim.errors import SimulationError
from feedsim.sim.scene import CompiledScene, compile_scene
from feedsim.sim.simulation import Simulation

if TYPE_CHECKING:
    from dm_control import mjcf

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS  # time, qpos, qvel, act, history, plugin state


class Plant:
    """Named access to a simulated device.

    Args:
        sim: the simulation to drive (from ``ctx.simulate(root)`` in a scenario, or
            :meth:`from_root` for an unrecorded one).

    Attributes:
        sim: the wrapped :class:`Simulation`.
        model, data: its ``MjModel`` and ``MjData``.
    """

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.model: mujoco.MjModel = sim.model
        self.data: mujoco.MjData = sim.data
        self._scratch: mujoco.MjData | None = None

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_root(cls, root: mjcf.RootElement | CompiledScene, **kwargs) -> Plant:
        """Compile ``root`` (or take a compiled scene) into an unrecorded simulation.

        Extra keyword arguments go to the subclass's constructor.
        """
        compiled = root if isinstance(root, CompiledScene) else compile_scene(root)
        return cls(Simulation(compiled), **kwargs)

    # -- named elements (MuJoCo named views) -------------------------------------------------
    def body(self, name: str):
        """``data.body(name)``: ``xpos`` (3,) m, ``xquat`` (4,) wxyz, ``cvel``... of body ``name``."""
        return self.data.body(name)

    def joint(self, name: str):
        """``data.joint(name)``: ``qpos``, ``qvel``, ``qacc`` of joint ``name`` (its own units)."""
        return self.data.joint(name)

    def actuator(self, name: str):
        """``data.actuator(name)``: ``ctrl``, ``act``, ``force`` of actuator ``name``."""
        return self.data.actuator(name)

    def sensor(self, name: str):
        """``data.sensor(name)``: ``data`` (the sensor's readings) of sensor ``name``."""
        return self.data.sensor(name)

    def sensor_slice(self, name: str) -> slice:
        """Columns of sensor ``name`` in ``sensordata`` (and in :meth:`rollout`'s result)."""
        s = self.model.sensor(name)
        return slice(int(s.adr[0]), int(s.adr[0] + s.dim[0]))

    def actuator_ids(self, names) -> np.ndarray:
        """``(k,)`` actuator indices of ``names`` (columns of ``ctrl``)."""
        return np.array([self.model.actuator(n).id for n in names], dtype=int)

    # -- parts ---------------------------------------------------------------------------------
    def part_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose of body ``name``: (position (3,) m, quaternion (4,) wxyz)."""
        b = self.data.body(name)
        return b.xpos.copy(), b.xquat.copy()

    def part_velocity(self, name: str) -> np.ndarray:
        """``(6,)`` velocity of body ``name``'s frame: linear (3,) m/s then angular (3,) rad/s, world frame."""
        out = np.empty(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, self.model.body(name).id, out, 0)
        return np.concatenate([out[3:], out[:3]])

    # -- state -----------------------------------------------------------------------------
    def state(self) -> np.ndarray:
        """The full physics state (``mjSTATE_FULLPHYSICS``) of the data, ``(nstate,)``."""
        out = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, self.data, out, STATE_SPEC)
        return out

    def set_state(self, state: np.ndarray) -> None:
        """Restore a state from :meth:`state` and recompute derived quantities (``mj_forward``)."""
        mujoco.mj_setState(self.model, self.data, np.asarray(state, float), STATE_SPEC)
        mujoco.mj_forward(self.model, self.data)

    def state_qpos(self, states: np.ndarray) -> np.ndarray:
        """``(..., nq)`` positions inside ``(..., nstate)`` full-physics states."""
        return np.asarray(states)[..., 1 : 1 + self.model.nq]

    # -- the one open-loop path --------------------------------------------------------------
    def rollout(
        self,
        ctrl: np.ndarray,
        *,
        return_states: bool = False,
        initial_states: np.ndarray | None = None,
        nthread: int | None = None,
    ):
        """Apply a precomputed control sequence inside MuJoCo (``mujoco.rollout``).

        Runs from the current state, chunked at the simulation's recorded frames (each chunk
        one ``mujoco.rollout`` call; the frame is then recorded and checked for divergence),
        and leaves the data at the end with ``ctrl`` set to the last row.  Per-step hooks of
        the simulation are not called (the controls are the whole input).

        Batched, with ``initial_states``: ``B`` independent rollouts from those states in one
        ``mujoco.rollout`` call on ``nthread`` threads (default one per state, at most one per
        core); unrecorded, the plant's data is left as it was.  For measurements (the UPM force
        gauge) that need many runs of one model.

        Args:
            ctrl: ``(nstep, nu)`` controls, one row per step (batched: ``(B, nstep, nu)``).
            return_states: also return the ``(nstep, nstate)`` full-physics states.
            initial_states: ``(B, nstate)`` full-physics start states of a batched rollout.
            nthread: threads of a batched rollout.

        Returns:
            ``(nstep, nsensordata)`` sensor readings after each step, or
            ``(sensordata, states)`` with ``return_states``.

        Raises:
            SimulationError: non-finite sensor data, or a divergence at a recorded frame.
        """
        ctrl = np.asarray(ctrl, dtype=float)
        m, d, sim = self.model, self.data, self.sim
        if initial_states is not None:
            return self._rollout_batch(np.asarray(initial_states, float), ctrl, return_states, nthread)
        if ctrl.ndim != 2 or ctrl.shape[1] != m.nu:
            raise ValueError(f"ctrl must have shape (nstep, {m.nu}), got {ctrl.shape}")
        if self._scratch is None:
            self._scratch = mujoco.MjData(m)
        scratch = self._scratch
        state0 = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
        sensors = np.empty((len(ctrl), m.nsensordata))
        states = np.empty((len(ctrl), len(state0))) if return_states else None
        start = 0
        while start < len(ctrl):
            k = min(len(ctrl) - start, sim.steps_to_next_frame())
            mujoco.mj_getState(m, d, state0, STATE_SPEC)
            st, sens = mj_rollout.rollout(
                m, scratch, state0[None], ctrl[None, start : start + k], initial_warmstart=d.qacc_warmstart[None]
            )
            mujoco.mj_setState(m, d, st[0, -1], STATE_SPEC)
            d.ctrl[:] = ctrl[start + k - 1]
            mujoco.mj_forward(m, d)
            for w in range(int(mujoco.mjtWarning.mjNWARNING)):
                d.warning[w].number += scratch.warning[w].number
                scratch.warning[w].number = 0
            sensors[start : start + k] = sens[0]
            if states is not None:
                states[start : start + k] = st[0]
            sim.advanced(k)
            start += k
        if not np.all(np.isfinite(sensors)):
            raise SimulationError(f"simulation diverged by t = {sim.time_s:.6g} s: non-finite sensor data")
        return (sensors, states) if return_states else sensors

    def _rollout_batch(self, states0: np.ndarray, ctrl: np.ndarray, return_states: bool, nthread: int | None):
        m = self.model
        if ctrl.ndim != 3 or ctrl.shape[0] != len(states0) or ctrl.shape[2] != m.nu:
            raise ValueError(f"batched ctrl must have shape ({len(states0)}, nstep, {m.nu}), got {ctrl.shape}")
        n = nthread if nthread is not None else min(len(states0), os.cpu_count() or 1)
        datas = [mujoco.MjData(m) for _ in range(max(1, n))]
        # one MjData: a plain single-threaded rollout (a list starts MuJoCo's thread pool)
        states, sensors = mj_rollout.rollout(m, datas[0] if len(datas) == 1 else datas, states0, ctrl)
        if not np.all(np.isfinite(sensors)):
            raise SimulationError("batched rollout diverged: non-finite sensor data")
        return (sensors, states) if return_states else sensors
