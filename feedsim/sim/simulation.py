"""The stepping loop every scenario uses: hooks, recording, divergence checks.

Time advances in MuJoCo steps of ``model.opt.timestep``.  Every
``record_every`` steps (the recording rate, :data:`DEFAULT_TF_RATE_HZ` of simulated time)
the world pose of every body goes to ``/tf`` and the state is checked for
divergence.  Between frames, if no per-step hook is registered, MuJoCo steps
the whole chunk itself (``mj_step(..., nstep)``), so the runner costs no
per-step Python.  Open-loop control sequences run inside ``mujoco.rollout`` through
:meth:`feedsim.sim.plant.Plant.rollout`, which reports its steps with :meth:`Simulation.advanced`.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from feedsim.recording.writer import Recorder
from feedsim.sim.defaults import DEFAULT_TF_RATE_HZ  # re-exported: the runner imports it from here
from feedsim.sim.divergence import DEFAULT_LIMITS, DivergenceLimits, DivergenceMonitor
from feedsim.sim.scene import CompiledScene

Hook = Callable[[mujoco.MjModel, mujoco.MjData], None]
FrameMetrics = Callable[[mujoco.MjModel, mujoco.MjData], dict[str, float]]


class Simulation:
    """A model, its state, and the recording it writes.

    Args:
        scene: the compiled model with its XML and assets (attached to the recording).
        recorder: where frames, events and metrics go; None records nothing.
        tf_rate_hz: ``/tf`` frame rate in simulated time.
        limits: divergence bounds.
        data: an ``MjData`` of ``scene.model`` to reuse (a sweep worker keeps one per model);
            it is reset with ``mj_resetData``, which leaves it as a fresh ``MjData(model)``
            (the same trajectory, bit for bit), at ~1 % of the cost.  None allocates one.
    """

    def __init__(
        self,
        scene: CompiledScene,
        *,
        recorder: Recorder | None = None,
        tf_rate_hz: float = DEFAULT_TF_RATE_HZ,
        limits: DivergenceLimits = DEFAULT_LIMITS,
        data: mujoco.MjData | None = None,
    ) -> None:
        self.scene = scene
        self.model = scene.model
        if data is None:
            self.data = mujoco.MjData(self.model)
        else:
            if data.model is not self.model:
                raise ValueError("data must be an MjData of scene.model")
            mujoco.mj_resetData(self.model, data)
            self.data = data
        self.recorder = recorder
        dt = self.model.opt.timestep
        self.record_every = max(1, int(round(1.0 / (tf_rate_hz * dt))))
        self._hooks: list[tuple[Hook, int]] = []
        self._frame_metrics: list[FrameMetrics] = []
        self.metric_names: set[str] = set()  # every metric name recorded as a time series so far
        self._monitor = DivergenceMonitor(self.model, limits, data=self.data)
        self._steps = 0
        mujoco.mj_forward(self.model, self.data)
        if recorder is not None:
            recorder.attach_model(self.model, scene.xml, scene.assets)
            recorder.write_tf(self.data.time, self.data)

    # -- state access -------------------------------------------------------------
    @property
    def time_s(self) -> float:
        """Simulated time, s."""
        return float(self.data.time)

    @property
    def timestep_s(self) -> float:
        """MuJoCo step, s."""
        return float(self.model.opt.timestep)

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose of body ``name``: (position (3,) m, quaternion (4,) wxyz)."""
        b = self.data.body(name)
        return b.xpos.copy(), b.xquat.copy()

    def reset_to(
        self, qpos: np.ndarray | None = None, qvel: np.ndarray | None = None, *, act: np.ndarray | None = None
    ) -> None:
        """Set the state at the current time and recompute derived quantities.

        Args:
            qpos: (nq,) generalized positions (m / rad / quaternions); None keeps them.
            qvel: (nv,) generalized velocities; None keeps them.
            act: (na,) actuator activations (e.g. voice-coil filter states); None keeps them.
        """
        if qpos is not None:
            self.data.qpos[:] = qpos
        if qvel is not None:
            self.data.qvel[:] = qvel
        if act is not None:
            self.data.act[:] = act
        mujoco.mj_forward(self.model, self.data)

    # -- hooks, events, metrics ----------------------------------------------------
    def add_hook(self, fn: Hook, *, period_steps: int = 1) -> None:
        """Call ``fn(model, data)`` before every ``period_steps``-th step (controllers, force fields)."""
        if period_steps < 1:
            raise ValueError("period_steps must be >= 1")
        self._hooks.append((fn, int(period_steps)))

    def add_frame_metrics(self, fn: FrameMetrics) -> None:
        """Record ``fn(model, data)`` (scalars by name) at every recorded frame; nothing without a recorder."""
        if self.recorder is not None:
            self._frame_metrics.append(fn)

    def event(self, kind: str, message: str = "", **data) -> None:
        """Record an event at the current simulated time."""
        if self.recorder is not None:
            self.recorder.write_event(self.time_s, kind, message, **data)

    def metric(self, name: str, value: float) -> None:
        """Record a scalar sample at the current simulated time."""
        self.metrics(**{name: value})

    def metrics(self, **values: float) -> None:
        """Record several scalars sampled at the current simulated time (one message)."""
        if self.recorder is not None:
            self.recorder.write_metrics(float(self.data.time), values)
            self.metric_names.update(values)

    # -- stepping -----------------------------------------------------------------
    def _frame(self) -> None:
        d = self.data
        self._monitor.check(self.model, d)
        rec = self.recorder
        if rec is not None:  # per frame: the time read once, the recorder called directly
            t_s = float(d.time)
            rec.write_tf(t_s, d)
            for fn in self._frame_metrics:
                values = fn(self.model, d)
                if values:
                    rec.write_metrics(t_s, values)
                    self.metric_names.update(values)

    def _advance(self, n: int) -> None:
        """Step ``n`` times (n <= steps to the next frame), hooks first each step."""
        if not self._hooks:
            mujoco.mj_step(self.model, self.data, nstep=n)
            self._steps += n
            return
        m, d = self.model, self.data
        for _ in range(n):
            for fn, period in self._hooks:
                if self._steps % period == 0:
                    fn(m, d)
            mujoco.mj_step(m, d)
            self._steps += 1

    def steps_to_next_frame(self) -> int:
        """Steps left until the next recorded frame (1 .. ``record_every``)."""
        return self.record_every - self._steps % self.record_every

    def advanced(self, n: int) -> None:
        """Account for ``n`` steps MuJoCo took outside :meth:`step` (``mujoco.rollout``).

        ``n`` must not cross a frame (at most :meth:`steps_to_next_frame`); the frame is
        recorded and checked when ``n`` reaches it.
        """
        if not 0 <= n <= self.steps_to_next_frame():
            raise ValueError(f"advanced({n}): must be between 0 and {self.steps_to_next_frame()} steps")
        self._steps += int(n)
        if n and self._steps % self.record_every == 0:
            self._frame()

    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps, recording a frame every ``record_every`` steps."""
        remaining = int(n)
        while remaining > 0:
            to_frame = self.record_every - self._steps % self.record_every
            k = min(remaining, to_frame)
            self._advance(k)
            remaining -= k
            if self._steps % self.record_every == 0:
                self._frame()

    def run(self, duration_s: float, *, until: Callable[[Simulation], bool] | None = None) -> bool:
        """Advance by ``duration_s`` of simulated time.

        Args:
            until: optional predicate evaluated at every recorded frame; the run
                stops early (returning True) as soon as it holds.

        Returns:
            True if ``until`` stopped the run, else False.
        """
        total = int(round(duration_s / self.timestep_s))
        done = 0
        if not self._hooks:  # what step() does, inlined: one Python pass per frame, MuJoCo steps the chunk
            m, d, every = self.model, self.data, self.record_every
            while done < total:
                k = min(total - done, every - self._steps % every)
                mujoco.mj_step(m, d, nstep=k)
                self._steps += k
                done += k
                if self._steps % every == 0:
                    self._frame()
                    if until is not None and until(self):
                        return True
            return False
        while done < total:
            to_frame = self.record_every - self._steps % self.record_every
            k = min(total - done, to_frame)
            self.step(k)
            done += k
            if until is not None and self._steps % self.record_every == 0 and until(self):
                return True
        return False
