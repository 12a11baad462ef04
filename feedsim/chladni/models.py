"""Squeeze models: the unit squeeze field and the frictionless parallel-jaw gripper.

One entry point per question, for the CLI and the plots: :func:`equilibria`,
:func:`squeeze_function` and :func:`plan`, each taking ``model="field"`` or ``"gripper"``.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.chladni.bisector import turn
from feedsim.chladni.equilibria import Equilibria, find_equilibria
from feedsim.chladni.geometry import part_edges
from feedsim.chladni.gripper import gripper_equilibria, gripper_turn
from feedsim.chladni.planner import Plan, plan_orienting
from feedsim.chladni.squeeze import SqueezeFunction, from_equilibria
from feedsim.planar import PlanarPart

MODELS = ("field", "gripper")


def period(part: PlanarPart) -> float:
    """Period (rad) of the squeeze function: 2 pi / lcm(k, 2), k the part's symmetry order."""
    return 2.0 * math.pi / math.lcm(part.symmetry_order, 2)


def equilibria(part: PlanarPart, model: str = "field") -> Equilibria:
    """Stable and unstable orientations (rad, ``[0, 2 pi)``) of ``part`` under ``model``."""
    if model == "field":
        return find_equilibria(part)
    if model == "gripper":
        return gripper_equilibria(part)
    raise ValueError(f"unknown model {model!r} (models: {', '.join(MODELS)})")


def turn_function(part: PlanarPart, thetas: np.ndarray, model: str = "field") -> np.ndarray:
    """Turn function (Definition 5) in {-1, 0, 1} at ``thetas`` (rad)."""
    thetas = np.atleast_1d(np.asarray(thetas, dtype=float))
    if model == "gripper":
        return gripper_turn(part, thetas)
    return turn(part_edges(part), thetas)


def squeeze_function(part: PlanarPart, model: str = "field", eq: Equilibria | None = None) -> SqueezeFunction:
    """The squeeze function (Lemma 7) of ``part`` for the squeeze line x = 0."""
    eq = equilibria(part, model) if eq is None else eq
    return from_equilibria(
        eq.stable, eq.unstable, period(part), turn_between=lambda t: turn_function(part, t, model)
    )


def plan(part: PlanarPart, model: str = "field", *, samples: int = 20000) -> Plan:
    """Shortest verified orienting plan of ``part`` (see :mod:`feedsim.chladni.planner`)."""
    return plan_orienting(squeeze_function(part, model), samples=samples)
