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

Where no fixed setting works, :func:`design_schedule` (below) searches a release-rate schedule, one
rate per throw fixed in advance, that ends every initial state on edge i after n throws.

Units: theta_dot rad/s, h m, g m/s^2, throws counted from the first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from feedsim.throw.part import ThrowPart
from feedsim.throw.throwmap import ARM_REACH_M, ThrowSettings, edge_ranges, initial_grid, iterate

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
        closest: the best failing setting ``{"theta_dot", "h", "edge_share", "finite_horizon_share",
            "finite_horizon_throws", "finite_horizon_share_scan_grid"}``: share of the last throws that
            end on ``edge`` (scan grid), and the largest share of a dense grid (40 radii per stable edge
            up to the arm's reach) on ``edge`` at any one throw n of the tail (with that n; the same
            on the scan's 3-radii grid), for the record.
        scan: every setting tried, ``{"theta_dot", "h", "edge_share", "finite_horizon_share"}``
            (edge_share -1 where the map is undefined there).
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
    scan: tuple[dict[str, float], ...] = ()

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
    per_n = np.mean(on[-tail:], axis=1)  # share of the grid on the edge after each throw of the tail
    fh = (float(per_n.max()), int(n_throws - tail + 1 + int(np.argmax(per_n))))
    throws = None
    if ok:
        off = ~on
        last_off = np.array([np.flatnonzero(off[:, k]).max() + 1 if off[:, k].any() else 0 for k in range(len(r0))])
        throws = int(last_off.max())
    return ok, share, throws, float(np.mean(stays)), fh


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
    best: tuple | None = None
    wins = []
    tried = 0
    scan = []
    for td in np.linspace(*theta_dot_range, n_theta_dot):
        for h in np.linspace(*h_range, n_h):
            if h + part.d_min <= 0:
                continue
            s = ThrowSettings(h=float(h), theta_dot=float(td), g=g, mu=mu)
            res = _evaluate(part, edge, s, n_r, n_throws, tail)
            tried += 1
            if res is None:
                scan.append({"theta_dot": float(td), "h": float(h), "edge_share": -1.0, "finite_horizon_share": -1.0})
                continue
            ok, share, throws, _, fh = res
            scan.append({"theta_dot": float(td), "h": float(h), "edge_share": share, "finite_horizon_share": fh[0]})
            if ok:
                wins.append((throws, float(td), float(h)))
            if best is None or share > best[0]:
                best = (share, float(td), float(h), fh)
    if wins:
        throws, td, h = min(wins)
        s = ThrowSettings(h=h, theta_dot=td, g=g, mu=mu)
        ver = _evaluate(part, edge, s, 3 * n_r, 2 * n_throws, tail)
        conv = ver[3] if ver is not None else 0.0
        n = ver[2] if ver is not None and ver[2] is not None else throws
        return Design(part.name, edge, td, h, n, conv, None, None, tried, g, mu, tuple(scan))
    closest = None
    if best is not None:
        # the finite horizon on a dense grid (40 radii per stable edge up to the arm's reach): on the
        # scan's 3-radii grid a lucky throw n can have every state on the edge, on a dense one it cannot
        e0, r0 = domain_grid(part, best[2], mu, 40)
        tr = iterate(part, e0, r0, ThrowSettings(h=best[2], theta_dot=best[1], g=g, mu=mu), n_throws)
        per_n = np.mean(tr.edges[n_throws - tail + 1 :] == edge, axis=1)
        closest = {
            "theta_dot": best[1],
            "h": best[2],
            "edge_share": best[0],
            "finite_horizon_share": float(per_n.max()),
            "finite_horizon_throws": int(n_throws - tail + 1 + int(np.argmax(per_n))),
            "finite_horizon_share_scan_grid": best[3][0],
        }
    reason = (
        f"no (theta_dot, h) in theta_dot {theta_dot_range[0]:.4g}..{theta_dot_range[1]:.4g} rad/s, "
        f"h {h_range[0]:.4g}..{h_range[1]:.4g} m gives a limit set on edge {edge} alone "
        f"({tried} settings tried); every limit set found also visits other edges"
    )
    return Design(part.name, edge, None, None, None, 0.0, reason, closest, tried, g, mu, tuple(scan))


# ---------------------------------------------------------------------------------------------
# Finite-horizon design with a release-rate schedule (no sensing)
#
# Why a fixed setting cannot do it (docs/throw.md): with (theta_dot, h) fixed, the throw map f maps
# the domain Z of initial states into itself and every limit set A in Z is invariant, f(A) = A.
# Then f^n(Z) contains A for every n, so "f^n(s) on edge i for every s in Z" holds for some n only
# if every limit set lies on edge i alone: a finite horizon is no way around the limit-set
# condition, and the phases of a cycle never synchronise under one map (f permutes them).  A
# *schedule* of release rates, one per throw, fixed in advance and the same for every part, is not
# one map, and it can.  The schedule searched here has four phases:
#   gather: the fastest rate until every state has flipped >= GATHER_FLIPS times (jog steps grow
#           with theta_dot^2, so the slow small-R transients end quickly);
#   ramp:   the rate falls linearly to a slow rate; the cycle follows it outward (R ~ 1/theta_dot^2)
#           and gets relatively thinner (a flip moves R inward by about 2 theta_dot^2 (d + h) / |g|);
#   hold:   throws at the slow rate, every state on the slow rate's cycle;
#   funnel: single throws, each at the centre of the widest window of rates that brings the whole
#           ensemble closer to edge i along the cycle's flip order (states that must still flip
#           flip, states already there jog); first to the edge holding most states, then along
#           the flip order to edge i.
# Every rate is checked on an ensemble: a dense grid of initial states (every stable edge, R from
# R_min + 5 mm to the arm's reach) thrown with the exact map and, in further copies, with a random
# landing error of up to +-noise_m after every throw; a design is accepted only when every member
# of the ensemble ends on edge i.
# ---------------------------------------------------------------------------------------------

ROBUST_NOISE_M = 0.002  # m: landing error per throw in the robust ensemble (MuJoCo's p95 |dR1| 0.1-2.8 mm)
GATHER_FLIPS = 3  # flips every state has made before the ramp
GATHER_MAX = 400  # throws at most in the gather phase
RAMP_THROWS = 40  # throws of the linear ramp
HOLD_THROWS = 30  # throws at the slow rate
FUNNEL_MAX = 8  # single funnel throws at most
RATE_STEP = math.radians(0.5)  # rad/s: resolution of the funnel's rate scan
SLOW_RATES = tuple(math.radians(x) for x in (70.0, 80.0, 90.0, 100.0))  # candidate slow rates, rad/s


@dataclass(frozen=True)
class Phase:
    """``throws`` throws whose rate goes linearly from ``theta_dot_start`` to ``theta_dot_end`` (rad/s).

    ``window``: for a funnel throw, the interval of rates (rad/s) that would do the same job.
    """

    purpose: str
    theta_dot_start: float
    theta_dot_end: float
    throws: int
    window: tuple[float, float] | None = None

    def rates(self) -> np.ndarray:
        """``(throws,)`` the rate of each throw, rad/s."""
        if self.throws == 1:
            return np.array([self.theta_dot_start])
        return np.linspace(self.theta_dot_start, self.theta_dot_end, self.throws)

    def as_payload(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "purpose": self.purpose,
            "theta_dot_start": self.theta_dot_start,
            "theta_dot_end": self.theta_dot_end,
            "throws": self.throws,
        }
        if self.window is not None:
            out["window"] = list(self.window)
        return out


@dataclass(frozen=True)
class Schedule:
    """A release-rate schedule at a fixed offset ``h`` (m): its phases in order."""

    h: float
    phases: tuple[Phase, ...]

    def rates(self) -> np.ndarray:
        """``(n,)`` rate of every throw, rad/s."""
        return np.concatenate([p.rates() for p in self.phases])

    @property
    def throws(self) -> int:
        return int(sum(p.throws for p in self.phases))


def domain_grid(
    part: ThrowPart, h: float, mu: float, n_r: int, r_top: float = ARM_REACH_M
) -> tuple[np.ndarray, np.ndarray]:
    """``(edge0, r0)`` ``(N,)``: every stable edge x ``n_r`` radii from R_min + 5 mm to ``r_top`` (m)."""
    from feedsim.throw.throwmap import GRID_MARGIN_M, r_min_all

    rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
    es, rs = [], []
    for i in part.stable_edges:
        es.append(np.full(n_r, i))
        rs.append(np.linspace(rmin[i] + GRID_MARGIN_M, r_top, n_r))
    return np.concatenate(es), np.concatenate(rs)


def random_states(
    part: ThrowPart, h: float, mu: float, n: int, seed: int, r_top: float = ARM_REACH_M
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random initial states: a uniform stable edge and R uniform in [R_min + 5 mm, ``r_top``] (m)."""
    from feedsim.throw.throwmap import GRID_MARGIN_M, r_min_all

    rng = np.random.default_rng(seed)
    rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
    e = rng.choice(np.array(part.stable_edges), size=n)
    r = rng.uniform(rmin[e] + GRID_MARGIN_M, r_top)
    return e.astype(int), r


def _throw_once(part, e, r, h, td, g, mu, noise, seed, t, r_top, rmin):
    """One throw of every live state at rate ``td``: new (edge, R) with -1 / nan where it failed.

    ``noise``: scalar or ``(N,)`` landing-error amplitudes (m); the error of throw ``t`` is drawn from
    ``default_rng([seed, t])``, so trials of different rates at the same throw see the same error.
    """
    from feedsim.throw.throwmap import GRID_MARGIN_M, throw_map

    out_e = np.full_like(e, -1)
    out_r = np.full_like(r, np.nan)
    live = np.flatnonzero(e >= 0)
    if live.size == 0:
        return out_e, out_r
    res = throw_map(part, e[live], r[live], ThrowSettings(h=h, theta_dot=float(td), g=g, mu=mu), r_min=rmin)
    ok = res.valid & (res.r1_m <= r_top)  # beyond the arm's reach the part falls off its end
    r1 = res.r1_m
    amp = np.broadcast_to(np.asarray(noise, dtype=float), e.shape)[live]
    if np.any(amp > 0):
        err = amp * np.random.default_rng([seed, t]).uniform(-1.0, 1.0, len(e))[live]
        e1 = np.where(ok, res.edge1, part.stable_edges[0])
        # the perturbed landing stays in the domain: the error models the map's error, not a new fate
        r1 = np.where(amp > 0, np.clip(r1 + err, rmin[e1] + GRID_MARGIN_M, r_top), r1)
    out_e[live] = np.where(ok, res.edge1, -1)
    out_r[live] = np.where(ok, r1, np.nan)
    return out_e, out_r


def run_schedule(
    part: ThrowPart,
    edge0: np.ndarray,
    r0: np.ndarray,
    h: float,
    rates: np.ndarray,
    *,
    g: float = -2.2,
    mu: float = 1.0,
    noise_m: float = 0.0,
    seed: int = 1,
    r_top: float = ARM_REACH_M,
) -> tuple[np.ndarray, np.ndarray]:
    """Throw every state once per entry of ``rates`` (rad/s) at offset ``h`` (m).

    ``noise_m``: a uniform random landing error in [-noise_m, noise_m] after every throw.
    Returns edges and radii ``(n+1, N)`` (-1 / nan once a state failed: undefined throw or off the arm).
    """
    from feedsim.throw.throwmap import r_min_all

    rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
    e = np.asarray(edge0, dtype=int).copy()
    r = np.asarray(r0, dtype=float).copy()
    edges = np.full((len(rates) + 1, len(r)), -1)
    radii = np.full((len(rates) + 1, len(r)), np.nan)
    edges[0], radii[0] = e, r
    for t, td in enumerate(rates):
        e, r = _throw_once(part, e, r, h, td, g, mu, noise_m, seed, t, r_top, rmin)
        edges[t + 1], radii[t + 1] = e, r
    return edges, radii


class _Ensemble:
    """``copies + 1`` copies of the domain grid in one array: copy 0 exact, the others with landing
    errors of up to ``noise`` (m) per throw."""

    def __init__(self, part, e0, r0, h, g, mu, noise, copies, r_top):
        from feedsim.throw.throwmap import r_min_all

        self.part, self.h, self.g, self.mu, self.r_top = part, h, g, mu, r_top
        n = len(r0)
        self.n = n
        self.e = np.tile(np.asarray(e0, dtype=int), copies + 1)
        self.r = np.tile(np.asarray(r0, dtype=float), copies + 1)
        self.amp = np.repeat(np.array([0.0] + [noise] * copies), n)
        self.flips = np.zeros(len(self.r), dtype=int)
        self.rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
        self.t = 0

    def trial(self, td: float) -> tuple[np.ndarray, np.ndarray]:
        return _throw_once(
            self.part, self.e, self.r, self.h, td, self.g, self.mu, self.amp, 0, self.t, self.r_top, self.rmin
        )

    def step(self, td: float) -> None:
        e, r = self.trial(td)
        self.flips += e != self.e
        self.e, self.r = e, r
        self.t += 1

    @property
    def failed(self) -> bool:
        return bool(np.any(self.e < 0))


def _flip_order(part: ThrowPart, edges: np.ndarray, radii: np.ndarray, h, td, g, mu) -> dict[int, int]:
    """The next edge after a flip from each edge, at rate ``td``: the most common flip destination
    over ``len(edges)`` states on the cycle, iterated a few throws."""
    from collections import Counter

    from feedsim.throw.throwmap import iterate

    tr = iterate(part, edges, radii, ThrowSettings(h=h, theta_dot=td, g=g, mu=mu), 60)
    seen: dict[int, Counter] = {}
    for t in range(60):
        a, b, fl = tr.edges[t], tr.edges[t + 1], tr.flip[t]
        for x, y in zip(a[fl & (b >= 0)], b[fl & (b >= 0)], strict=True):
            if x != y:
                seen.setdefault(int(x), Counter())[int(y)] += 1
    return {x: c.most_common(1)[0][0] for x, c in seen.items()}


def _distance(nxt: dict[int, int], target: int, edges: np.ndarray) -> np.ndarray:
    """Flips from each state's edge to ``target`` along ``nxt`` (99: never reaches it; -1 edges: 99)."""
    dist = {}
    for e0 in nxt:
        k, x = 0, e0
        while x != target and k < 20:
            x = nxt.get(x, -1)
            k += 1
        dist[e0] = k if x == target else 99
    dist.setdefault(target, 0)
    return np.array([dist.get(int(e), 99) for e in edges])


def _funnel_step(ens: _Ensemble, nxt, target: int, rates: np.ndarray):
    """The best single throw towards ``target``: (score, centre rate, window) or None if none improves."""
    d0 = _distance(nxt, target, ens.e)
    base = (int(d0.max()), int(d0.sum()))
    scores = []
    for td in rates:
        e, _ = ens.trial(td)
        if np.any(e < 0):
            scores.append(None)
            continue
        d = _distance(nxt, target, e)
        scores.append((int(d.max()), int(d.sum())))
    valid = [s for s in scores if s is not None and s < base]
    if not valid:
        return None
    best = min(valid)
    # the widest run of consecutive rates reaching the best score; its centre is the most robust
    runs, cur = [], []
    for k, s in enumerate(scores):
        if s == best:
            cur.append(k)
        elif cur:
            runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)
    run = max(runs, key=len)
    lo, hi = float(rates[run[0]]), float(rates[run[-1]])
    centre = float(rates[run[len(run) // 2]])
    return best, centre, (lo, hi)


@dataclass(frozen=True)
class ScheduleDesign:
    """A found rate schedule.

    Attributes:
        schedule: the phases (h and rates).
        throws: n, the schedule's length: every initial state rests on the edge after n throws.
        converged_fraction: fraction of a denser verification grid (exact map) on the edge after n.
        robust_fraction: the same with +-``noise_m`` landing errors per throw (two seeds).
        rate_margin: smallest relative half-width of a funnel throw's rate window (how far every
            funnel rate may be off and still do its job, on the search ensemble).
        rate_error_fraction: ``{scale: fraction}`` on the verification grid with every rate scaled
            (MuJoCo's actuated release is 0.3-2.6 % slow).
        noise_m: the landing error of the robust ensemble, m.
    """

    schedule: Schedule
    throws: int
    converged_fraction: float
    robust_fraction: float
    rate_margin: float
    rate_error_fraction: dict[float, float]
    noise_m: float

    def as_payload(self) -> dict[str, Any]:
        return {
            "h": self.schedule.h,
            "throws": self.throws,
            "phases": [p.as_payload() for p in self.schedule.phases],
            "theta_dot_per_throw": [float(x) for x in self.schedule.rates()],
            "converged_fraction": self.converged_fraction,
            "robust_fraction": self.robust_fraction,
            "noise_m": self.noise_m,
            "rate_margin": self.rate_margin,
            "rate_error_fraction": {f"{k:.3f}": v for k, v in self.rate_error_fraction.items()},
        }


def _try_schedule(part, edge, h, td_hi, td_slow, td_range, g, mu, n_r, noise, copies, r_top):
    """One gather-ramp-hold-funnel attempt: ``(schedule or None, attempt record)``.

    The record says where the attempt stopped (``stage``: gather, ramp, hold, flip_order, funnel or
    done) and why, with numbers; ``prefix`` (the gather, ramp and hold phases) is kept for the belief
    search when only the funnel failed.
    """
    rec: dict[str, Any] = {"h": h, "gather_theta_dot": td_hi, "slow_theta_dot": td_slow}
    e0, r0 = domain_grid(part, h, mu, n_r, r_top)
    ens = _Ensemble(part, e0, r0, h, g, mu, noise, copies, r_top)
    phases = []
    n_g = 0
    while n_g < GATHER_MAX:
        prev_e, prev_r = ens.e.copy(), ens.r.copy()
        ens.step(td_hi)
        n_g += 1
        if ens.failed:
            bad = np.flatnonzero(ens.e < 0)
            k = int(bad[np.argmax(prev_r[bad])])
            rec.update(
                stage="gather",
                why=f"gather throw {n_g} at {td_hi:.4f} rad/s: {len(bad)} of {len(ens.e)} ensemble states fail "
                f"(off the arm's reach {r_top:.2f} m or undefined), e.g. from edge {int(prev_e[k])} at "
                f"R {prev_r[k]:.3f} m",
            )
            return None, rec
        if np.all(ens.flips >= GATHER_FLIPS):
            break
    else:
        rec.update(stage="gather", why=f"some states flipped fewer than {GATHER_FLIPS} times in {GATHER_MAX} throws")
        return None, rec
    phases.append(Phase("gather", td_hi, td_hi, n_g))
    for td in np.linspace(td_hi, td_slow, RAMP_THROWS):
        ens.step(td)
    phases.append(Phase("ramp", td_hi, td_slow, RAMP_THROWS))
    if ens.failed:
        rec.update(stage="ramp", why=f"{int(np.sum(ens.e < 0))} ensemble states fail during the ramp")
        return None, rec
    for _ in range(HOLD_THROWS):
        ens.step(td_slow)
    if ens.failed:
        rec.update(stage="hold", why=f"{int(np.sum(ens.e < 0))} ensemble states fail during the hold")
        return None, rec
    phases.append(Phase("hold", td_slow, td_slow, HOLD_THROWS))
    rec["prefix"] = tuple(phases)
    rec["after_hold"] = {int(k): int(np.sum(ens.e == k)) for k in np.unique(ens.e)}
    nxt = _flip_order(part, ens.e[: ens.n], ens.r[: ens.n], h, td_slow, g, mu)
    if edge not in set(nxt) | set(nxt.values()):
        rec.update(stage="flip_order", why=f"edge {edge} is not on the slow rate's cycle (flips {nxt})")
        return None, rec
    # funnel rates near the slow rate (flip thresholds scale as 1/theta_dot^2: +-30 % spans them)
    rates = np.arange(max(td_range[0], 0.7 * td_slow), min(td_range[1], 1.3 * td_slow) + 1e-12, RATE_STEP)
    counts = np.bincount(ens.e, minlength=part.n_edges)
    hub = int(np.argmax(counts))
    for goal in [hub, edge] if hub != edge else [edge]:
        for _ in range(FUNNEL_MAX):
            d = _distance(nxt, goal, ens.e)
            if d.max() == 0:
                break
            step = _funnel_step(ens, nxt, goal, rates)
            if step is None:
                where = {int(k): int(np.sum(ens.e == k)) for k in np.unique(ens.e)}
                if len(where) == 2:
                    rec["two_band"] = _two_band(part, ens.e, ens.r, h, rates, g, mu)
                rec.update(
                    stage="funnel",
                    why=f"after {len(phases) - 3} funnel throws towards edge {goal} no rate in "
                    f"{rates[0]:.3f}-{rates[-1]:.3f} rad/s brings every state closer along the flips {nxt} "
                    f"(states per edge {where})",
                )
                return None, rec
            _, td, win = step
            ens.step(td)
            phases.append(Phase(f"funnel to edge {goal}", td, td, 1, win))
        if _distance(nxt, goal, ens.e).max() != 0:
            rec.update(stage="funnel", why=f"{FUNNEL_MAX} funnel throws did not bring every state onto edge {goal}")
            return None, rec
    rec.update(stage="done", why="")
    return Schedule(h, tuple(phases)), rec


_R_FLIP_CACHE: dict[tuple, dict[int, float]] = {}


def _two_band(part, e, r, h, rates, g, mu) -> dict[str, Any]:
    """Why a belief on two edges does not merge: the hub H (most states) jogs, the other edge X must flip.

    For one throw at rate u to take X's states off X while H's stay on H (a jog), every state of X must
    be at R >= R_flip^X(u) and every state of H below R_flip^H(u), so min R_X / max R_H must reach
    R_flip^X(u) / R_flip^H(u).  Returns both sides: ``ratio`` (m/m, the ensemble's) and the range of
    ``r_flip_ratio`` over the funnel's rates (sampled every 5 deg/s), and the rates' range.
    """
    counts = {int(k): int(np.sum(e == k)) for k in np.unique(e)}
    hub = max(counts, key=counts.get)
    x = min(counts, key=counts.get)
    ratios = []
    for u in np.arange(rates[0], rates[-1] + 1e-9, math.radians(5.0)):
        key = (part.name, h, round(float(u), 9), g, mu)
        if key not in _R_FLIP_CACHE:
            try:
                er = edge_ranges(part, ThrowSettings(h=h, theta_dot=float(u), g=g, mu=mu), n=100)
                _R_FLIP_CACHE[key] = {i: v.r_flip for i, v in er.items()}
            except ValueError:
                _R_FLIP_CACHE[key] = {}
        fl = _R_FLIP_CACHE[key]
        if x in fl and hub in fl and math.isfinite(fl[x]) and math.isfinite(fl[hub]):
            ratios.append(fl[x] / fl[hub])
    return {
        "hub_edge": hub,
        "other_edge": x,
        "r_other_min": float(r[e == x].min()),
        "r_hub_max": float(r[e == hub].max()),
        "ratio": float(r[e == x].min() / r[e == hub].max()),
        "r_flip_ratio_min": float(min(ratios)) if ratios else math.nan,
        "r_flip_ratio_max": float(max(ratios)) if ratios else math.nan,
        "theta_dot_range": [float(rates[0]), float(rates[-1])],
    }


BELIEF_RATE_STEP = math.radians(2.0)  # rad/s: rate grid of the belief search
BELIEF_CELL_M = 0.002  # m: cell width of the belief search
BELIEF_EXPANSIONS = 1500  # beliefs expanded at most per search stage


def _belief_funnel(part, edge, h, prefix, td_range, g, mu, noise, r_top, max_expansions):
    """The funnel by a search over beliefs (:mod:`feedsim.throw.belief`) after ``prefix`` (phases).

    The whole domain (every stable edge, R_min + 5 mm .. ``r_top``) is thrown through the prefix as
    intervals with the exact map, widened by ``noise`` and cut into cells; then a best-first search
    over rate sequences (every rate of the grid in bounds) with +-``noise`` landing errors per throw.
    Returns ``(funnel phases or None, record)``.
    """
    from feedsim.throw.belief import CellMap, funnel_search, propagate_intervals
    from feedsim.throw.throwmap import GRID_MARGIN_M, r_min_all

    rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
    st = np.array(part.stable_edges)
    pre = np.concatenate([p.rates() for p in prefix])
    out = propagate_intervals(
        part, st, rmin[st] + GRID_MARGIN_M, np.full(len(st), r_top), h, pre, g=g, mu=mu, r_top=r_top
    )
    rec: dict[str, Any] = {"method": "belief_search", "h": h, "prefix_throws": len(pre)}
    if out is None:
        rec.update(stage="prefix", why="a state of the exact interval belief fails during the prefix")
        return None, rec
    lo_r = math.ceil(td_range[0] / BELIEF_RATE_STEP) * BELIEF_RATE_STEP
    rates = np.arange(lo_r, td_range[1] + 1e-9, BELIEF_RATE_STEP)
    cm = CellMap(part, h, rates, cell_m=BELIEF_CELL_M, noise_m=noise, r_top=r_top, g=g, mu=mu)
    b0 = cm.from_intervals(*out, pad_m=noise)
    rec["belief_after_prefix"] = [[e, lo, hi] for e, lo, hi in cm.intervals(b0)]
    res = funnel_search(cm, b0, edge, max_expansions=max_expansions)
    rec["expansions"] = res.expansions
    if res.rates is None:
        rec.update(
            stage="belief_search",
            why=f"no rate sequence found ({res.expansions} beliefs expanded, rates every "
            f"{math.degrees(BELIEF_RATE_STEP):.0f} deg/s, +-{1000 * noise:.1f} mm landing error per throw); closest "
            "belief "
            + " ".join(f"{e}:[{a:.3f},{b:.3f}]" for e, a, b in res.best)
            + (
                " after the rates " + ", ".join(f"{x:.3f}" for x in res.best_rates) + " rad/s"
                if res.best_rates
                else " (the belief after the prefix: no throw brought it closer)"
            ),
            closest_belief=[[e, a, b] for e, a, b in res.best],
            closest_score=list(res.best_score),
        )
        return None, rec
    phases = []
    for k, td in enumerate(res.rates):
        win = _window(cm, b0, res.rates, k, edge)
        phases.append(Phase(f"funnel to edge {edge} (search)", float(td), float(td), 1, win))
    rec.update(stage="done", why="")
    return tuple(phases), rec


def _window(cm, b0, seq, k, edge):
    """Rates (rad/s, on the search grid) around ``seq[k]`` for which the whole sequence still ends on ``edge``."""
    rates = cm.rates
    q0 = int(np.argmin(np.abs(rates - seq[k])))

    def works(q):
        b = b0
        for j, td in enumerate(seq):
            qq = q if j == k else int(np.argmin(np.abs(rates - td)))
            b = cm.successors(b)[qq]
            if b[cm.FAIL]:
                return False
        return cm.edges_of(b) == [edge]

    lo = q0
    while lo - 1 >= 0 and works(lo - 1):
        lo -= 1
    hi = q0
    while hi + 1 < len(rates) and works(hi + 1):
        hi += 1
    return float(rates[lo]), float(rates[hi])


def design_schedule(part: ThrowPart, edge: int, **options: Any) -> ScheduleDesign | None:
    """:func:`search_schedule`'s design only (None where none works in the bounds); same keyword options."""
    return search_schedule(part, edge, **options)[0]


GATHER_STEP = math.radians(10.0)  # rad/s: the gather rate steps down by this until no state runs off the arm


def search_schedule(
    part: ThrowPart,
    edge: int,
    *,
    theta_dot_range: tuple[float, float] = DEFAULT_THETA_DOT_RANGE,
    h_range: tuple[float, float] = DEFAULT_H_RANGE_M,
    g: float = -2.2,
    mu: float = 1.0,
    n_r: int = 40,
    noise_m: float = ROBUST_NOISE_M,
    copies: int = 2,
    verify_r: int = 100,
    r_top: float = ARM_REACH_M,
    slow_rates: tuple[float, ...] = SLOW_RATES,
    belief_search: bool = True,
    belief_expansions: int = BELIEF_EXPANSIONS,
) -> tuple[ScheduleDesign | None, list[dict[str, Any]]]:
    """Search a rate schedule (see the comment above) that ends every initial state on ``edge``.

    Offsets tried: -5 mm and -2.5 mm (clipped into ``h_range`` and above -d_min: Prop. 4.3 wants
    0 > h > -d_min; h is the catch surface's place, fixed for a design: ``models/1jag`` builds it into
    the scene); slow rates: ``slow_rates`` inside ``theta_dot_range`` whose R_max stays on the arm.
    The gather rate is the fastest rate in bounds, stepped down by 10 deg/s while a gather throw sends
    a state off the arm.  Where every greedy funnel fails, a best-first search over beliefs
    (:func:`_belief_funnel`) looks for the funnel instead, once per offset from its first stalled
    prefix (it costs a cell map of ~0.3 M throws).  The first schedule that works is verified on a
    ``verify_r``-radii grid, exact and with +-``noise_m`` random landing errors; it is accepted only
    if all of that grid ends on the edge.  Returns ``(design or None, attempts)``: one record per
    attempt, saying where and why it stopped (``stage``, ``why``).
    """
    part.check_edge(edge)
    hs = sorted({float(np.clip(x, h_range[0], min(h_range[1], -1e-4))) for x in (-0.005, -0.0025)})
    hs = [h for h in hs if h + part.d_min > 0.5e-3 and h < 0]
    attempts: list[dict[str, Any]] = []
    if not hs:
        attempts.append({"stage": "bounds", "why": f"no offset in h {h_range} with -d_min {-part.d_min:.4f} m < h < 0"})
    stalled: dict[float, dict[str, Any]] = {}
    for h in hs:
        gathers = list(np.arange(float(theta_dot_range[1]), float(theta_dot_range[0]) + 1e-9, -GATHER_STEP))
        for td_slow in slow_rates:
            if not theta_dot_range[0] <= td_slow < theta_dot_range[1]:
                continue
            try:
                ranges = edge_ranges(part, ThrowSettings(h=h, theta_dot=td_slow, g=g, mu=mu), n=100)
            except ValueError:
                continue
            r_max = max((er.r_max for er in ranges.values() if math.isfinite(er.r_max)), default=math.inf)
            if not r_max < r_top:  # the slow cycle would run off the arm
                attempts.append(
                    {"h": h, "slow_theta_dot": td_slow, "stage": "bounds", "why": f"R_max {r_max:.3f} m beyond the arm"}
                )
                continue
            sched, rec = None, {}
            while gathers and gathers[0] > td_slow:
                sched, rec = _try_schedule(
                    part, edge, h, gathers[0], td_slow, theta_dot_range, g, mu, n_r, noise_m, copies, r_top
                )
                attempts.append({k: v for k, v in rec.items() if k != "prefix"})
                if rec["stage"] != "gather":
                    break
                gathers.pop(0)  # this gather rate throws a state off the arm: a slower one
            if sched is None and rec.get("stage") in ("funnel", "flip_order") and h not in stalled:
                stalled[h] = rec
            if sched is not None:
                design = _accept(part, edge, sched, g, mu, noise_m, verify_r, r_top, attempts, td_slow)
                if design is not None:
                    return design, attempts
    # every greedy funnel failed: the belief search, once per offset, from its first stalled prefix
    for h, rec in stalled.items() if belief_search else ():
        funnel, brec = _belief_funnel(
            part, edge, h, rec["prefix"], theta_dot_range, g, mu, noise_m, r_top, belief_expansions
        )
        brec.update(gather_theta_dot=rec["gather_theta_dot"], slow_theta_dot=rec["slow_theta_dot"])
        attempts.append(brec)
        if funnel is not None:
            sched = Schedule(h, tuple(rec["prefix"]) + funnel)
            design = _accept(part, edge, sched, g, mu, noise_m, verify_r, r_top, attempts, rec["slow_theta_dot"])
            if design is not None:
                return design, attempts
    return None, attempts


def _accept(part, edge, sched, g, mu, noise_m, verify_r, r_top, attempts, td_slow) -> ScheduleDesign | None:
    """The verified design if all of the verification grid (exact and noisy) ends on ``edge``, else a record."""
    design = _verify(part, edge, sched, g, mu, noise_m, verify_r, r_top)
    if design.converged_fraction == 1.0 and design.robust_fraction == 1.0:
        return design
    attempts.append(
        {
            "h": sched.h,
            "slow_theta_dot": td_slow,
            "stage": "verification",
            "why": f"the schedule ends {100 * design.converged_fraction:.1f} % (exact) / "
            f"{100 * design.robust_fraction:.1f} % (+-{1000 * noise_m:.1f} mm) of the {verify_r}-radii "
            f"grid on edge {edge}",
        }
    )
    return None


def _verify(part, edge, best: Schedule, g, mu, noise_m, verify_r, r_top) -> ScheduleDesign:
    e0, r0 = domain_grid(part, best.h, mu, verify_r, r_top)
    rates = best.rates()
    nominal = run_schedule(part, e0, r0, best.h, rates, g=g, mu=mu, r_top=r_top)[0][-1]
    robust = np.concatenate(
        [
            run_schedule(part, e0, r0, best.h, rates, g=g, mu=mu, noise_m=noise_m, seed=100 + k, r_top=r_top)[0][-1]
            for k in range(2)
        ]
    )
    scale_frac = {
        sc: float(np.mean(run_schedule(part, e0, r0, best.h, sc * rates, g=g, mu=mu, r_top=r_top)[0][-1] == edge))
        for sc in (0.99, 0.974)
    }
    margins = [
        min(p.theta_dot_start - p.window[0], p.window[1] - p.theta_dot_start) / p.theta_dot_start
        for p in best.phases
        if p.window is not None
    ]
    return ScheduleDesign(
        best,
        best.throws,
        float(np.mean(nominal == edge)),
        float(np.mean(robust == edge)),
        float(min(margins)) if margins else math.inf,
        scale_frac,
        noise_m,
    )
