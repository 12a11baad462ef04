"""What a scenario is: its parameters, its run function, and what it reports.

A scenario script ``scenarios/<name>.py`` defines a module-level ``SCENARIO``::

    SCENARIO = Scenario(
        name="drop-test",
        device="testbed",
        description="a part dropped onto a plate comes to rest in a predicted stable pose",
        params=(Param("drop_height_m", float, 0.05, unit="m", help="...", minimum=0.0),),
        run=run,
    )

    def run(ctx: RunContext) -> ScenarioResult: ...

``feedsim run NAME --set key=value`` parses each value with its parameter's
type and bounds; bad values are reported as one-line :class:`InputError`.

Compile once, run many times (optional).  A scenario whose expensive preparation
(loading a part, its stable poses, composing and compiling the MuJoCo model) depends
on only some of its parameters declares it::

    SCENARIO = Scenario(..., run=run, setup=setup, setup_params=("part", "timestep_s"))

    def setup(params: Params) -> Prepared: ...   # sees only the setup_params
    def run(ctx: RunContext) -> ScenarioResult:
        prepared = ctx.prepared                   # setup(params) for this run's values
        sim = ctx.simulate(prepared.scene, qpos0=...)  # a fresh copy of the model each run

``feedsim run`` calls ``setup`` for every run; a sweep worker keeps its result and
reuses it for every later run with the same ``setup_params`` values (see
:class:`feedsim.runner.SetupCache`).  So ``setup`` must be deterministic, must not use
``ctx.rng``, and ``run`` must treat what it returns as read-only: then a reused setup
gives exactly the result (and recording) of a fresh ``feedsim run``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from feedsim.errors import InputError

_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}


@dataclass(frozen=True)
class Param:
    """A typed scenario parameter.

    Attributes:
        name: key used with ``--set name=value``.
        type: one of float, int, str, bool.
        default: value when not set.
        unit: SI unit of the value (``m``, ``s``, ``rad``...), None if dimensionless.
        help: one-line description.
        minimum, maximum: optional inclusive bounds for numbers.
        choices: optional allowed values.
        check: optional extra validation ``value -> value`` raising InputError.
    """

    name: str
    type: type
    default: Any
    unit: str | None = None
    help: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple | None = None
    check: Callable[[Any], Any] | None = None

    def parse(self, text: str, *, scenario: str) -> Any:
        """Convert ``text`` to this parameter's type and validate it."""
        where = f"scenario {scenario}: parameter {self.name}"
        if self.type is bool:
            low = text.strip().lower()
            if low not in _TRUE | _FALSE:
                raise InputError(f"{where}: expected true or false, got {text!r}")
            return self.validate(low in _TRUE, scenario=scenario)
        try:
            value = self.type(text)
        except ValueError:
            raise InputError(f"{where}: expected {self.type.__name__}, got {text!r}") from None
        return self.validate(value, scenario=scenario)

    def validate(self, value: Any, *, scenario: str) -> Any:
        """Check bounds, choices and ``check`` on an already typed value."""
        where = f"scenario {scenario}: parameter {self.name}"
        if self.type in (int, float):
            if isinstance(value, float) and not math.isfinite(value):
                raise InputError(f"{where}: must be finite, got {value!r}")
            if self.minimum is not None and value < self.minimum:
                raise InputError(f"{where}: must be >= {self.minimum:g}, got {value!r}")
            if self.maximum is not None and value > self.maximum:
                raise InputError(f"{where}: must be <= {self.maximum:g}, got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise InputError(f"{where}: must be one of {', '.join(map(str, self.choices))}, got {value!r}")
        if self.check is not None:
            try:
                value = self.check(value)
            except InputError as exc:
                raise InputError(f"{where}: {exc}") from None
        return value

    def describe(self) -> dict:
        """JSON-ready description (``feedsim list --json`` / ``feedsim run NAME --help``)."""
        return {
            "name": self.name,
            "type": self.type.__name__,
            "default": self.default,
            "unit": self.unit,
            "help": self.help,
            "minimum": self.minimum,
            "maximum": self.maximum,
            "choices": list(self.choices) if self.choices else None,
        }


@dataclass(frozen=True)
class Check:
    """A prediction compared with a simulation (the ``checks`` list of the summary).

    Attributes:
        name: what is compared (``rest_pose_is_predicted_stable``...).
        predicted: the planner's/predictor's value (number, list or string).
        simulated: what the MuJoCo rollout gave.
        tolerance: the allowed difference (number) or a description of the criterion.
        passed: whether ``simulated`` meets ``predicted`` within ``tolerance``.
    """

    name: str
    predicted: Any
    simulated: Any
    tolerance: Any
    passed: bool

    @classmethod
    def close(cls, name: str, predicted: float, simulated: float, tolerance: float) -> Check:
        """A numeric check: passed when |simulated - predicted| <= tolerance."""
        ok = bool(np.isfinite(simulated) and abs(float(simulated) - float(predicted)) <= tolerance)
        return cls(name, float(predicted), float(simulated), float(tolerance), ok)

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "predicted": self.predicted,
            "simulated": self.simulated,
            "tolerance": self.tolerance,
            "passed": bool(self.passed),
        }


@dataclass
class ScenarioResult:
    """What a scenario's run returns.

    Attributes:
        metrics: named scalars (SI units; the name carries the unit).
        checks: prediction-vs-simulation comparisons.
        notes: plain-language remarks, e.g. where prediction and simulation disagree and why.
    """

    metrics: dict[str, Any] = field(default_factory=dict)
    checks: list[Check] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


class Params(Mapping):
    """Read-only parameter values, by key (``p["part"]``) or attribute (``p.part``)."""

    def __init__(self, values: dict[str, Any]) -> None:
        self._values = dict(values)

    def __getitem__(self, key: str) -> Any:
        return self._values[key]

    def __getattr__(self, key: str) -> Any:
        try:
            return self._values[key]
        except KeyError:
            raise AttributeError(key) from None

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def as_dict(self) -> dict[str, Any]:
        return dict(self._values)


@dataclass(frozen=True)
class Scenario:
    """A registered scenario (see the module docstring).

    Attributes:
        setup: optional ``setup(params) -> prepared``: the part of a run that depends only on
            ``setup_params`` (built once per sweep worker, read-only for ``run``).
        setup_params: the parameter names ``setup`` depends on; it receives only these.
        body_speeds: record ``<body>_speed_m_s`` of every moving body at every frame
            (:class:`feedsim.sim.frame_metrics.BodySpeeds`); False where the scenario logs its
            own speeds.
    """

    name: str
    device: str
    description: str
    params: tuple[Param, ...]
    run: Callable[[Any], ScenarioResult]
    source: Path | None = None
    setup: Callable[[Params], Any] | None = None
    setup_params: tuple[str, ...] = ()
    body_speeds: bool = True

    def __post_init__(self) -> None:
        names = {p.name for p in self.params}
        unknown = [k for k in self.setup_params if k not in names]
        if unknown:
            raise ValueError(f"scenario {self.name}: setup_params {unknown} are not parameters")
        if self.setup_params and self.setup is None:
            raise ValueError(f"scenario {self.name}: setup_params given without a setup function")

    def setup_key(self, params: Params) -> tuple:
        """What identifies :attr:`setup`'s result: the scenario and the values of ``setup_params``."""
        return (self.name, tuple((k, params[k]) for k in self.setup_params))

    def prepare(self, params: Params) -> Any:
        """Run :attr:`setup` on the ``setup_params`` values only (None when there is no setup)."""
        if self.setup is None:
            return None
        return self.setup(Params({k: params[k] for k in self.setup_params}))

    def device_info(self):
        """The :class:`feedsim.devices.Device` this scenario's ``device`` names (InputError if unknown)."""
        from feedsim.devices import get_device

        return get_device(self.device)

    def param(self, key: str) -> Param:
        """The parameter named ``key``; InputError listing the valid keys otherwise."""
        for p in self.params:
            if p.name == key:
                return p
        valid = ", ".join(p.name for p in self.params) or "none"
        raise InputError(f"scenario {self.name}: unknown parameter {key!r} (parameters: {valid})")

    def resolve(self, overrides: Mapping[str, str]) -> Params:
        """Defaults updated with parsed ``--set`` strings."""
        values = {p.name: p.default for p in self.params}
        for key, text in overrides.items():
            values[key] = self.param(key).parse(text, scenario=self.name)
        return Params(values)
