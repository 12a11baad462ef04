"""Event angles: the orientations at which the bisector passes a vertex of the part.

Between consecutive events the set of vertices left of the bisector is fixed, so the moment
function is one closed-form (rational) branch there (Appendix B): root finding inside an
event interval never straddles a change of combinatorics.

For vertex v the signed gap ``g_v(theta) = x_v(theta) - offset(theta)`` vanishes at its
events.  ``g_v`` is continuous and Lipschitz with constant ``2 R`` (R = part radius about the
centre of area), because ``dx_v/dtheta = -y_v`` and ``d offset/dtheta = -J/L`` (the mean y of
the chord) are both bounded by R.  A cell ``[a, b]`` with ``|g(a)| + |g(b)| > 2 R (b - a)``
therefore holds no event of v; other cells are halved until they either show a sign change
(refined by safeguarded Newton to ~1e-14 rad) or shrink below ``min_width`` (a tangency, where
the bisector only touches the vertex and the combinatorics do not change).
"""

from __future__ import annotations

import numpy as np

from feedsim.chladni.bisector import bisector_state
from feedsim.chladni.geometry import PartEdges, rotate_xy


def _gaps(edges: PartEdges, thetas: np.ndarray, with_slope: bool = False):
    st = bisector_state(edges, thetas)
    xv, yv = rotate_xy(edges.vertices, thetas)
    g = xv - st.offset[:, None]
    if not with_slope:
        return g
    return g, -yv + st.chord_mean_y[:, None]


def event_angles(
    edges: PartEdges,
    lo: float = 0.0,
    hi: float = np.pi,
    *,
    cells: int | None = None,
    min_width: float = 1e-12,
    xtol: float = 1e-14,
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
    g = _gaps(edges, nodes)
    a, b = nodes[:-1], nodes[1:]
    ga, gb = g[:-1], g[1:]
    brackets = []  # (a, b, vertex, g(a), g(b))
    exact = [nodes[np.any(np.abs(g) <= zero, axis=1)]]
    while a.size:
        za, zb = np.abs(ga) <= zero, np.abs(gb) <= zero
        change = (ga * gb < 0) & ~za & ~zb
        ci, vi = np.nonzero(change)
        if ci.size:
            brackets.append((a[ci], b[ci], vi, ga[ci, vi], gb[ci, vi]))
        width = (b - a)[:, None]
        suspect = ~change & ~za & ~zb & (np.abs(ga) + np.abs(gb) <= lip * width)
        split = np.any(suspect, axis=1) & (b - a > min_width)
        if not split.any():
            break
        a, b, ga, gb = a[split], b[split], ga[split], gb[split]
        mid = 0.5 * (a + b)
        gm = _gaps(edges, mid)
        exact.append(mid[np.any(np.abs(gm) <= zero, axis=1)])
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        ga, gb = np.concatenate([ga, gm]), np.concatenate([gm, gb])
    roots = [np.concatenate(exact)]
    if brackets:
        ba = np.concatenate([x[0] for x in brackets])
        bb = np.concatenate([x[1] for x in brackets])
        bv = np.concatenate([x[2] for x in brackets])
        sa = np.sign(np.concatenate([x[3] for x in brackets]))
        roots.append(_refine(edges, ba, bb, bv, sa, xtol))
    out = np.sort(np.concatenate(roots))
    if out.size:
        keep = np.concatenate([[True], np.diff(out) > max(xtol, 1e-12)])
        out = out[keep]
    return out


def _refine(edges, lo, hi, vert, sign_lo, xtol, max_iter: int = 80) -> np.ndarray:
    """Safeguarded Newton on g_v for each bracket ``[lo, hi]`` (g changes sign inside)."""
    lo, hi = lo.copy(), hi.copy()
    x = 0.5 * (lo + hi)
    active = np.ones(lo.shape, dtype=bool)
    for _ in range(max_iter):
        idx = np.nonzero(active)[0]
        if not idx.size:
            break
        g, dg = _gaps(edges, x[idx], with_slope=True)
        gv = g[np.arange(idx.size), vert[idx]]
        dgv = dg[np.arange(idx.size), vert[idx]]
        same = np.sign(gv) == sign_lo[idx]
        lo[idx] = np.where(same, x[idx], lo[idx])
        hi[idx] = np.where(same, hi[idx], x[idx])
        newton = x[idx] - np.divide(gv, dgv, out=np.full_like(gv, np.nan), where=dgv != 0)
        ok = np.isfinite(newton) & (newton > lo[idx]) & (newton < hi[idx])
        new = np.where(ok, newton, 0.5 * (lo[idx] + hi[idx]))
        new = np.where(gv == 0, x[idx], new)
        done = (np.abs(new - x[idx]) <= xtol) | (hi[idx] - lo[idx] <= xtol) | (gv == 0)
        x[idx] = new
        active[idx[done]] = False
    return x
