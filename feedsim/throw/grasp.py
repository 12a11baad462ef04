"""Dynamic grasp of the part on the arm (§3.1.1): contact wrench cone, constraints (1)-(4).

All wrenches are per unit mass and written in the edge frame ``F^i`` (``u`` along the arm,
``v`` normal to it, torque about the centre of mass, CCW positive): force components in
m/s^2 (N/kg), torque in m^2/s^2.  ``R`` is the throwing radius (m), ``h`` the arm offset (m),
``theta``, ``theta_dot``, ``theta_ddot`` the arm's angle (rad), rate (rad/s) and acceleration
(rad/s^2), ``g`` < 0 the gravity along the world y axis (m/s^2), ``mu`` the Coulomb coefficient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.throw.part import ThrowPart

_FACETS = ((0, 1), (1, 2), (2, 3), (3, 0))


def wrench_cone(part: ThrowPart, i: int, mu: float) -> np.ndarray:
    """``(4, 3)`` generators ``w_1..w_4`` of the contact wrench cone ``W^i`` (per unit normal force)."""
    ul, ur, v = float(part.u_l[i]), float(part.u_r[i]), -float(part.d[i])
    return np.array(
        [
            [-mu, 1.0, ul + mu * v],
            [mu, 1.0, ul - mu * v],
            [mu, 1.0, ur - mu * v],
            [-mu, 1.0, ur + mu * v],
        ]
    )


def required_wrench(
    part: ThrowPart, i: int, R: float, *, h: float, g: float, theta: float, theta_dot: float, theta_ddot: float
) -> np.ndarray:
    """``(3,)`` wrench ``(f_u, f_v, tau)`` the arm must apply per unit mass to keep the grasp."""
    hd = h + float(part.d[i])
    rho2 = part.rho_m**2
    return (
        theta_ddot * np.array([-hd, R, rho2])
        + theta_dot**2 * np.array([-R, -hd, 0.0])
        + np.array([-g * math.sin(theta), -g * math.cos(theta), 0.0])
    )


def impulse(part: ThrowPart, i: int, R: float, *, h: float, theta_dot: float) -> np.ndarray:
    """``(3,)`` impulse ``p`` per unit mass of an impulsive throw to ``theta_dot`` (m/s, m^2/s)."""
    hd = h + float(part.d[i])
    return theta_dot * np.array([-hd, R, part.rho_m**2])


def cone_margin(w: np.ndarray, cone: np.ndarray) -> np.ndarray:
    """``(4,)`` values ``-w . (w_j x w_k)`` for the facets (1,2), (2,3), (3,4), (4,1).

    ``w`` is inside the cone when all four are ``>= 0`` (the paper's ``w^T (w_j x w_k) <= 0``).
    """
    return np.array([-float(w @ np.cross(cone[j], cone[k])) for j, k in _FACETS])


def in_cone(w: np.ndarray, cone: np.ndarray, *, tol: float = 0.0) -> bool:
    """Whether wrench ``w`` lies in the cone spanned by ``cone`` (facet test, tolerance ``tol``)."""
    return bool(np.all(cone_margin(w, cone) >= -tol))


def is_dynamic_grasp(
    part: ThrowPart,
    i: int,
    R: float,
    *,
    h: float,
    g: float,
    mu: float,
    theta: float,
    theta_dot: float,
    theta_ddot: float,
) -> bool:
    """Necessary condition for a dynamic grasp at arm state ``(theta, theta_dot, theta_ddot)``."""
    w = required_wrench(part, i, R, h=h, g=g, theta=theta, theta_dot=theta_dot, theta_ddot=theta_ddot)
    return in_cone(w, wrench_cone(part, i, mu))


def is_impulsive_grasp(part: ThrowPart, i: int, R: float, *, h: float, mu: float, theta_dot: float) -> bool:
    """Whether an impulsive throw to ``theta_dot`` > 0 from (i, R) is in a dynamic grasp."""
    return in_cone(impulse(part, i, R, h=h, theta_dot=theta_dot), wrench_cone(part, i, mu))


def grasp_bounds(part: ThrowPart, i: int, *, h: float, mu: float) -> np.ndarray:
    """``(4,)`` lower bounds on R (m) from constraints (1)-(4) for edge i."""
    ul, ur, v = float(part.u_l[i]), float(part.u_r[i]), -float(part.d[i])
    hd = h + float(part.d[i])
    rho2 = part.rho_m**2
    return np.array([(rho2 - v * hd) / ul, -hd / mu, (rho2 - v * hd) / ur, hd / mu])


def r_grasp(part: ThrowPart, i: int, *, h: float, mu: float) -> float:
    """R_grasp^i (m): the smallest R with impulsive throws in a dynamic grasp (Prop. 3.3)."""
    return float(np.max(grasp_bounds(part, i, h=h, mu=mu)))


@dataclass(frozen=True)
class FrictionNeed:
    """The paper's §5 summary: every stable edge is grasped for ``R >= r_all_m`` and ``mu >= mu_min``.

    Attributes:
        r_all_m: max over stable edges of the geometric bounds (1), (3), m.
        mu_min: smallest friction coefficient for which (2), (4) hold at ``r_all_m`` on every edge.
        mu_edge: per stable edge, ``|h + d^i| / R_geom^i`` (friction that makes (2), (4) not binding).
    """

    r_all_m: float
    mu_min: float
    mu_edge: dict[int, float]


def friction_need(part: ThrowPart, *, h: float) -> FrictionNeed:
    """The friction coefficient the impulsive throw needs (§5's "R >= 9.32 cm and mu >= 0.185")."""
    geom = {}
    for i in part.stable_edges:
        b = grasp_bounds(part, i, h=h, mu=1.0)
        geom[i] = float(max(b[0], b[2]))
    r_all = max(geom.values())
    mu_edge = {i: abs(h + float(part.d[i])) / geom[i] for i in geom}
    mu_min = max(abs(h + float(part.d[i])) / r_all for i in geom)
    return FrictionNeed(r_all, mu_min, mu_edge)
