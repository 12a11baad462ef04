"""Set-valued throw maps for sensorless design: what a throw does to a *set* of part states.

A release-rate schedule is open-loop, so the design must hold for every state the part may be in:
a *belief*, a set of states (i, R).  Two representations, both built on the analytic map
(:func:`feedsim.throw.throwmap.throw_map`, used as it is):

- **intervals** (:func:`propagate_intervals`): per edge, a union of R intervals, thrown with the exact
  map.  Each interval is sampled every ``delta_m``; two neighbouring samples that land on the same edge
  with the same net rotation (the same branch of the map) are joined by the segment between their
  landings, so the image is the union of those segments.  Used for the long fixed-rate phases
  (gather, ramp, hold), where a cell abstraction would hold slow jogs (steps of 0.05-0.2 mm near
  R_min) in place.
- **cells** (:class:`CellMap`): the domain cut into cells of ``cell_m`` per stable edge; the image of a
  cell under rate theta_dot is every cell within ``noise_m`` of the landings of its samples (joined per
  branch as above), plus the failure cell where any sample's throw is undefined or lands beyond the
  arm's reach.  One sparse matrix per rate; the successors of a belief under every rate at once are
  one sparse product.  Used for the short funnel search (:func:`funnel_search`), where the landing
  error (+-``noise_m`` after every throw, adversarial) matters.

Units: m, rad/s.  Cells are indexed edge by edge (stable edges only), then by R; index ``N`` is the
failure cell.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from feedsim.throw.part import ThrowPart
from feedsim.throw.throwmap import ARM_REACH_M, GRID_MARGIN_M, ThrowSettings, r_min_all, throw_map


def _key(res, ok: np.ndarray) -> np.ndarray:
    """Branch of the map per sample: landing edge and net rotation (-1 where the throw fails)."""
    return np.where(ok, res.edge1 * 1000 + np.round(res.rotation_rad * 100).astype(int), -1)


def _segments(
    part: ThrowPart, src: np.ndarray, e: np.ndarray, r: np.ndarray, s: ThrowSettings, rmin: np.ndarray, r_top: float
) -> tuple[np.ndarray, ...]:
    """Throw the sorted samples ``(e, r)`` (grouped by source ``src``) and return their image segments.

    Two neighbouring samples of one source on the same branch are joined by the segment between their
    landings.  Where the branch changes between neighbours, the boundary is bisected (12 halvings) and
    each side's segment reaches the landing of the last state found on its side: near R_flip the
    landing moves fast with R (slopes of 2-3), so joining only at the samples would miss states.
    Returns ``(source, edge1, lo, hi, ok)`` per segment; ``ok`` False for a failed sample.
    """
    res = throw_map(part, e, r, s, r_min=rmin)
    ok = res.valid & (res.r1_m <= r_top)
    key = _key(res, ok)
    r1 = np.where(ok, res.r1_m, 0.0)
    nb = src[1:] == src[:-1]
    same = nb & (key[1:] == key[:-1]) & ok[1:] & ok[:-1]
    out_s = [src, src[:-1][same]]
    out_e = [res.edge1, res.edge1[:-1][same]]
    out_lo = [r1, np.minimum(r1[:-1], r1[1:])[same]]
    out_hi = [r1, np.maximum(r1[:-1], r1[1:])[same]]
    out_ok = [ok, np.ones(int(same.sum()), dtype=bool)]
    cut = np.flatnonzero(nb & ~same & ok[1:] & ok[:-1])
    if cut.size:
        a, b = r[cut].copy(), r[cut + 1].copy()
        ka, kb = key[cut], key[cut + 1]
        ra, rb = r1[cut].copy(), r1[cut + 1].copy()
        ec = e[cut]
        for _ in range(12):
            mid = 0.5 * (a + b)
            m = throw_map(part, ec, mid, s, r_min=rmin)
            mok = m.valid & (m.r1_m <= r_top)
            km = _key(m, mok)
            left, right = km == ka, km == kb
            a, ra = np.where(left, mid, a), np.where(left, m.r1_m, ra)
            b, rb = np.where(right, mid, b), np.where(right, m.r1_m, rb)
            if not np.all(left | right):  # a third branch (or a failure) in between: keep it as a failure
                third = ~(left | right)
                out_s.append(src[cut][third])
                out_e.append(np.where(mok, m.edge1, -1)[third])
                out_lo.append(np.where(mok, m.r1_m, 0.0)[third])
                out_hi.append(np.where(mok, m.r1_m, 0.0)[third])
                out_ok.append(mok[third])
                b = np.where(third, mid, b)  # follow the near side; the third branch is added as a point
        for side_r, base in ((ra, cut), (rb, cut + 1)):
            out_s.append(src[base])
            out_e.append(res.edge1[base])
            out_lo.append(np.minimum(side_r, r1[base]))
            out_hi.append(np.maximum(side_r, r1[base]))
            out_ok.append(np.ones(len(base), dtype=bool))
    return (
        np.concatenate(out_s),
        np.concatenate(out_e),
        np.concatenate(out_lo),
        np.concatenate(out_hi),
        np.concatenate(out_ok),
    )


def _merge(e: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Union of intervals per edge, sorted: ``(edge, lo, hi)``."""
    oe, olo, ohi = [], [], []
    for k in np.unique(e):
        m = e == k
        order = np.argsort(lo[m])
        a, b = lo[m][order], hi[m][order]
        ca, cb = a[0], b[0]
        for x, y in zip(a[1:], b[1:], strict=True):
            if x <= cb:
                cb = max(cb, y)
            else:
                oe.append(k), olo.append(ca), ohi.append(cb)
                ca, cb = x, y
        oe.append(k), olo.append(ca), ohi.append(cb)
    return np.array(oe, dtype=int), np.array(olo), np.array(ohi)


def propagate_intervals(
    part: ThrowPart,
    edges: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    h: float,
    rates: np.ndarray,
    *,
    g: float = -2.2,
    mu: float = 1.0,
    r_top: float = ARM_REACH_M,
    delta_m: float = 0.0005,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Throw the belief ``(edges, lo, hi)`` (``(K,)`` each, m) once per entry of ``rates`` (rad/s).

    Exact map, no landing error.  Returns the final belief, or None where any state's throw is
    undefined or lands beyond ``r_top`` (off the arm).
    """
    rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
    e, a, b = np.asarray(edges, dtype=int), np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    for td in rates:
        ns = np.maximum(2, np.ceil((b - a) / delta_m).astype(int) + 1)
        src = np.repeat(np.arange(len(e)), ns)
        r = np.concatenate([np.linspace(x, y, n) for x, y, n in zip(a, b, ns, strict=True)])
        st = ThrowSettings(h=h, theta_dot=float(td), g=g, mu=mu)
        _, e1, l1, h1, ok = _segments(part, src, e[src], r, st, rmin, r_top)
        if not np.all(ok):
            return None
        e, a, b = _merge(e1, l1, h1)
    return e, a, b


class CellMap:
    """The set-valued throw map on cells for a grid of release rates (see the module docstring).

    Args:
        part, h, g, mu: the arm; ``rates`` ``(Q,)`` rad/s; ``cell_m`` cell width (m); ``samples``
            samples per cell (both ends included); ``noise_m`` landing error bound per throw (m);
            ``r_top`` the arm's reach (m): cells span R_min + 5 mm .. ``r_top`` per stable edge.
    """

    def __init__(
        self,
        part: ThrowPart,
        h: float,
        rates: np.ndarray,
        *,
        cell_m: float = 0.002,
        samples: int = 3,
        noise_m: float = 0.002,
        r_top: float = ARM_REACH_M,
        g: float = -2.2,
        mu: float = 1.0,
    ) -> None:
        self.part, self.h, self.rates, self.cell_m, self.noise_m = (
            part,
            h,
            np.asarray(rates, dtype=float),
            cell_m,
            noise_m,
        )
        self.rmin = r_min_all(part, ThrowSettings(h=h, mu=mu))
        m = part.n_edges
        self.lo_e = np.array([self.rmin[i] + GRID_MARGIN_M if part.stable[i] else 0.0 for i in range(m)])
        self.nc = np.array(
            [max(1, math.ceil((r_top - self.lo_e[i]) / cell_m)) if part.stable[i] else 0 for i in range(m)]
        )
        self.st = np.concatenate([[0], np.cumsum(self.nc)[:-1]]).astype(int)
        self.N = int(self.nc.sum())
        self.FAIL = self.N
        self.cell_edge = np.repeat(np.arange(m), self.nc)
        self.cell_lo = np.concatenate([self.lo_e[i] + cell_m * np.arange(self.nc[i]) for i in range(m)])
        n1, nq = self.N + 1, len(self.rates)
        fr = np.linspace(0.0, 1.0, samples)
        src = np.repeat(np.arange(self.N), samples)
        r = np.minimum((self.cell_lo[:, None] + cell_m * fr[None, :]).ravel(), r_top)
        e = self.cell_edge[src]
        rows, cols = [np.full(nq, self.FAIL)], [np.arange(nq) * n1 + self.FAIL]  # failure is absorbing
        for q, td in enumerate(self.rates):
            st = ThrowSettings(h=h, theta_dot=float(td), g=g, mu=mu)
            s, e1, l1, h1, ok = _segments(part, src, e, r, st, self.rmin, r_top)
            rows.append(s[~ok])
            cols.append(np.full(int((~ok).sum()), q * n1 + self.FAIL))
            s, e1, l1, h1 = s[ok], e1[ok], l1[ok], h1[ok]
            c0, c1 = self.cell_of(e1, l1 - noise_m), self.cell_of(e1, h1 + noise_m)
            cnt = c1 - c0 + 1
            rows.append(np.repeat(s, cnt))
            cols.append(q * n1 + np.repeat(c0, cnt) + (np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)))
        rr, cc = np.concatenate(rows), np.concatenate(cols)
        self.big = sp.csr_matrix((np.ones(len(rr), np.float32), (rr, cc)), shape=(n1, nq * n1))
        self.big.sum_duplicates()
        self.throws_evaluated = int(len(r) * nq)

    def cell_of(self, e: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Cell index of each (edge, R), R clipped into the edge's cells."""
        k = np.floor((r - self.lo_e[e]) / self.cell_m).astype(int)
        return self.st[e] + np.clip(k, 0, self.nc[e] - 1)

    def from_intervals(self, e: np.ndarray, lo: np.ndarray, hi: np.ndarray, pad_m: float = 0.0) -> np.ndarray:
        """``(N+1,)`` bool belief covering the intervals, each widened by ``pad_m``."""
        b = np.zeros(self.N + 1, dtype=bool)
        c0 = self.cell_of(np.asarray(e, dtype=int), np.asarray(lo) - pad_m)
        c1 = self.cell_of(np.asarray(e, dtype=int), np.asarray(hi) + pad_m)
        for x, y in zip(c0, c1, strict=True):
            b[x : y + 1] = True
        return b

    def successors(self, b: np.ndarray) -> np.ndarray:
        """``(Q, N+1)`` bool: the belief after one throw at each rate."""
        v = sp.csr_matrix(b.astype(np.float32)[None, :])
        return (v @ self.big).toarray().reshape(len(self.rates), self.N + 1) > 0

    def edges_of(self, b: np.ndarray) -> list[int]:
        return sorted(set(self.cell_edge[b[: self.N]].tolist()))

    def intervals(self, b: np.ndarray) -> list[tuple[int, float, float]]:
        """The belief as ``[(edge, lo, hi)]`` runs of cells, m."""
        out = []
        idx = np.flatnonzero(b[: self.N])
        if idx.size == 0:
            return out
        cut = np.flatnonzero((np.diff(idx) > 1) | (np.diff(self.cell_edge[idx]) != 0)) + 1
        for run in np.split(idx, cut):
            out.append(
                (int(self.cell_edge[run[0]]), float(self.cell_lo[run[0]]), float(self.cell_lo[run[-1]] + self.cell_m))
            )
        return out

    def distances(self, target: int, iters: int = 60) -> tuple[np.ndarray, np.ndarray]:
        """Throws each single cell needs, at least, to be on ``target`` for sure (``d`` ``(N+1,)``, 10**6:
        never), and ``mx`` ``(N+1, Q)``: the largest ``d`` among each cell's successors per rate."""
        big = 10**6
        n1, nq = self.N + 1, len(self.rates)
        coo = self.big.tocoo()
        q, dst, src = coo.col // n1, coo.col % n1, coo.row
        d = np.full(n1, big, dtype=np.int64)
        d[: self.N][self.cell_edge == target] = 0
        for _ in range(iters):
            mx = np.full((n1, nq), -1, dtype=np.int64)
            np.maximum.at(mx, (src, q), d[dst])
            new = np.minimum(d, np.where(mx >= big, big, mx + 1).min(axis=1))
            new[self.FAIL] = big
            if np.array_equal(new, d):
                break
            d = new
        mx = np.full((n1, nq), -1, dtype=np.int64)
        np.maximum.at(mx, (src, q), d[dst])
        return d, mx


@dataclass(frozen=True)
class SearchResult:
    """A funnel search's answer: ``rates`` (rad/s, one per throw) or None; ``expansions`` beliefs
    expanded; ``best`` the closest belief reached as ``[(edge, lo, hi)]`` with its score
    ``(throws-to-go lower bound, cells a single next throw cannot bring closer, ...)``."""

    rates: tuple[float, ...] | None
    expansions: int
    best: list[tuple[int, float, float]]
    best_score: tuple[int, ...]
    best_rates: tuple[float, ...]


def funnel_search(cm: CellMap, b0: np.ndarray, target: int, *, max_expansions: int = 1500) -> SearchResult:
    """Best-first search for a rate sequence taking belief ``b0`` wholly onto edge ``target``.

    Two stages: first onto any single edge X (score: the smallest over X of ``(D_X, miss_X, sum d_X,
    cells)``, where ``D_X`` is the largest single-cell distance to X in the belief and ``miss_X`` the
    fewest cells that one throw cannot bring within ``D_X - 1`` of X), then onto ``target`` with the
    same score for X = target.  Beliefs touching the failure cell are dropped; beliefs are deduplicated.
    """
    tables = {x: cm.distances(x) for x in cm.part.stable_edges}

    def score_x(s: np.ndarray, x: int) -> tuple[int, ...]:
        d, mx = tables[x]
        dd = np.minimum(d[s], 99)
        big_d = int(dd.max())
        miss = int((mx[s] > big_d - 1).sum(axis=0).min()) if big_d > 0 else 0
        return (big_d, miss, int(dd.sum()), int(s.sum()))

    def run(b: np.ndarray, score, goal, budget: int):
        heap = [(score(b), 0, b, ())]
        seen = {b.tobytes()}
        n, best, count = 0, None, 0
        while heap and n < budget:
            sc, _, bb, seq = heapq.heappop(heap)
            n += 1
            if best is None or sc < best[0]:
                best = (sc, bb, seq)
            succ = cm.successors(bb)
            for k in np.flatnonzero(~succ[:, cm.FAIL]):
                s = succ[k]
                key = s.tobytes()
                if key in seen:
                    continue
                seen.add(key)
                if goal(s):
                    return (s, seq + (int(k),)), n, best
                count += 1
                heapq.heappush(heap, (score(s), count, s, seq + (int(k),)))
        return None, n, best

    def single(s):
        return len(cm.edges_of(s)) == 1

    def on_target(s):
        return cm.edges_of(s) == [target]

    if on_target(b0):
        return SearchResult((), 0, cm.intervals(b0), (0,), ())
    found, n1, best = run(b0, lambda s: min(score_x(s, x) for x in cm.part.stable_edges), single, max_expansions)
    if found is None:
        return SearchResult(None, n1, cm.intervals(best[1]), best[0], tuple(cm.rates[list(best[2])]))
    b1, seq1 = found
    if on_target(b1):
        return SearchResult(tuple(float(cm.rates[k]) for k in seq1), n1, cm.intervals(b1), (0,), ())
    found2, n2, best2 = run(b1, lambda s: score_x(s, target), on_target, max_expansions)
    if found2 is None:
        seq = seq1 + best2[2]
        return SearchResult(None, n1 + n2, cm.intervals(best2[1]), best2[0], tuple(cm.rates[list(seq)]))
    return SearchResult(tuple(float(cm.rates[k]) for k in seq1 + found2[1]), n1 + n2, cm.intervals(found2[0]), (0,), ())
