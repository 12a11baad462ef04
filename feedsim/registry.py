"""Discover the scenarios in ``scenarios/``: one script each, defining ``SCENARIO``.

The CLI (``feedsim list``/``run``) and the tests both iterate this registry.
"""

from __future__ import annotations

import importlib.util
import sys
from functools import lru_cache
from pathlib import Path

from feedsim.errors import InputError
from feedsim.paths import SCENARIOS_DIR
from feedsim.scenario import Scenario


def _load_script(path: Path) -> Scenario:
    module_name = f"feedsim_scenarios.{path.stem}"
    spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:
        raise RuntimeError(f"cannot import scenario script {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    scenario = getattr(module, "SCENARIO", None)
    if not isinstance(scenario, Scenario):
        raise RuntimeError(f"scenario script {path} defines no SCENARIO = Scenario(...)")
    return Scenario(**{**scenario.__dict__, "source": path})


@lru_cache(maxsize=4)
def _scan(folder: Path) -> dict[str, Scenario]:
    found: dict[str, Scenario] = {}
    for path in sorted(folder.glob("*.py")):
        if path.name.startswith("_"):
            continue
        sc = _load_script(path)
        if sc.name in found:
            raise RuntimeError(f"scenario name {sc.name!r} defined twice ({found[sc.name].source}, {path})")
        found[sc.name] = sc
    return found


def all_scenarios(folder: Path | None = None) -> dict[str, Scenario]:
    """Every scenario, by name, sorted by name."""
    return dict(sorted(_scan(folder or SCENARIOS_DIR).items()))


def get_scenario(name: str, folder: Path | None = None) -> Scenario:
    """The scenario called ``name``; InputError naming the known ones otherwise."""
    scenarios = all_scenarios(folder)
    if name not in scenarios:
        raise InputError(f"unknown scenario {name!r} (known: {', '.join(scenarios) or 'none'})")
    return scenarios[name]
