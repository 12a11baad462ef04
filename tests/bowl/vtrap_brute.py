"""Brute-force reference for V-trap safety: shapely convex hulls on a dense placement grid.

Independent of ``feedsim.bowl.traps`` (no star-hull, no Lemma 4): a placement is safe when C_i is
not strictly inside the trap cone or the convex hull of the floor features minus the open cone
contains C_i.
"""

from __future__ import annotations

import numpy as np
import shapely
import shapely.geometry as sg


def cone(alpha: float, beta: float, x0: float, reach: float) -> sg.Polygon:
    a = np.array([x0, 0.0])
    dl = np.array([-np.cos(alpha), np.sin(alpha)])
    dr = np.array([-np.cos(beta), np.sin(beta)])
    return sg.Polygon([a, a + reach * dl, a + reach * dr])


def placement_safe(features: shapely.Geometry, c: np.ndarray, alpha: float, beta: float, x0: float) -> bool:
    psi = np.arctan2(c[1], x0 - c[0])
    if not (alpha < psi < beta):
        return True
    g = cone(alpha, beta, x0, 10.0)
    rest = features.difference(g)
    if rest.is_empty:
        return False
    hull = rest.convex_hull
    pt = sg.Point(c)
    return bool(hull.buffer(1e-12).contains(pt))


def trap_passes(features: shapely.Geometry, c: np.ndarray, alpha: float, beta: float, n: int = 2000) -> bool:
    """Dense sweep of x0 across every placement where C_i can be over the trap."""
    x_alpha = c[0] + c[1] / np.tan(alpha)
    x_beta = c[0] + c[1] / np.tan(beta)
    for x0 in np.linspace(x_beta, x_alpha, n)[1:-1]:
        if not placement_safe(features, c, alpha, beta, float(x0)):
            return False
    return True
