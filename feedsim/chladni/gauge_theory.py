"""The completely inelastic ball on a vibrating surface: where it lands (pure; no MuJoCo).

The surface moves as z_s = a cos psi, psi = omega t + const; Gamma = a omega^2 / g.  A ball that does
not rebound rides the surface until the surface's deceleration reaches g, cos psi = 1/Gamma while the
surface rises (psi in (-pi, 0)), flies ballistically and lands where its height meets the surface
again; there it sticks until the next take-off.  In units of a and with phi = psi - psi_off:

    z_ball(phi) = cos psi_off - sin psi_off * phi - phi^2 / (2 Gamma).

This periodic "locking" orbit is what the MuJoCo gauge ball follows for 1 < Gamma < ~2.3
(:mod:`feedsim.chladni.gauge_survey`): the landing height cos psi_land is below the rest position
there, which is why the landing rebound drives it away from the node.  Used to check the gauge's
landing phases (tests/chladni/test_gauge_angles.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


@dataclass(frozen=True)
class LockingOrbit:
    """Take-off and landing of the inelastic ball at one Gamma (phases in rad, heights over a)."""

    gamma: float
    takeoff_phase: float
    landing_phase: float
    flight_cycles: float

    @property
    def landing_height(self) -> float:
        """Surface height at landing over the amplitude, cos psi_land (< 0: below rest)."""
        return math.cos(self.landing_phase)


def locking_orbit(gamma: float, *, samples: int = 4000) -> LockingOrbit:
    """The inelastic ball's flight at peak acceleration ratio ``gamma`` (> 1).

    The landing is the first crossing of the ball's parabola with the surface within four cycles
    after take-off (bracketed on ``samples`` phases, refined by Brent's method).
    """
    if not (math.isfinite(gamma) and gamma > 1.0):
        raise ValueError(f"gamma must be > 1 for the ball to leave the surface, got {gamma!r}")
    psi0 = -math.acos(1.0 / gamma)

    def gap(phi: float) -> float:
        return math.cos(psi0) - math.sin(psi0) * phi - phi * phi / (2.0 * gamma) - math.cos(psi0 + phi)

    # the gap vanishes to third order at take-off; the first sample is past that rounding-level region
    phis = np.linspace(1e-3, 8 * math.pi, samples)
    vals = np.array([gap(p) for p in phis])
    above = np.flatnonzero(vals > 0.0)
    below = np.flatnonzero(vals < 0.0)
    below = below[below > above[0]] if len(above) else below[:0]
    if not len(below):
        raise ValueError(f"no landing found within four cycles at gamma = {gamma}")
    k = int(below[0])
    phi = brentq(gap, phis[k - 1], phis[k], xtol=1e-12)
    return LockingOrbit(float(gamma), psi0, psi0 + phi, phi / (2 * math.pi))
