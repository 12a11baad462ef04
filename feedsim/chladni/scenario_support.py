"""What several chladni scenarios share and that needs no MuJoCo: a seeded start pose, an
orientation error and a parameter.

The MuJoCo side they share (running fields against the first-order prediction) is
:func:`feedsim.chladni.plant.run_vs_first_order`; the plant's own parameters are
:data:`feedsim.chladni.plant.FIELD_SPEED_PARAM` and :data:`~feedsim.chladni.plant.MAX_FIELD_TIME_PARAM`.
"""

from __future__ import annotations

import math

import numpy as np

from feedsim.scenario import Param


def random_pose(rng: np.random.Generator, half_x: float, half_y: float) -> np.ndarray:
    """A uniformly random planar pose (x, y in m, theta in rad) in ``[-half_x, half_x] x [-half_y, half_y]``.

    Draws x, then y, then theta in ``[0, 2 pi)`` from ``rng`` (three draws: the order fixes a seed's pose).
    """
    return np.array([rng.uniform(-half_x, half_x), rng.uniform(-half_y, half_y), rng.uniform(0.0, 2 * math.pi)])


def orientation_error(a: float, b: np.ndarray, period: float) -> np.ndarray:
    """``(m,)`` distance (rad) of orientation ``a`` from each of the orientations ``b`` ``(m,)``, modulo
    ``period`` (the part's symmetry, rad): in ``[0, period / 2]``."""
    d = np.mod(a - np.asarray(b), period)
    return np.minimum(d, period - d)


def grammar_samples_param(default: int) -> Param:
    """The ``samples`` parameter of a scenario that plans with :class:`feedsim.chladni.grammar.GrammarPlanner`
    (its ``samples`` argument: start positions per first-field equilibrium), 5 to 401."""
    return Param(
        "samples",
        int,
        default,
        help="start positions per first-field equilibrium (operators' equilibria)",
        minimum=5,
        maximum=401,
    )
