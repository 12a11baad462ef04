"""Throw design (§6, beyond the seed): choose (theta_dot, h) so every initial state ends on edge i.

§6: "by changing theta_r and h, we can modify the cyclic pattern".  A *sensorless* guarantee
"the part rests on edge i after n throws" needs a limit set that lies on edge i alone: jogs
on i that move outward and a flip that returns to i (a flip with a net rotation of 2 pi), so
that from throw n on, every throw of every initial state ends on edge i.  The search scans a
grid of (theta_dot, h) within the stated actuator bounds, iterates the throw map from a grid of
initial states for each setting, and keeps the settings whose every trajectory ends on edge i
and stays there; the winner needs the fewest throws n.  Where none exists in the bounds the
result says so with the closest setting found (largest share of the tail on edge i).

Why the search usually finds none: a flip always lands on another edge unless the part turns a
full 2 pi (a flight rotation theta_dot t_f near 2 pi, far beyond R_flip), so a limit set with a
flip visits two or more edges; a limit set without flips is a run of jogs, which move R outward
without end for h < 0 (Prop. 4.3), and for h > 0 the jog displacement R1 - R changes sign only from
negative (small R) to positive (larger R): an unstable fixed point.  The search is still run,
because a part or a setting outside these arguments (a flip landing after 2 pi) would be found.

Units: theta_dot rad/s, h m, g m/s^2, throws counted from the first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from feedsim.throw.part import ThrowPart
from feedsim.throw.throwmap import ThrowSettings, edge_ranges, initial_grid, iterate

DEFAULT_THETA_DOT_RANGE = (math.radians(20.0), math.radians(160.0))  # rad/s: a light direct-drive arm
DEFAULT_H_RANGE_M = (-0.005, 0.02)  # m: surface offsets a spacer under the foam can give


@dataclass(frozen=True)
class Design:
    """The search's answer.

    Attributes:
        part, edge: what was asked.
        theta_dot, h: the chosen setting (None where none works), rad/s and m.
        throws: throws after which every initial state of the grid rests on ``edge`` (and stays).
        converged_fraction: fraction of the verification grid that does so.
        reason: why no setting works (None on success).
        closest: the best failing setting ``{"theta_dot", "h", "edge_share"}`` (share of the last
            throws that end on ``edge``), for the record.
        tried: number of settings evaluated.
        g, mu: the gravity and friction used.
    """

    part: str
    edge: int
    theta_dot: float | None
    h: float | None
    throws: int | None
    converged_fraction: float
    reason: str | None
    closest: dict[str, float] | None
    tried: int
    g: float
    mu: float

    def as_payload(self) -> dict[str, Any]:
        """The CLI contract's fields plus the extras."""
        out: dict[str, Any] = {
            "part": self.part,
            "edge": self.edge,
            "theta_dot": self.theta_dot,
            "h": self.h,
            "throws": self.throws,
            "converged_fraction": self.converged_fraction,
            "settings_tried": self.tried,
            "g": self.g,
            "mu": self.mu,
        }
        if self.reason is not None:
            out["reason"] = self.reason
            out["closest"] = self.closest
        return out


def _evaluate(part: ThrowPart, edge: int, s: ThrowSettings, n_r: int, n_throws: int, tail: int):
    try:
        ranges = edge_ranges(part, s, n=60)
        r_hi = max(er.r_max for er in ranges.values() if math.isfinite(er.r_max))
    except ValueError:
        return None
    e0, r0 = initial_grid(part, s, n_r, r_hi=r_hi)
    tr = iterate(part, e0, r0, s, n_throws)
    on = tr.edges == edge
    share = float(np.mean(on[-tail:]))
    # in the limit set: on the edge for the whole tail *and* recurring (>= 2 flips there); a state still
    # jogging slowly from a small initial R is on one edge too, but has not reached a limit set
    recurring = tr.flip[-tail:].sum(axis=0) >= 2
    stays = np.all(on[-tail:], axis=0) & recurring & ~tr.escaped
    ok = bool(stays.all())
    throws = None
    if ok:
        off = ~on
        last_off = np.array([np.flatnonzero(off[:, k]).max() + 1 if off[:, k].any() else 0 for k in range(len(r0))])
        throws = int(last_off.max())
    return ok, share, throws, float(np.mean(stays))


def design_throw(
    part: ThrowPart,
    edge: int,
    *,
    theta_dot_range: tuple[float, float] = DEFAULT_THETA_DOT_RANGE,
    h_range: tuple[float, float] = DEFAULT_H_RANGE_M,
    g: float = -2.2,
    mu: float = 1.0,
    n_theta_dot: int = 6,
    n_h: int = 5,
    n_r: int = 3,
    n_throws: int = 250,
    tail: int = 100,
) -> Design:
    """Search the (theta_dot, h) grid for a limit set on ``edge`` alone (see the module docstring)."""
    part.check_edge(edge)
    best: tuple[float, float, float] | None = None
    wins = []
    tried = 0
    for td in np.linspace(*theta_dot_range, n_theta_dot):
        for h in np.linspace(*h_range, n_h):
            if h + part.d_min <= 0:
                continue
            s = ThrowSettings(h=float(h), theta_dot=float(td), g=g, mu=mu)
            res = _evaluate(part, edge, s, n_r, n_throws, tail)
            tried += 1
            if res is None:
                continue
            ok, share, throws, _ = res
            if ok:
                wins.append((throws, float(td), float(h)))
            if best is None or share > best[0]:
                best = (share, float(td), float(h))
    if wins:
        throws, td, h = min(wins)
        s = ThrowSettings(h=h, theta_dot=td, g=g, mu=mu)
        ver = _evaluate(part, edge, s, 3 * n_r, 2 * n_throws, tail)
        conv = ver[3] if ver is not None else 0.0
        n = ver[2] if ver is not None and ver[2] is not None else throws
        return Design(part.name, edge, td, h, n, conv, None, None, tried, g, mu)
    closest = None if best is None else {"theta_dot": best[1], "h": best[2], "edge_share": best[0]}
    reason = (
        f"no (theta_dot, h) in theta_dot {theta_dot_range[0]:.4g}..{theta_dot_range[1]:.4g} rad/s, "
        f"h {h_range[0]:.4g}..{h_range[1]:.4g} m gives a limit set on edge {edge} alone "
        f"({tried} settings tried); every limit set found also visits other edges"
    )
    return Design(part.name, edge, None, None, None, 0.0, reason, closest, tried, g, mu)
