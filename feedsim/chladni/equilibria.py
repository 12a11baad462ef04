"""Orientation equilibria of a part in a unit squeeze field (Definitions 1-3, Lemma 6).

Algorithm: the event angles (:mod:`feedsim.chladni.events`) cut ``[0, pi)`` into intervals on
which the moment M(theta) is one smooth closed-form branch; each interval is further cut into
cells no wider than ``max_cell``.  With M and its exact slope at both ends of a cell:

- a sign change with slopes agreeing in sign is a single root, refined by safeguarded Newton
  to ``xtol`` (1e-13 rad by default);
- otherwise the cubic Hermite interpolant of the cell is examined: if it has a root in the
  cell, or the cell is non-monotone with an interpolated extremum close to zero, the cell is
  halved (down to ``min_width``), which separates close root pairs that any fixed grid would
  miss;
- an end value with |M| <= ``zero_tol`` is a root at that node;
- a root whose exact slope is far below its cell's secant slope may hide a close pair beside
  it (a pitchfork): the local Taylor cubic predicts where, new nodes go there and the cells
  are scanned again.

Stability by Lemma 6 from the sign of M just either side of each root (stable: + then -).
The field is symmetric under rotation by pi, so roots on ``[0, pi)`` are repeated at +pi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from feedsim.chladni.bisector import bisector_state
from feedsim.chladni.events import event_angles
from feedsim.chladni.geometry import PartEdges, part_edges
from feedsim.planar import PlanarPart

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Equilibria:
    """Orientation equilibria over ``[0, 2 pi)``, sorted.

    Attributes:
        stable, unstable: ``(n,)`` orientations theta, rad.
        stable_offset, unstable_offset: ``(n,)`` x of the centre of area relative to the squeeze
            line in each equilibrium, m (the relaxed-2PHASE pairs of section 5.4).
        stable_slope, unstable_slope: dM/dtheta at each equilibrium, m^3/rad.
        events: event angles used on ``[0, pi]``, rad.
        degenerate: orientations where M was seen to touch zero without changing sign
            (semi-stable; unstable by Lemma 6), rad.  Not included in ``stable`` or
            ``unstable``: at double precision such a touch cannot be told from a near miss.
    """

    stable: np.ndarray
    unstable: np.ndarray
    stable_offset: np.ndarray
    unstable_offset: np.ndarray
    stable_slope: np.ndarray
    unstable_slope: np.ndarray
    events: np.ndarray = field(default_factory=lambda: np.zeros(0))
    degenerate: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def all(self) -> np.ndarray:
        """All equilibria (stable and unstable), sorted, rad."""
        return np.sort(np.concatenate([self.stable, self.unstable]))


def _hermite_suspect(a, b, ma, mb, da, db):
    """Whether the cubic Hermite interpolant on each cell may reach zero (see module doc)."""
    h = b - a
    # p(s) = ma h00 + h da h10 + mb h01 + h db h11, s in [0, 1]; sample it densely (cheap, cubic)
    s = np.linspace(0.0, 1.0, 17)[None, :]
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    p = ma[:, None] * h00 + (h * da)[:, None] * h10 + mb[:, None] * h01 + (h * db)[:, None] * h11
    sa = np.sign(ma)[:, None]
    crosses = np.any(p * sa <= 0, axis=1)
    nonmono = (da * db < 0) | (np.sign(da) != np.sign(mb - ma)) | (np.sign(db) != np.sign(mb - ma))
    near = np.min(np.abs(p), axis=1) < 0.25 * np.minimum(np.abs(ma), np.abs(mb))
    return crosses | (nonmono & near)


def _newton(edges, lo, hi, mlo, xtol, max_iter=80):
    """Safeguarded Newton on M in brackets ``[lo, hi]`` with a sign change.

    Returns ``(roots, slopes)``: the roots (rad) and dM/dtheta there (m^3/rad).
    """
    lo, hi = lo.copy(), hi.copy()
    slo = np.sign(mlo)
    x = 0.5 * (lo + hi)
    slope = np.zeros_like(x)
    mtol = 1e-16 * edges.area * edges.radius
    active = np.ones(lo.shape, dtype=bool)
    for _ in range(max_iter):
        idx = np.nonzero(active)[0]
        if not idx.size:
            break
        st = bisector_state(edges, x[idx])
        m, d = st.moment, st.slope
        slope[idx] = d
        same = np.sign(m) == slo[idx]
        lo[idx] = np.where(same, x[idx], lo[idx])
        hi[idx] = np.where(same, hi[idx], x[idx])
        newton = x[idx] - np.divide(m, d, out=np.full_like(m, np.nan), where=d != 0)
        ok = np.isfinite(newton) & (newton > lo[idx]) & (newton < hi[idx])
        new = np.where(ok, newton, 0.5 * (lo[idx] + hi[idx]))
        small = np.abs(m) <= mtol
        new = np.where(small, x[idx], new)
        done = (np.abs(new - x[idx]) <= xtol) | (hi[idx] - lo[idx] <= xtol) | small
        x[idx] = new
        active[idx[done]] = False
    return x, slope


def _scan_cells(edges, a, b, ma, mb, da, db, *, ztol, min_width, xtol):
    """Roots of M in the cells ``[a, b]`` (all ``(c,)``) with end values and slopes given.

    Returns ``(roots, tangents, found)``: lists of root arrays and touch points (rad), and
    ``found = (root, lo, hi, M(lo), M(hi), slope)`` arrays of every Newton root.
    """
    roots, tangent = [], []
    brackets_lo, brackets_hi, brackets_m, brackets_mb = [], [], [], []
    # a cell with a root at an end is still searched: move that end inwards by 1e-3 of the cell
    za, zb = np.abs(ma) <= ztol, np.abs(mb) <= ztol
    nudge = (za | zb) & (b - a > 1e3 * min_width)
    if nudge.any():
        a, b = a.copy(), b.copy()
        ma, mb, da, db = ma.copy(), mb.copy(), da.copy(), db.copy()
        step = 1e-3 * (b - a)
        ia, ib = np.nonzero(nudge & za)[0], np.nonzero(nudge & zb)[0]
        a[ia] += step[ia]
        b[ib] -= step[ib]
        st = bisector_state(edges, np.concatenate([a[ia], b[ib]]))
        ma[ia], da[ia] = st.moment[: ia.size], st.slope[: ia.size]
        mb[ib], db[ib] = st.moment[ia.size :], st.slope[ia.size :]
    while a.size:
        za, zb = np.abs(ma) <= ztol, np.abs(mb) <= ztol
        live = ~za & ~zb
        change = live & (ma * mb < 0)
        mono = change & (np.sign(da) == np.sign(mb - ma)) & (np.sign(db) == np.sign(mb - ma))
        suspect = live & ~mono & (change | _hermite_suspect(a, b, ma, mb, da, db))
        small = suspect & (b - a <= min_width)
        # a sign change we cannot split further is still one root; a tiny cell without one is a touch
        take = mono | (small & change)
        brackets_lo.append(a[take])
        brackets_hi.append(b[take])
        brackets_m.append(ma[take])
        brackets_mb.append(mb[take])
        touch = small & ~change & (np.minimum(np.abs(ma), np.abs(mb)) <= 1e3 * ztol)
        tangent.append(0.5 * (a[touch] + b[touch]))
        split = suspect & ~small
        if not split.any():
            break
        a, b, ma, mb, da, db = a[split], b[split], ma[split], mb[split], da[split], db[split]
        mid = 0.5 * (a + b)
        sm = bisector_state(edges, mid)
        roots.append(mid[np.abs(sm.moment) <= ztol])
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        ma, mb = np.concatenate([ma, sm.moment]), np.concatenate([sm.moment, mb])
        da, db = np.concatenate([da, sm.slope]), np.concatenate([sm.slope, db])
    lo = np.concatenate(brackets_lo)
    hi = np.concatenate(brackets_hi)
    mlo = np.concatenate(brackets_m)
    mhi = np.concatenate(brackets_mb)
    r, slope = _newton(edges, lo, hi, mlo, xtol)
    roots.append(r)
    return roots, tangent, (r, lo, hi, mlo, mhi, slope)


def _hidden_pair_nodes(edges, found, *, min_width):
    """New cell nodes around roots whose slope is far below their cell's secant slope.

    Such a root may have two more roots beside it that no end value shows (a pitchfork, e.g.
    a rectangle with c just below sqrt(3/2)).  The local Taylor cubic of M at the root, with
    the second and third derivatives from central differences of the exact slope, predicts
    where they are; nodes go between and around the predictions, plus a small local grid.
    """
    r, lo, hi, mlo, mhi, slope = found
    width = hi - lo
    secant = (mhi - mlo) / np.where(width > 0, width, np.inf)
    sus = (width > 1e3 * min_width) & ((slope * secant <= 0) | (np.abs(slope) < 0.2 * np.abs(secant)))
    if not sus.any():
        return np.zeros(0)
    r, lo, hi, slope = r[sus], lo[sus], hi[sus], slope[sus]
    eta = np.minimum(1e-4, (hi - lo) / 16)
    d = bisector_state(edges, np.concatenate([r - eta, r + eta])).slope
    dm, dp = d[: r.size], d[r.size :]
    c2 = (dp - dm) / (2 * eta)  # second derivative of M
    c3 = (dp - 2 * slope + dm) / eta**2  # third derivative of M
    nodes = []
    for k in range(r.size):
        coef = [c3[k] / 6.0, c2[k] / 2.0, slope[k]]
        pred = np.roots(coef) if (coef[0] != 0 or coef[1] != 0) else np.zeros(0)
        pred = np.real(pred[np.abs(np.imag(pred)) <= 1e-12 * (np.abs(pred) + 1e-300)])
        pts = np.sort(np.concatenate([[0.0], pred]))
        cand = np.concatenate([0.5 * (pts[:-1] + pts[1:]), [1.5 * pts[0], 1.5 * pts[-1]], [-eta[k], eta[k]]])
        span = max(abs(pts[0]), abs(pts[-1]), eta[k])
        cand = r[k] + np.concatenate([cand, np.linspace(-2 * span, 2 * span, 17)])
        nodes.append(cand[(cand > lo[k]) & (cand < hi[k])])
    return np.concatenate(nodes)


def find_equilibria(
    part: PlanarPart | PartEdges,
    *,
    max_cell: float = math.pi / 64,
    min_width: float = 1e-11,
    xtol: float = 1e-13,
    zero_tol: float | None = None,
) -> Equilibria:
    """All orientation equilibria of ``part`` in the unit squeeze field with squeeze line x = 0.

    Args:
        part: the part, or its :class:`~feedsim.chladni.geometry.PartEdges`.
        max_cell: widest cell inside an event interval, rad.
        min_width: narrowest cell the close-pair search splits, rad.
        xtol: root accuracy, rad (the contract asks for 1e-9; default 1e-13).
        zero_tol: |M| (m^3) treated as zero at a cell end; default 1e-14 * area * radius (a
            few times the rounding of M).

    Returns:
        :class:`Equilibria` over ``[0, 2 pi)``.
    """
    edges = part if isinstance(part, PartEdges) else part_edges(part)
    ztol = 1e-14 * edges.area * edges.radius if zero_tol is None else zero_tol
    events = event_angles(edges, 0.0, math.pi)
    knots = np.unique(np.concatenate([[0.0, math.pi], events[(events > 0) & (events < math.pi)]]))
    pieces = [knots[:1]]
    for a, b in zip(knots[:-1], knots[1:], strict=True):
        n = max(1, math.ceil((b - a) / max_cell))
        pieces.append(np.linspace(a, b, n + 1)[1:])
    nodes = np.concatenate(pieces)
    roots, tangent = [], []
    for _ in range(4):
        st = bisector_state(edges, nodes)
        at_node = np.nonzero(np.abs(st.moment[:-1]) <= ztol)[0]
        roots.append(nodes[at_node])
        r, t, found = _scan_cells(
            edges, nodes[:-1], nodes[1:], st.moment[:-1], st.moment[1:], st.slope[:-1], st.slope[1:],
            ztol=ztol, min_width=min_width, xtol=xtol,
        )
        roots += r
        tangent += t
        # roots sitting on nodes get the same near-degenerate check, across their two cells
        before = np.maximum(at_node - 1, 0)
        after = np.minimum(at_node + 1, nodes.size - 1)
        node_found = (
            nodes[at_node], nodes[before], nodes[after], st.moment[before], st.moment[after], st.slope[at_node]
        )
        found = tuple(np.concatenate([f, g]) for f, g in zip(found, node_found, strict=True))
        extra = _hidden_pair_nodes(edges, found, min_width=min_width)
        if not extra.size:
            break
        nodes = np.unique(np.concatenate([nodes, extra]))
    half = _polish_and_merge(edges, np.concatenate(roots), ztol)
    tangent_pts = np.mod(np.concatenate(tangent), math.pi) if tangent else np.zeros(0)
    return _classify(edges, half, tangent_pts, events)


def _polish_and_merge(edges: PartEdges, roots: np.ndarray, ztol: float) -> np.ndarray:
    """Roots reduced to ``[0, pi)``: two Newton steps each (node roots are only within
    ``ztol / |M'|``), then roots closer than 1e-9 rad merged, keeping the smallest |M|."""
    x = np.mod(roots, math.pi)
    for _ in range(2):
        st = bisector_state(edges, x)
        step = np.divide(st.moment, st.slope, out=np.zeros_like(x), where=st.slope != 0)
        x = np.where(np.abs(step) < 1e-4, x - step, x)
    x = np.mod(x, math.pi)
    x = np.where(x > math.pi - 1e-12, 0.0, x)
    order = np.argsort(x)
    x = x[order]
    if x.size < 2:
        return x
    m = np.abs(bisector_state(edges, x).moment)
    keep = []
    for i in range(x.size):
        if keep and x[i] - x[keep[-1]] <= 1e-9:
            if m[i] < m[keep[-1]]:
                keep[-1] = i
            continue
        keep.append(i)
    if len(keep) > 1 and x[keep[0]] + math.pi - x[keep[-1]] <= 1e-9:
        keep.pop(0 if m[keep[0]] > m[keep[-1]] else -1)
    return x[keep]


def _classify(edges: PartEdges, half: np.ndarray, tangent: np.ndarray, events: np.ndarray) -> Equilibria:
    """Lemma 6 on roots in ``[0, pi)``, then repeat them at +pi."""
    full = np.sort(np.concatenate([half, half + math.pi]))
    full = np.mod(full, TWO_PI)
    order = np.argsort(full)
    full = full[order]
    if full.size:
        gaps = np.diff(np.concatenate([full, [full[0] + TWO_PI]]))
        room = 0.25 * np.minimum(gaps, np.roll(gaps, 1))
        noise = 1e-11 * edges.area * edges.radius
        before = np.zeros(full.size)
        after = np.zeros(full.size)
        todo = np.ones(full.size, dtype=bool)
        # widen the probe until M clears the noise (a root with dM/dtheta = 0 is flat)
        for step in (1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2):
            idx = np.nonzero(todo)[0]
            if not idx.size:
                break
            delta = np.minimum(step, room[idx])
            side = bisector_state(edges, np.concatenate([full[idx] - delta, full[idx] + delta])).moment
            before[idx], after[idx] = side[: idx.size], side[idx.size :]
            todo[idx] = (np.minimum(np.abs(before[idx]), np.abs(after[idx])) <= noise) & (delta == step)
        at = bisector_state(edges, full)
        stable = (before > 0) & (after < 0)
    else:
        stable = np.zeros(0, dtype=bool)
        at = bisector_state(edges, full)
    deg = np.zeros(0)
    if tangent.size:
        deg = np.sort(np.mod(np.concatenate([tangent, tangent + math.pi]), TWO_PI))
    return Equilibria(
        stable=full[stable],
        unstable=full[~stable],
        stable_offset=-at.offset[stable],
        unstable_offset=-at.offset[~stable],
        stable_slope=at.slope[stable],
        unstable_slope=at.slope[~stable],
        events=events,
        degenerate=deg,
    )


def dense_scan(
    edges: PartEdges, step: float, *, lo: float = 0.0, hi: float = math.pi, chunk: int = 4096
) -> tuple[np.ndarray, np.ndarray]:
    """Reference: sign changes of M on a uniform grid of ``step`` rad over ``[lo, hi)``.

    Returns ``(roots, decreasing)``: the midpoints of the sign-change cells (accuracy step / 2)
    and whether M falls through zero there (stable).  Misses root pairs closer than ``step``.
    """
    n = int(math.ceil((hi - lo) / step))
    roots, dec = [], []
    prev_t, prev_m = None, None
    for start in range(0, n + 1, chunk):
        t = lo + step * np.arange(start, min(start + chunk, n + 1))
        m = bisector_state(edges, t).moment
        if prev_m is not None:
            t = np.concatenate([[prev_t], t])
            m = np.concatenate([[prev_m], m])
        s = np.sign(m)
        idx = np.nonzero(s[:-1] * s[1:] < 0)[0]
        roots.append(0.5 * (t[idx] + t[idx + 1]))
        dec.append(m[idx] > 0)
        prev_t, prev_m = t[-1], m[-1]
    return np.concatenate(roots), np.concatenate(dec)
