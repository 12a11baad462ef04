"""The throw map f(i, R) -> (i1, R1), its iteration, limit sets and basins (§3.3, §4, §5).

Vectorised over initial states.  Units: m, s, rad; ``theta_dot`` in rad/s (the paper's 80 deg/s
is ``math.radians(80)``).  A throw from ``(i, R)`` is defined when edge i is stable and
``R >= R_grasp^i``; states that leave the domain (land below ``R_grasp`` of their new edge or
fail to settle) are marked *escaped* and stop.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from feedsim.errors import InputError
from feedsim.throw.flight import throw
from feedsim.throw.grasp import r_grasp
from feedsim.throw.part import ThrowPart

PAPER_H_M = -0.0025  # §5: offset of the arm surface, m
PAPER_THETA_DOT = math.radians(80.0)  # §5: release rate, rad/s
PAPER_G = -2.2  # §5: gravity along the tilted table, m/s^2
DEFAULT_MU = 1.0  # arm-part friction (high-friction foam); the paper gives only the minimum needed
ARM_REACH_M = 0.80  # m: largest centre-of-mass radius on the 0.9 m arm of models/1jag (a cm part stays on it)
GRID_MARGIN_M = 0.005  # initial grids start 5 mm inside the domain: near R_clear the part stubs its toe


@dataclass(frozen=True)
class ThrowSettings:
    """Arm settings: offset ``h`` (m), release rate ``theta_dot`` (rad/s), gravity ``g`` (m/s^2, < 0), ``mu``."""

    h: float = PAPER_H_M
    theta_dot: float = PAPER_THETA_DOT
    g: float = PAPER_G
    mu: float = DEFAULT_MU

    def check(self) -> ThrowSettings:
        """Validate (``InputError`` with the offending field)."""
        for name in ("h", "theta_dot", "g", "mu"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{name.replace('_', '-')} must be a finite number, got {v!r}")
        if self.theta_dot <= 0:
            raise InputError(f"theta-dot must be > 0 rad/s, got {self.theta_dot!r}")
        if self.g >= 0:
            raise InputError(f"g must be < 0 m/s^2 (gravity along -y), got {self.g!r}")
        if self.mu <= 0:
            raise InputError(f"mu must be > 0, got {self.mu!r}")
        return self


def r_grasp_all(part: ThrowPart, s: ThrowSettings) -> np.ndarray:
    """``(m,)`` R_grasp per edge (m), ``inf`` on unstable edges."""
    return np.array([r_grasp(part, i, h=s.h, mu=s.mu) if part.stable[i] else np.inf for i in range(part.n_edges)])


def r_clear_all(part: ThrowPart) -> np.ndarray:
    """``(m,)`` smallest R (m) with the whole part right of the pivot when resting on each edge.

    §3.1.1 assumes it (no "stubbing its toe" at release).
    """
    return np.array([float(np.max(-part.edge_frame(i)[:, 0])) for i in range(part.n_edges)])


def r_min_all(part: ThrowPart, s: ThrowSettings) -> np.ndarray:
    """``(m,)`` lower end of the map's domain per edge: ``max(R_grasp^i, R_clear^i)``, m."""
    return np.maximum(r_grasp_all(part, s), r_clear_all(part))


@dataclass(frozen=True)
class MapResult:
    """f over N states (arrays ``(N,)``): ``edge1``, ``r1_m``, ``jog``, ``valid``, net ``rotation_rad``."""

    edge1: np.ndarray
    r1_m: np.ndarray
    jog: np.ndarray
    valid: np.ndarray
    rotation_rad: np.ndarray

    @property
    def kind(self) -> np.ndarray:
        """``(N,)`` ``"jog"``, ``"flip"`` or ``""`` (undefined)."""
        return np.where(~self.valid, "", np.where(self.jog, "jog", "flip"))


def throw_map(
    part: ThrowPart, edge: np.ndarray, r: np.ndarray, s: ThrowSettings, *, r_min: np.ndarray | None = None
) -> MapResult:
    """f(i, R) for every state; ``valid`` is False where the throw is undefined or fails to settle.

    ``r_min``: :func:`r_min_all` if already computed.
    """
    edge = np.atleast_1d(np.asarray(edge, dtype=int))
    r = np.atleast_1d(np.asarray(r, dtype=float))
    edge, r = np.broadcast_arrays(edge, r)
    defined = r >= (r_min_all(part, s) if r_min is None else r_min)[edge]
    out = throw(part, edge, r, h=s.h, theta_dot=s.theta_dot, g=s.g)
    valid = defined & out.valid
    return MapResult(
        np.where(valid, out.edge1, -1), np.where(valid, out.r1_m, np.nan), out.jog & valid, valid, out.rotation_rad
    )


@dataclass(frozen=True)
class Trajectory:
    """N trajectories of T throws: ``edges`` ``(T+1, N)``, ``r_m`` ``(T+1, N)``, ``flip`` ``(T, N)``.

    ``escaped`` ``(N,)``: the trajectory left the map's domain (later entries are -1 / nan).
    """

    edges: np.ndarray
    r_m: np.ndarray
    flip: np.ndarray
    escaped: np.ndarray


def iterate(part: ThrowPart, edge0: np.ndarray, r0: np.ndarray, s: ThrowSettings, n_throws: int) -> Trajectory:
    """Apply f ``n_throws`` times to every initial state."""
    e = np.atleast_1d(np.asarray(edge0, dtype=int)).copy()
    r = np.atleast_1d(np.asarray(r0, dtype=float)).copy()
    e, r = (np.array(x) for x in np.broadcast_arrays(e, r))
    n = len(r)
    edges = np.full((n_throws + 1, n), -1)
    rs = np.full((n_throws + 1, n), np.nan)
    flips = np.zeros((n_throws, n), dtype=bool)
    alive = np.ones(n, dtype=bool)
    edges[0], rs[0] = e, r
    r_min = r_min_all(part, s)
    for t in range(n_throws):
        idx = np.flatnonzero(alive)
        if idx.size == 0:
            break
        res = throw_map(part, e[idx], r[idx], s, r_min=r_min)
        alive[idx[~res.valid]] = False
        ok = idx[res.valid]
        e[ok], r[ok] = res.edge1[res.valid], res.r1_m[res.valid]
        flips[t, ok] = ~res.jog[res.valid]
        edges[t + 1, ok], rs[t + 1, ok] = e[ok], r[ok]
    return Trajectory(edges, rs, flips, ~alive)


@dataclass(frozen=True)
class Cycle:
    """The cycle one trajectory settles into.

    Attributes:
        edges: edge sequence of one period (one entry per edge visit), canonically rotated to
            start at the edge with the most jogs (ties: smallest index); empty if none found.
        throws_per_cycle: mean number of throws per period in the analysed tail.
        thickness_m: per edge of the cycle, ``(R_min, R_max)`` visited in the tail, m.
    """

    edges: tuple[int, ...]
    throws_per_cycle: float
    thickness_m: dict[int, tuple[float, float]] = field(default_factory=dict)


def find_cycle(edges: np.ndarray, r_m: np.ndarray, flip: np.ndarray, *, tail: int, min_periods: int = 3) -> Cycle:
    """The periodic edge-visit pattern of the last ``tail`` throws of one trajectory.

    ``edges``, ``r_m``: ``(T+1,)``; ``flip``: ``(T,)``.  A visit starts at every flip; the visit
    sequence must repeat with a period p, and at least ``min_periods`` complete periods must follow
    the first (partial) visit.
    """
    T = len(flip)
    if np.any(edges < 0) or T < tail or tail < 2:
        return Cycle((), math.nan)
    lo = T - tail
    starts = [lo]
    for t in range(lo, T):  # a visit starts at a flip to another edge (a 2 pi flip stays in the visit)
        if flip[t] and edges[t + 1] != edges[starts[-1]]:
            starts.append(t + 1)
    visits = [int(edges[t]) for t in starts]
    nv = len(visits)
    if nv < 3:
        return Cycle((), math.nan)
    period = None
    for p in range(1, nv // 2 + 1):
        if all(visits[q] == visits[q + p] for q in range(1, nv - p)):  # skip the partial first visit
            period = p
            break
    if period is None:
        return Cycle((), math.nan)
    one = visits[1 : 1 + period]
    jogs = Counter(int(edges[t]) for t in range(starts[1], T) if not flip[t])
    best = max(set(one), key=lambda e: (jogs.get(e, 0), -e))
    k = one.index(best)
    canon = tuple(one[k:] + one[:k])
    # throws per period: between the first and last visit that start at the same cycle phase
    first = starts[1]
    n_full = (nv - 1 - 1) // period
    if n_full < min_periods:  # too few repetitions to call it a cycle (e.g. the end of a transient)
        return Cycle((), math.nan)
    # statistics over the later half of the complete periods: a transient whose jog runs already
    # follow the cycle's edge order (long runs, growing R) is then left out
    n_use = max(1, n_full // 2)
    first = starts[1 + (n_full - n_use) * period]
    last = starts[1 + n_full * period]
    tpc = (last - first) / n_use
    thick = {}
    e_cyc, r_cyc = edges[first:last], r_m[first:last]
    for e in sorted(set(canon)):
        vals = r_cyc[e_cyc == e]
        thick[e] = (float(np.min(vals)), float(np.max(vals)))
    return Cycle(canon, float(tpc), thick)


def initial_grid(
    part: ThrowPart, s: ThrowSettings, n_r: int, r_hi: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """A grid of initial states: every stable edge x ``n_r`` radii from ``max(R_grasp^i, R_clear^i)``
    to ``r_hi`` (m).  ``r_hi`` defaults to the largest R_max of :func:`edge_ranges`.
    """
    rg = r_min_all(part, s)
    if r_hi is None:
        r_hi = max(er.r_max for er in edge_ranges(part, s).values())
    es, rs = [], []
    for i in part.stable_edges:
        es.append(np.full(n_r, i))
        rs.append(np.linspace(rg[i] + GRID_MARGIN_M, r_hi, n_r))
    return np.concatenate(es), np.concatenate(rs)


@dataclass(frozen=True)
class LimitSet:
    """The attractor found from a grid of initial states.

    Attributes:
        cycle: the most common cycle (edge sequence); empty if none.
        throws_per_cycle: its mean throws per period (over converged states).
        thickness_m: per edge, the R band of the cycle over all converged states, m.
        converged_fraction: fraction of initial states whose tail shows this cycle.
        edge0, r0_m: ``(N,)`` the initial states; ``converged`` ``(N,)`` bool;
        throws: ``(N,)`` throws simulated per state (more for slow transients).
        trajectory: the first ``n_throws`` throws of every state.
    """

    cycle: tuple[int, ...]
    throws_per_cycle: float
    thickness_m: dict[int, tuple[float, float]]
    converged_fraction: float
    edge0: np.ndarray
    r0_m: np.ndarray
    converged: np.ndarray
    throws: np.ndarray
    trajectory: Trajectory


def limit_set(
    part: ThrowPart,
    s: ThrowSettings,
    *,
    edge0: np.ndarray | None = None,
    r0: np.ndarray | None = None,
    n_r: int = 20,
    n_throws: int = 300,
    tail: int = 150,
    max_throws: int = 3000,
) -> LimitSet:
    """Iterate f from a grid (or the given states) and identify the common cycle.

    Every state runs ``n_throws`` throws; states whose last ``tail`` throws show no cycle yet (slow
    jogs from small R) continue in chunks of ``n_throws`` up to ``max_throws`` in all.
    """
    if edge0 is None or r0 is None:
        edge0, r0 = initial_grid(part, s, n_r)
    edge0, r0 = np.atleast_1d(np.asarray(edge0, dtype=int)), np.atleast_1d(np.asarray(r0, dtype=float))
    traj = iterate(part, edge0, r0, s, n_throws)
    n = len(r0)
    cycles = [find_cycle(traj.edges[:, k], traj.r_m[:, k], traj.flip[:, k], tail=tail) for k in range(n)]
    throws = np.full(n, n_throws)
    last_e, last_r = traj.edges[-1].copy(), traj.r_m[-1].copy()
    while True:
        pend = np.array(
            [k for k in range(n) if not cycles[k].edges and not traj.escaped[k] and throws[k] + n_throws <= max_throws],
            dtype=int,
        )
        if pend.size == 0:
            break
        more = iterate(part, last_e[pend], last_r[pend], s, n_throws)
        for q, k in enumerate(pend):
            cycles[k] = find_cycle(more.edges[:, q], more.r_m[:, q], more.flip[:, q], tail=tail)
            throws[k] += n_throws
            if more.escaped[q]:
                cycles[k] = Cycle((), math.nan)
        last_e[pend], last_r[pend] = more.edges[-1], more.r_m[-1]
        pend = pend[~more.escaped]
    counts = Counter(c.edges for c in cycles if c.edges)
    if not counts:
        return LimitSet((), math.nan, {}, 0.0, edge0, r0, np.zeros(n, dtype=bool), throws, traj)
    best = counts.most_common(1)[0][0]
    conv = np.array([c.edges == best for c in cycles])
    tpc = float(np.mean([c.throws_per_cycle for c in cycles if c.edges == best]))
    thick: dict[int, tuple[float, float]] = {}
    for c in cycles:
        if c.edges != best:
            continue
        for e, (a, b) in c.thickness_m.items():
            lo, hi = thick.get(e, (math.inf, -math.inf))
            thick[e] = (min(lo, a), max(hi, b))
    return LimitSet(best, tpc, thick, float(np.mean(conv)), edge0, r0, conv, throws, traj)


@dataclass(frozen=True)
class EdgeRange:
    """Prop. 4.3's radii for one stable edge (m): ``r_grasp`` < ``r_flip`` < ``r_max``.

    ``r_grasp``: Prop. 3.3's bound from constraints (1)-(4); ``r_min``: the map's lower end,
    ``max(R_grasp, R_clear)``.
    ``r_flip``: the smallest sampled-then-bisected R >= R_min whose throw is a flip (nan if none
    below ``r_search_max``); ``r_max``: the smallest bound that contains the images of the invariant
    set Z (jogs from [R_grasp, R_flip) and flips from every [R_flip^j, R_max^j] landing on this edge).
    """

    edge: int
    r_grasp: float
    r_flip: float
    r_max: float
    r_min: float


def _first_flip(part: ThrowPart, i: int, s: ThrowSettings, lo: float, hi: float, n: int = 400) -> float:
    rs = np.linspace(lo, hi, n)
    res = throw_map(part, np.full(n, i), rs, s)
    flip = res.valid & ~res.jog
    if not flip.any():
        return math.nan
    k = int(np.argmax(flip))
    if k == 0:
        return float(rs[0])
    a, b = rs[k - 1], rs[k]
    for _ in range(40):
        mid = 0.5 * (a + b)
        r = throw_map(part, np.array([i]), np.array([mid]), s)
        if r.valid[0] and not r.jog[0]:
            b = mid
        else:
            a = mid
    return float(b)


def edge_ranges(part: ThrowPart, s: ThrowSettings, *, r_search_max: float = 5.0, n: int = 400) -> dict[int, EdgeRange]:
    """R_grasp, R_flip and R_max for every stable edge (Prop. 4.3), by sampling ``n`` radii per range."""
    rg = r_min_all(part, s)
    flip_r = {i: _first_flip(part, i, s, rg[i], r_search_max) for i in part.stable_edges}
    rmax = {i: flip_r[i] for i in part.stable_edges}
    for _ in range(20):
        new = dict(rmax)
        for i in part.stable_edges:
            if math.isnan(flip_r[i]):
                continue
            jr = np.linspace(rg[i], flip_r[i], n, endpoint=False)
            res = throw_map(part, np.full(n, i), jr, s)
            if res.valid.any():
                new[i] = max(new[i], float(np.nanmax(res.r1_m[res.valid])))
            fr = np.linspace(flip_r[i], rmax[i], n)
            res = throw_map(part, np.full(n, i), fr, s)
            for j, r1 in zip(res.edge1[res.valid], res.r1_m[res.valid], strict=True):
                if j in new and r1 > new[j]:
                    new[int(j)] = float(r1)
        if all(new[i] == rmax[i] or (math.isnan(new[i]) and math.isnan(rmax[i])) for i in rmax):
            break
        rmax = new
    rgr = r_grasp_all(part, s)
    return {i: EdgeRange(i, float(rgr[i]), flip_r[i], rmax[i], float(rg[i])) for i in part.stable_edges}
