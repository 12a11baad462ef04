"""Exact squeeze-field analysis of planar parts (source paper sections 5.1-5.4, Appendix B).

Pure analysis, no MuJoCo.  Conventions (``docs/cli.md``): squeeze line x = 0,
unit field (-sign x, 0); theta is the CCW rotation of the part from its own frame, rad;
plan angles are squeeze-line directions, rad CCW from the x axis.  Modules, one job each:

- :mod:`~feedsim.chladni.geometry` - centred edge arrays of a part.
- :mod:`~feedsim.chladni.bisector` - exact bisector, moment, slope and potential.
- :mod:`~feedsim.chladni.events` - angles where the bisector passes a vertex.
- :mod:`~feedsim.chladni.equilibria` - stable/unstable orientations, relaxed-2PHASE offsets.
- :mod:`~feedsim.chladni.squeeze` - squeeze functions (Lemma 7) and their composition.
- :mod:`~feedsim.chladni.planner` - Goldberg's orienting planner with margins and verification.
- :mod:`~feedsim.chladni.gripper` - frictionless parallel-jaw gripper (diameter function).
- :mod:`~feedsim.chladni.models` - one entry point per question for both models.
- :mod:`~feedsim.chladni.plots` - figures (matplotlib, Agg).
"""

from feedsim.chladni.bisector import BisectorState, bisector_state, moment, turn
from feedsim.chladni.equilibria import Equilibria, dense_scan, find_equilibria
from feedsim.chladni.events import event_angles
from feedsim.chladni.geometry import PartEdges, part_edges
from feedsim.chladni.gripper import diameter, gripper_equilibria
from feedsim.chladni.planner import Plan, plan_orienting, verify_plan
from feedsim.chladni.squeeze import SqueezeFunction, compose, from_equilibria

__all__ = [
    "BisectorState",
    "Equilibria",
    "PartEdges",
    "Plan",
    "SqueezeFunction",
    "bisector_state",
    "compose",
    "dense_scan",
    "diameter",
    "event_angles",
    "find_equilibria",
    "from_equilibria",
    "gripper_equilibria",
    "moment",
    "part_edges",
    "plan_orienting",
    "turn",
    "verify_plan",
]
