"""What a sweep runs: seeds ``A:B`` times the Cartesian product of ``--grid`` values.

Every run is one :class:`RunSpec` (seed plus the ``--set`` strings of its grid point).
All of them are resolved against the scenario's parameters before any simulation, so a
bad key or value is one :class:`~feedsim.errors.InputError` (exit 2) up front.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from feedsim.errors import InputError
from feedsim.scenario import Scenario

_SEEDS = re.compile(r"^\s*(\d+)\s*:\s*(\d+)\s*$")


def parse_seeds(text: str) -> range:
    """``A:B`` (half-open, 0 <= A < B) as a range of seeds."""
    m = _SEEDS.match(text or "")
    if m is None:
        raise InputError(f"--seeds {text!r}: expected A:B with whole numbers 0 <= A < B (half-open, e.g. 0:20)")
    a, b = int(m.group(1)), int(m.group(2))
    if b <= a:
        raise InputError(f"--seeds {text!r}: B must be greater than A (A:B is half-open; 0:20 runs seeds 0..19)")
    return range(a, b)


def parse_sets(items: Sequence[str], *, flag: str = "--set") -> dict[str, str]:
    """``KEY=VALUE`` strings as a dict (later ones win)."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"{flag} {item!r}: expected KEY=VALUE")
        out[key.strip()] = value
    return out


def parse_grid(items: Sequence[str]) -> dict[str, list[str]]:
    """``KEY=V1,V2,...`` strings as KEY -> values (each key once, no empty values)."""
    out: dict[str, list[str]] = {}
    for item in items:
        key, sep, values = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--grid {item!r}: expected KEY=V1,V2,...")
        if key in out:
            raise InputError(f"--grid {key}: given twice (list all its values in one --grid)")
        vals = [v.strip() for v in values.split(",")]
        if not vals or any(v == "" for v in vals):
            raise InputError(f"--grid {item!r}: empty value (expected KEY=V1,V2,...)")
        if len(set(vals)) != len(vals):
            raise InputError(f"--grid {item!r}: a value is listed twice")
        out[key] = vals
    return out


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep.

    Attributes:
        seed: the run's seed.
        overrides: the ``--set`` strings (fixed sets and this grid point), as ``feedsim run`` gets them.
        params: the resolved parameter values (every parameter, defaults included).
    """

    seed: int
    overrides: dict[str, str] = field(hash=False)
    params: dict[str, Any] = field(hash=False)

    @property
    def key(self) -> tuple:
        """Identity of the run in a results table: the seed and every parameter value."""
        return run_key(self.seed, self.params)


def run_key(seed: int, params: Mapping[str, Any]) -> tuple:
    """``(seed, ((name, value), ...))`` with the parameters sorted by name."""
    return (int(seed), tuple(sorted(params.items())))


@dataclass(frozen=True)
class SweepPlan:
    """Every run of a sweep, grid point by grid point, seeds ascending within each."""

    scenario: Scenario
    runs: tuple[RunSpec, ...]
    grid: dict[str, list[str]]
    sets: dict[str, str]


def make_plan(scenario: Scenario, seeds: range, sets: Mapping[str, str], grid: Mapping[str, list[str]]) -> SweepPlan:
    """Resolve every (grid point, seed) against ``scenario``'s parameters.

    Raises:
        InputError: a key that is not a parameter, a key both in ``--set`` and ``--grid``,
            or a value its parameter rejects (type, bounds, choices, its own check).
    """
    for key in list(sets) + list(grid):
        scenario.param(key)  # unknown key -> InputError listing the parameters
    both = sorted(set(sets) & set(grid))
    if both:
        raise InputError(f"--set and --grid both give {', '.join(both)}")
    for key, values in grid.items():  # each value checked once, named by its flag
        for v in values:
            try:
                scenario.param(key).parse(v, scenario=scenario.name)
            except InputError as exc:
                raise InputError(f"--grid {key}={v}: {exc}") from None
    for key, v in sets.items():
        try:
            scenario.param(key).parse(v, scenario=scenario.name)
        except InputError as exc:
            raise InputError(f"--set {key}={v}: {exc}") from None
    keys = list(grid)
    runs: list[RunSpec] = []
    for point in itertools.product(*(grid[k] for k in keys)):
        overrides = {**sets, **dict(zip(keys, point, strict=True))}
        params = scenario.resolve(overrides).as_dict()
        for seed in seeds:
            runs.append(RunSpec(seed=int(seed), overrides=overrides, params=params))
    return SweepPlan(scenario=scenario, runs=tuple(runs), grid={k: list(v) for k, v in grid.items()}, sets=dict(sets))
