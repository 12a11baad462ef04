"""Event angles: the orientations at which the bisector passes a vertex of the part.

Between consecutive events the set of vertices left of the bisector is fixed, so the moment
function is one closed-form (rational) branch there (Appendix B): root finding inside an
event interval never straddles a change of combinatorics.

For vertex v the signed gap ``g_v(theta) = x_v(theta) - offset(theta)`` vanishes at its
events.  ``g_v`` is continuous and Lipschitz with constant ``2 R`` (R = part radius about the
centre of area), because ``dx_v/dtheta = -y_v`` and ``d offset/dtheta = -J/L`` (the mean y of
the chord) are both bounded by R; its slope ``g_v' = -y_v + J/L`` is exact at every node.

A uniform grid of cells is examined per vertex: a sign change is an event, refined by
safeguarded Newton to ~1e-14 rad.  A cell without one can still hide two events (the bisector
passes the vertex and comes back) only if ``|g(a)| + |g(b)| <= 2 R (b - a)`` (rigorous, from
the Lipschitz bound) and g heads towards zero at an end (``sign(g) g' < 0`` at a, or ``> 0``
at b; this part is a heuristic: it misses a dip whose end slopes both point away from zero,
which needs g' to change sign twice within the cell).  Such cells are halved until they show a
sign change or shrink below ``min_width``: then the bisector only touches the vertex and the
combinatorics do not change.
"""

from __future__ import annotations

import numpy as np

from feedsim.chladni.bisector import bisector_state
from feedsim.chladni.geometry import PartEdges, rotate_xy


def _gaps(edges: PartEdges, thetas: np.ndarray, guess: np.ndarray | None = None):
    """Gaps g ``(m, V)`` (m), their slopes ``(m, V)`` (m/rad) and the bisector offsets ``(m,)``."""
    st = bisector_state(edges, thetas, guess=guess)
    xv, yv = rotate_xy(edges.vertices, thetas)
    return xv - st.offset[:, None], -yv + st.chord_mean_y[:, None], st.offset


def event_angles(
    edges: PartEdges,
    lo: float = 0.0,
    hi: float = np.pi,
    *,
    cells: int | None = None,
    min_width: float = 1e-12,
    xtol: float = 1e-13,
) -> np.ndarray:
    """Sorted event angles (rad) in ``[lo, hi]`` where the bisector passes a vertex.

    Args:
        edges: the part (see :func:`feedsim.chladni.geometry.part_edges`).
        lo, hi: angular range, rad.
        cells: initial uniform cells (default ``max(64, 2 V)``).
        min_width: cells narrower than this with no sign change are tangencies (no event), rad.
        xtol: event accuracy, rad.

    Returns:
        ``(n_events,)`` angles, duplicates within ``xtol`` merged.
    """
    nv = edges.n_vertices
    ncell = cells if cells is not None else max(64, 2 * nv)
    lip = 2.0 * edges.radius * (1.0 + 1e-9)
    zero = 1e-15 * edges.radius
    nodes = np.linspace(lo, hi, ncell + 1)
    g, dg, off = _gaps(edges, nodes)
    a, b = nodes[:-1], nodes[1:]
    ga, gb = g[:-1], g[1:]
    da, db = dg[:-1], dg[1:]
    oa, ob = off[:-1], off[1:]
    brackets = []  # (a, b, vertex, g(a), g(b), offset(a), offset(b))
    exact = [nodes[np.any(np.abs(g) <= zero, axis=1)]]
    while a.size:
        za, zb = np.abs(ga) <= zero, np.abs(gb) <= zero
        change = (ga * gb < 0) & ~za & ~zb
        ci, vi = np.nonzero(change)
        if ci.size:
            brackets.append((a[ci], b[ci], vi, ga[ci, vi], gb[ci, vi], oa[ci], ob[ci], da[ci, vi], db[ci, vi]))
        width = (b - a)[:, None]
        near = np.abs(ga) + np.abs(gb) <= lip * width
        # g can only dip to zero and back if it heads towards zero at a or comes from zero at b
        dips = (np.sign(ga) * da < 0) | (np.sign(gb) * db > 0)
        suspect = ~change & ~za & ~zb & near & dips
        split = np.any(suspect, axis=1) & (b - a > min_width)
        if not split.any():
            break
        a, b, ga, gb, da, db = a[split], b[split], ga[split], gb[split], da[split], db[split]
        oa, ob = oa[split], ob[split]
        mid = 0.5 * (a + b)
        gm, dm, om = _gaps(edges, mid, guess=0.5 * (oa + ob))
        exact.append(mid[np.any(np.abs(gm) <= zero, axis=1)])
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        ga, gb = np.concatenate([ga, gm]), np.concatenate([gm, gb])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
        oa, ob = np.concatenate([oa, om]), np.concatenate([om, ob])
    roots = [np.concatenate(exact)]
    if brackets:
        ba = np.concatenate([x[0] for x in brackets])
        bb = np.concatenate([x[1] for x in brackets])
        bv = np.concatenate([x[2] for x in brackets])
        g_lo = np.concatenate([x[3] for x in brackets])
        g_hi = np.concatenate([x[4] for x in brackets])
        o_lo = np.concatenate([x[5] for x in brackets])
        o_hi = np.concatenate([x[6] for x in brackets])
        d_lo = np.concatenate([x[7] for x in brackets])
        d_hi = np.concatenate([x[8] for x in brackets])
        start = _hermite_root(ba, bb, g_lo, g_hi, d_lo, d_hi)
        roots.append(_refine(edges, ba, bb, bv, g_lo, g_hi, o_lo, o_hi, xtol, start=start))
    out = np.sort(np.concatenate(roots))
    if out.size:
        keep = np.concatenate([[True], np.diff(out) > max(xtol, 1e-12)])
        out = out[keep]
    return out


def _hermite_root(a, b, ga, gb, da, db, iters: int = 8) -> np.ndarray:
    """Root in each ``[a, b]`` of the cubic Hermite interpolant of (g, g') at the ends (rad).

    Newton on the cubic from the secant root, kept inside the cell; no evaluation of g.
    """
    h = b - a
    s = np.clip(ga / (ga - gb), 0.0, 1.0)
    for _ in range(iters):
        p = (2 * s**3 - 3 * s**2 + 1) * ga + (s**3 - 2 * s**2 + s) * h * da + (-2 * s**3 + 3 * s**2) * gb
        p = p + (s**3 - s**2) * h * db
        dp = (6 * s**2 - 6 * s) * ga + (3 * s**2 - 4 * s + 1) * h * da + (-6 * s**2 + 6 * s) * gb
        dp = dp + (3 * s**2 - 2 * s) * h * db
        s = np.clip(s - np.divide(p, dp, out=np.zeros_like(p), where=dp != 0), 0.0, 1.0)
    return a + s * h


def _refine(edges, lo, hi, vert, g_lo, g_hi, o_lo, o_hi, xtol, *, start=None, max_iter: int = 80) -> np.ndarray:
    """Safeguarded Newton on g_v in each bracket ``[lo, hi]`` (g changes sign inside).

    Starts from ``start`` (default the secant root); the bisector offsets at the bracket ends
    seed the offset solve.
    """
    lo, hi = lo.copy(), hi.copy()
    sign_lo = np.sign(g_lo)
    frac = np.clip(g_lo / (g_lo - g_hi), 0.0, 1.0)
    x = lo + frac * (hi - lo) if start is None else np.clip(start, lo, hi)
    frac = (x - lo) / np.where(hi > lo, hi - lo, 1.0)
    guess = o_lo + frac * (o_hi - o_lo)
    gtol = 1e-16 * edges.radius
    active = np.ones(lo.shape, dtype=bool)
    rows = np.arange(lo.size)
    for _ in range(max_iter):
        idx = rows[active]
        if not idx.size:
            break
        g, dg, off = _gaps(edges, x[idx], guess=guess[idx])
        guess[idx] = off
        gv = g[np.arange(idx.size), vert[idx]]
        dgv = dg[np.arange(idx.size), vert[idx]]
        same = np.sign(gv) == sign_lo[idx]
        lo[idx] = np.where(same, x[idx], lo[idx])
        hi[idx] = np.where(same, hi[idx], x[idx])
        newton = x[idx] - np.divide(gv, dgv, out=np.full_like(gv, np.nan), where=dgv != 0)
        ok = np.isfinite(newton) & (newton > lo[idx]) & (newton < hi[idx])
        new = np.where(ok, newton, 0.5 * (lo[idx] + hi[idx]))
        new = np.where(np.abs(gv) <= gtol, x[idx], new)
        # a Newton step below 1e-9 rad leaves an error of order step^2 * |g"/g'| << xtol
        done = (np.abs(new - x[idx]) <= xtol) | (hi[idx] - lo[idx] <= xtol) | (np.abs(gv) <= gtol)
        done |= ok & (np.abs(new - x[idx]) <= 1e-9)
        x[idx] = new
        active[idx[done]] = False
    return x
