"""Run a scenario: parameters, seed, recording, summary.

:func:`run_scenario` is what ``feedsim run`` calls; the summary it returns is the
contract's JSON object (``scenario``, ``seed``, ``recording``, ``sim_time_s``,
``wall_time_s``, ``metrics``, ``checks``) plus ``device``, ``parameters``, ``notes``
and ``passed``.
"""

from __future__ import annotations

import importlib.metadata
import time
import weakref
from collections import OrderedDict
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from feedsim import __version__
from feedsim.errors import InputError
from feedsim.paths import RECORDINGS_DIR
from feedsim.recording.writer import Recorder
from feedsim.registry import get_scenario
from feedsim.scenario import Params, Scenario, ScenarioResult
from feedsim.sim.divergence import DEFAULT_LIMITS, DivergenceLimits
from feedsim.sim.frame_metrics import BodySpeeds
from feedsim.sim.scene import CompiledScene, compile_scene, load_scene
from feedsim.sim.simulation import DEFAULT_TF_RATE_HZ, Simulation

_VERSIONED = ("mujoco", "dm-control", "numpy", "trimesh", "coacd", "mcap", "rerun-sdk")


def package_versions() -> dict[str, str]:
    """Versions of feedsim and the packages that shape a run."""
    out = {"feedsim": __version__}
    for name in _VERSIONED:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


class RunContext:
    """What a scenario's ``run`` receives.

    Attributes:
        scenario: the scenario being run.
        params: its resolved parameters.
        seed: the run's seed; ``rng`` is ``numpy.random.default_rng(seed)``.
        recorder: the recording being written (None when not recording).
    """

    def __init__(
        self,
        scenario: Scenario,
        params: Params,
        seed: int,
        recorder: Recorder | None,
        *,
        tf_rate_hz: float = DEFAULT_TF_RATE_HZ,
        prepared: Any = None,
        data_source: Callable[[mujoco.MjModel], mujoco.MjData] | None = None,
    ) -> None:
        self.scenario = scenario
        self.params = params
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.recorder = recorder
        self.tf_rate_hz = tf_rate_hz
        self.prepared = prepared  # Scenario.setup's result (shared between a sweep worker's runs)
        self._data_source = data_source  # a sweep worker's reusable MjData per shared model
        self.simulation: Simulation | None = None
        self._body_speeds: BodySpeeds | None = None

    def load_scene(self, device: str | None = None):
        """The device's MJCF tree (``models/<device>/scene.xml``) to compose parts into."""
        return load_scene(device or self.scenario.device)

    def simulate(
        self, scene, *, limits: DivergenceLimits = DEFAULT_LIMITS, qpos0: np.ndarray | None = None
    ) -> Simulation:
        """Compile ``scene`` (an MJCF tree or a :class:`CompiledScene`) and start its simulation.

        One simulation per run: it is the one the recording shows.  Every run starts from a
        fresh ``MjData`` state: newly allocated, or, for a :class:`CompiledScene` in a sweep
        worker, the worker's one ``MjData`` of that model reset with ``mj_resetData`` (the same
        state bit for bit, without the allocation).  A :class:`CompiledScene` from
        ``Scenario.setup`` is shared by a sweep worker's runs and is not copied (copying its
        textures costs more than the physics of a drop): a run must not change its model,
        except through ``qpos0`` here.

        Args:
            qpos0: optional (nq,) initial generalized positions of this run, written to the
                model's ``qpos0`` (so the first recorded frame already shows them); a scenario
                that passes it for a shared model passes it on every run.  Only free-joint
                entries may differ from the model's: MuJoCo measures slide and hinge joints
                from ``qpos0``, so a new value there would move the reference, not the body
                (ValueError).
        """
        if self.simulation is not None:
            raise RuntimeError("a scenario run records one simulation; simulate() was already called")
        compiled = scene if isinstance(scene, CompiledScene) else compile_scene(scene)
        if qpos0 is not None:
            q = np.asarray(qpos0, dtype=float)
            if q.shape != (compiled.model.nq,):
                raise ValueError(f"qpos0 must have shape ({compiled.model.nq},), got {q.shape}")
            _check_free_only_qpos0(compiled.model, q)
            compiled.model.qpos0[:] = q
        data = self._data_source(compiled.model) if self._data_source is not None and compiled is scene else None
        self.simulation = Simulation(
            compiled, recorder=self.recorder, tf_rate_hz=self.tf_rate_hz, limits=limits, data=data
        )
        if self.scenario.body_speeds and self.recorder is not None:  # every moving body's speed over time
            self._body_speeds = BodySpeeds(compiled.model)
            self.simulation.add_frame_metrics(self._body_speeds)
        return self.simulation

    def own_time_series(self) -> set[str]:
        """The metric names this run's scenario recorded over time itself (not the body speeds)."""
        if self.simulation is None:
            return set()
        auto = set(self._body_speeds.names) if self._body_speeds is not None else set()
        return self.simulation.metric_names - auto

    def event(self, kind: str, message: str = "", **data: Any) -> None:
        """An event at the current simulated time (t = 0 before ``simulate``)."""
        if self.recorder is not None:
            t = self.simulation.time_s if self.simulation is not None else 0.0
            self.recorder.write_event(t, kind, message, **data)

    # -- predictions (/feedsim/predictions; shown as ghosts under world/predicted/...) --------
    def _now_s(self) -> float:
        return self.simulation.time_s if self.simulation is not None else 0.0

    def predict_pose(self, name: str, t_s: float, pos_m, quat_wxyz, label: str = "") -> None:
        """Predicted world pose of body ``name`` at simulated time ``t_s`` (s).

        Args:
            pos_m: (3,) body-frame origin in the world, m.
            quat_wxyz: (4,) body orientation, MuJoCo order (w, x, y, z); recorded as ``quat_xyzw``.
            label: which prediction (``rest_pose``, ``goal``...); the same name and label replace
                the earlier ghost.
        """
        if self.recorder is not None:
            q = np.asarray(quat_wxyz, dtype=float)
            if q.shape != (4,):
                raise ValueError(f"quat_wxyz must have shape (4,), got {q.shape}")
            self.recorder.write_prediction(
                t_s, "pose", name, label=label, issued_t_s=self._now_s(), pos_m=pos_m, quat_xyzw=q[[1, 2, 3, 0]]
            )

    def predict_trajectory(self, name: str, t_s, points_m, label: str = "") -> None:
        """Predicted path of body ``name``: ``points_m`` (N, 3) world positions, m.

        ``t_s``: the simulated time of the first point (s), or (N,) times of every point.
        """
        if self.recorder is not None:
            times = np.atleast_1d(np.asarray(t_s, dtype=float))
            self.recorder.write_prediction(
                float(times[0]),
                "trajectory",
                name,
                label=label,
                issued_t_s=self._now_s(),
                points_m=points_m,
                times_s=times if times.size > 1 else None,
            )

    def predict_fate(self, name: str, t_s: float, fate: str, pos_m=None, label: str = "") -> None:
        """Predicted outcome of body ``name`` at ``t_s`` (s): ``fed``, ``rejected``, ``sorted``...

        ``pos_m``: optional (3,) world position where it is predicted to be, m.
        """
        if self.recorder is not None:
            self.recorder.write_prediction(
                t_s, "fate", name, label=label, issued_t_s=self._now_s(), fate=fate, pos_m=pos_m
            )


class SetupCache:
    """A sweep worker's results of ``Scenario.setup``, by :meth:`Scenario.setup_key` (least recently used out).

    Args:
        maxsize: how many distinct setups to keep (grids over parts keep one per part).
    """

    def __init__(self, maxsize: int = 16) -> None:
        self.maxsize = int(maxsize)
        self._items: OrderedDict[tuple, Any] = OrderedDict()
        self._data: OrderedDict[int, tuple[mujoco.MjModel, mujoco.MjData]] = OrderedDict()
        self._seen: OrderedDict[int, weakref.ref] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def data_for(self, model: mujoco.MjModel) -> mujoco.MjData | None:
        """This worker's one reusable ``MjData`` of ``model``, or None on the model's first run.

        Only a model that comes back in a later run (one shared through ``Scenario.setup``) gets
        one: the first run of a model is only remembered (weakly), so a scenario that compiles a
        new model every run keeps allocating its own ``MjData`` and nothing of it is held here.
        A run's :class:`~feedsim.sim.simulation.Simulation` resets the data (``mj_resetData``)
        before stepping; a worker's runs are sequential, so one per model suffices (least
        recently used out beyond ``maxsize``).
        """
        key = id(model)
        entry = self._data.get(key)
        if entry is not None and entry[0] is model:
            self._data.move_to_end(key)
            return entry[1]
        ref = self._seen.pop(key, None)
        if ref is None or ref() is not model:  # first run of this model (or a dead model's id reused)
            self._seen[key] = weakref.ref(model)
            while len(self._seen) > 4 * self.maxsize:
                self._seen.popitem(last=False)
            return None
        data = mujoco.MjData(model)
        self._data[key] = (model, data)  # the data keeps its model alive, so the id stays its own
        while len(self._data) > self.maxsize:
            self._data.popitem(last=False)
        return data

    def get(self, scenario: Scenario, params: Params) -> Any:
        """The setup for ``params``: reused when this worker built it before, else built now."""
        key = scenario.setup_key(params)
        if key in self._items:
            self._items.move_to_end(key)
            self.hits += 1
            return self._items[key]
        self.misses += 1
        value = scenario.prepare(params)
        self._items[key] = value
        while len(self._items) > self.maxsize:
            self._items.popitem(last=False)
        return value


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def _check_free_only_qpos0(model, q: np.ndarray) -> None:
    """ValueError if ``q`` changes a slide or hinge joint's entry of ``model.qpos0``."""
    for j in range(model.njnt):
        if int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE)):
            adr = model.jnt_qposadr[j]
            if q[adr] != model.qpos0[adr]:
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"#{j}"
                raise ValueError(
                    f"qpos0 changes slide/hinge joint {name!r}, which MuJoCo measures from qpos0: "
                    "build the body at its start pose instead"
                )


def default_recording_path(scenario: str, seed: int) -> Path:
    """``recordings/<scenario>-seed<seed>.mcap``."""
    return RECORDINGS_DIR / f"{scenario}-seed{seed}.mcap"


def run_scenario(
    name: str,
    *,
    seed: int = 0,
    overrides: Mapping[str, str] | None = None,
    out: Path | str | None = None,
    record: bool = True,
    tf_rate_hz: float = DEFAULT_TF_RATE_HZ,
    cache: SetupCache | None = None,
) -> dict[str, Any]:
    """Run scenario ``name`` and return its summary.

    Args:
        seed: seeds ``ctx.rng``; the same seed gives the same recording.
        overrides: ``--set`` strings, parsed with each parameter's type.
        out: recording path (default :func:`default_recording_path`).
        record: False runs without writing a recording (``recording`` is then None).
        tf_rate_hz: ``/tf`` frame rate in simulated time.
        cache: a sweep worker's :class:`SetupCache` (``Scenario.setup`` reused between runs);
            None runs the setup afresh.

    Raises:
        InputError: unknown scenario or parameter, bad value, bad part...
        SimulationError: the rollout diverged.
    """
    scenario = get_scenario(name)
    if seed < 0:
        raise InputError(f"--seed must be >= 0, got {seed}")
    if not (np.isfinite(tf_rate_hz) and tf_rate_hz > 0):
        raise InputError(f"--tf-rate must be > 0 Hz, got {tf_rate_hz}")
    params = scenario.resolve(overrides or {})
    path = None if not record else Path(out) if out is not None else default_recording_path(name, seed)
    if record and path.suffix != ".mcap":
        raise InputError(f"--out {path}: recordings are .mcap files")
    recorder = Recorder(path, tf_rate_hz=tf_rate_hz) if record else None
    wall0 = time.perf_counter()
    try:
        if recorder is not None:
            recorder.write_metadata(
                {
                    "scenario": scenario.name,
                    "device": scenario.device,
                    "seed": int(seed),
                    "parameters": params.as_dict(),
                    "units": {p.name: p.unit for p in scenario.params},
                    "contact_regime": scenario.device_info().contact_regime().as_metadata(),
                    "versions": package_versions(),
                }
            )
        prepared = cache.get(scenario, params) if cache is not None else scenario.prepare(params)
        ctx = RunContext(
            scenario,
            params,
            seed,
            recorder,
            tf_rate_hz=tf_rate_hz,
            prepared=prepared,
            data_source=cache.data_for if cache is not None else None,
        )
        result = scenario.run(ctx)
        if not isinstance(result, ScenarioResult):
            raise RuntimeError(f"scenario {name} returned {type(result).__name__}, not ScenarioResult")
        sim_time = ctx.simulation.time_s if ctx.simulation is not None else 0.0
        checks = [c.as_dict() for c in result.checks]
        if recorder is not None:
            if not ctx.own_time_series():  # a scenario without time series: plot its final metrics
                recorder.write_metrics(sim_time, {k: v for k, v in result.metrics.items() if _is_number(v)})
            recorder.write_event(sim_time, "summary", "", metrics=result.metrics, checks=checks, notes=result.notes)
            recorder.commit()
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    return {
        "scenario": scenario.name,
        "device": scenario.device,
        "seed": int(seed),
        "parameters": params.as_dict(),
        "recording": str(path) if record else None,
        "sim_time_s": sim_time,
        "wall_time_s": time.perf_counter() - wall0,
        "metrics": result.metrics,
        "checks": checks,
        "notes": result.notes,
        "passed": all(c["passed"] for c in checks),
    }
