"""V-trap design (sections 2.2-3.4): placements, safety, critical trap functions, solution set.

Convention (``docs/cli.md``): track frame with the wall on the x axis (y = 0), floor
0 <= y <= width, parts travel +x.  A trap placement T(alpha, beta, x0) removes the open cone with
apex (x0, 0) between the left edge l(alpha) (the ray along (-cos alpha, sin alpha)) and the right
edge r(beta) (along (-cos beta, sin beta)), 0 < alpha < beta < pi.  Seen from the apex, a floor
point p has the angle psi(p) = atan2(p_y, x0 - p_x) in [0, pi]; p lies over the trap iff
alpha < psi(p) < beta.

Safety of a placement (Def. 1, Lemma 4).  Each pose's floor features P_i are represented by their
star-hull K_i (Def. 3).  With C_i over the trap (alpha < psi(C_i) < beta) the placement is unsafe iff
 * backward: l does not meet K_i (nothing supports the part upstream of the trap),
 * forward: r does not meet K_i,
 * topple (Lemma 4): with pl_a, pl_b (pr_a, pr_b) the first and last points of K_i on l (on r),
   the counter-clockwise angle from pr_b to pl_b, or from pl_a to pr_a, seen from C_i, exceeds pi.
With C_i not over the trap the placement is safe.

Exactness.  For a trap (alpha, beta) the placement x0 is swept exactly: x0 is split at the events
where l or r passes a vertex of K_i's pieces (their endpoints, C_i and the crossings of their edges);
between events the four points pl_a, pl_b, pr_a, pr_b move linearly along fixed edges, so the two
topple tests are quadratics in x0 whose sign is resolved with their roots, and the fall tests are
constant.  ``unsafe_intervals`` therefore returns the exact unsafe x0 set.  Safety of a trap is
monotone in beta (a larger beta removes a superset of the floor), so the critical trap function
F_i^c(alpha) (Def. 2) is found by bisection on beta to :data:`BETA_TOL_RAD` (a proven bound: the
bracket halves every step), starting from the closed-form fall bounds F_i^ff, F_i^fb (section 3.2).
Alphas are sampled (every ``alpha_step``); at each sampled alpha the values are exact to the bound.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.geometry as sg

from feedsim.bowl.poses import FloorFeatures, TrackPose, gravity_projected, star_primitives

# `vtrap design`'s default search ranges (radians), also bowl-feed's designed trap's
DESIGN_ALPHA_RANGE_RAD = (float(np.deg2rad(20.0)), float(np.deg2rad(160.0)))
DESIGN_BETA_RANGE_RAD = (float(np.deg2rad(20.0)), float(np.deg2rad(175.0)))
# smallest trap alpha (as the bowl-trap scenario's): the unsafe stretch grows as c_y / tan(alpha), 0.4 m for
# the l-block at 0.05 rad (longer than the straight track), and the check's crossing time with it
MIN_ALPHA_RAD = 0.05
BETA_TOL_RAD = 1e-9  # bisection bracket on beta: the stated error bound of every critical beta
BETA_MAX_RAD = np.pi - 1e-6  # the largest beta considered (r along the wall downstream)
ALPHA_TOL_RAD = 1e-5  # default: every end of a cell of Sigma located to within this many radians of alpha
MAX_REFINE_SOLVES = 400  # at most this many extra alphas solved to locate the ends (then left undecided)
SLIVER_STRIPS = 64  # a strip needing more sub-strips than this to separate its curves is not split
# a decided strip across which the top or runner-up curve moves more than this is split too (a jump of
# F^s between samples, audit finding 9: the box's 1.568 -> 2.678 rad), down to the alpha tolerance
JUMP_SPLIT_RAD = 1e-2


@dataclass(frozen=True, eq=False)
class PreparedPose:
    """A pose's floor features clipped to the track width, as star-hull pieces for fast queries.

    Attributes:
        pose: the pose.
        width_m: track width used for clipping.
        c: C_i, (2,).
        verts: feature vertices (polygon rings, segment ends, points), (V, 2).
        edges: star-hull piece edges (E, 2, 2) (triangle sides and point rays).
        event_pts: points where the combinatorics can change: piece vertices, C_i and edge
            crossings, (P, 2).
        on_track: False when the clipped features no longer support C_i (the pose is not
            stable on a track this narrow: every trap rejects it).
        scale: feature size (m), for tolerances.
    """

    pose: TrackPose
    width_m: float
    c: np.ndarray
    verts: np.ndarray
    edges: np.ndarray
    event_pts: np.ndarray
    on_track: bool
    scale: float
    features: FloorFeatures
    _cache: dict = field(default_factory=dict, repr=False)


def _clip(features: FloorFeatures, width_m: float) -> FloorFeatures:
    strip = sg.box(-1e3, -1.0, 1e3, width_m)
    polys, holes, segs, pts = [], [], [], []
    for p, hs in zip(features.polygons, features.holes, strict=True):
        g = sg.Polygon(p, list(hs)).intersection(strip)
        for q in getattr(g, "geoms", [g]):
            if q.geom_type == "Polygon" and q.area > 0:
                q = shapely.geometry.polygon.orient(q, 1.0)
                polys.append(np.asarray(q.exterior.coords)[:-1])
                holes.append(tuple(np.asarray(r.coords)[:-1] for r in q.interiors))
    for s in features.segments:
        g = sg.LineString(s).intersection(strip)
        for q in getattr(g, "geoms", [g]):
            if q.geom_type == "LineString" and q.length > 0:
                segs.append(np.asarray(q.coords)[[0, -1]])
            elif q.geom_type == "Point":
                pts.append(np.asarray(q.coords)[0])
    pts += [p for p in features.points if p[1] <= width_m]
    return FloorFeatures(tuple(polys), tuple(holes), tuple(segs), tuple(pts))


def _sanitize(features: FloorFeatures) -> FloorFeatures:
    """Round y = -0.0 and round-off negatives to +0.0 (atan2(-0.0, -1) would be -pi)."""

    def fix(a: np.ndarray) -> np.ndarray:
        a = np.array(a, dtype=float)
        a[..., 1] = np.maximum(a[..., 1], 0.0) + 0.0
        return a

    return FloorFeatures(
        tuple(fix(p) for p in features.polygons),
        tuple(tuple(fix(r) for r in hs) for hs in features.holes),
        tuple(fix(s) for s in features.segments),
        tuple(fix(p) for p in features.points),
    )


def _crossings(edges: np.ndarray) -> np.ndarray:
    """Proper crossing points of all pairs of edges, (K, 2)."""
    if len(edges) < 2:
        return np.zeros((0, 2))
    p, r = edges[:, 0], edges[:, 1] - edges[:, 0]
    rxs = r[:, None, 0] * r[None, :, 1] - r[:, None, 1] * r[None, :, 0]
    qp = p[None, :, :] - p[:, None, :]
    t = (qp[..., 0] * r[None, :, 1] - qp[..., 1] * r[None, :, 0]) / np.where(rxs == 0, np.nan, rxs)
    u = (qp[..., 0] * r[:, None, 1] - qp[..., 1] * r[:, None, 0]) / np.where(rxs == 0, np.nan, rxs)
    eps = 1e-9
    ok = (t > eps) & (t < 1 - eps) & (u > eps) & (u < 1 - eps)
    i, j = np.nonzero(np.triu(ok, 1))
    return p[i] + t[i, j, None] * r[i]


def prepare(pose: TrackPose, width_m: float) -> PreparedPose:
    """Clip ``pose``'s floor features to 0 <= y <= ``width_m`` and build its star-hull pieces."""
    key = ("prep", float(width_m))
    if key in pose._cache:
        return pose._cache[key]
    feats = _sanitize(_clip(pose.features, width_m))
    c = pose.com_xy
    tris, segs = star_primitives(feats, c)
    edge_list = [tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]], segs]
    edges = np.concatenate([e.reshape(-1, 2, 2) for e in edge_list], axis=0)
    if len(edges):
        # drop duplicate and zero-length edges
        key_arr = np.round(np.sort(edges.reshape(-1, 4).reshape(-1, 2, 2), axis=1).reshape(-1, 4), 12)
        _, keep = np.unique(key_arr, axis=0, return_index=True)
        edges = edges[np.sort(keep)]
        edges = edges[np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1) > 0]
    verts_list = [p for p in feats.polygons] + [r for hs in feats.holes for r in hs]
    verts_list += [s for s in feats.segments] + [np.asarray(feats.points).reshape(-1, 2)]
    verts = np.concatenate([np.asarray(v).reshape(-1, 2) for v in verts_list] + [np.zeros((0, 2))], axis=0)
    events = np.concatenate([verts, c[None, :], _crossings(edges)], axis=0)
    scale = float(np.ptp(np.vstack([verts, c[None]]), axis=0).max()) if len(verts) else 1.0
    geom = feats.geometry()
    on_track = bool(len(verts) and geom.convex_hull.buffer(1e-9 * scale).contains(sg.Point(c)))
    prep = PreparedPose(pose, float(width_m), c, verts, edges, events, on_track, max(scale, 1e-9), feats)
    pose._cache[key] = prep
    return prep


# --- one placement ------------------------------------------------------------------------------
def _direction(angle: float) -> np.ndarray:
    return np.array([-np.cos(angle), np.sin(angle)])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _ray_hits(prep: PreparedPose, x0: np.ndarray, d: np.ndarray):
    """First and last points of K_i on the ray from (x0, 0) along ``d`` for many x0.

    Returns:
        (hit (N,) bool, first (N, 2), last (N, 2), d_first (N, 2), d_last (N, 2)) where d_* are the
        derivatives of the points with respect to x0 (they slide along fixed edges).
    """
    x0 = np.asarray(x0, dtype=float)
    p = prep.edges[:, 0]
    e = prep.edges[:, 1] - prep.edges[:, 0]
    den = _cross(d[None, :], e)  # (E,)
    A = np.stack([x0, np.zeros_like(x0)], axis=-1)  # (N, 2)
    pa = p[None, :, :] - A[:, None, :]  # (N, E, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross(pa, e[None, :, :]) / den[None, :]
        s = _cross(np.broadcast_to(d, pa.shape), -pa) / den[None, :]
    tol = 1e-12
    ok = (np.abs(den)[None, :] > 1e-15 * prep.scale) & (s >= -tol) & (s <= 1 + tol) & (t >= -tol * prep.scale)
    hit = ok.any(axis=1)
    tt = np.where(ok, t, np.inf)
    i_first = np.argmin(tt, axis=1)
    tt2 = np.where(ok, t, -np.inf)
    i_last = np.argmax(tt2, axis=1)
    rows = np.arange(len(x0))
    first = A + np.where(hit, tt[rows, i_first], 0.0)[:, None] * d
    last = A + np.where(hit, tt2[rows, i_last], 0.0)[:, None] * d
    with np.errstate(divide="ignore", invalid="ignore"):
        g = e * (-d[1] / den)[:, None]  # (E, 2): dp/dx0 along each edge
    return hit, first, last, g[i_first], g[i_last]


def placement_state(prep: PreparedPose, alpha: float, beta: float, x0: float) -> str:
    """Safety of one placement T(alpha, beta, x0): ``safe``, ``forward``, ``backward``,
    ``topple_a`` or ``topple_b`` (section 2.3, Lemma 4)."""
    if not prep.on_track:
        return "off_track"
    c = prep.c
    psi_c = np.arctan2(c[1], x0 - c[0])
    if not (alpha < psi_c < beta):
        return "safe"
    xs = np.array([x0])
    hl, pla, plb, _, _ = _ray_hits(prep, xs, _direction(alpha))
    hr, pra, prb, _, _ = _ray_hits(prep, xs, _direction(beta))
    if not hl[0]:
        return "backward"
    if not hr[0]:
        return "forward"
    eps = 1e-12 * prep.scale**2
    if _cross(prb[0] - c, plb[0] - c) < -eps:
        return "topple_b"
    if _cross(pla[0] - c, pra[0] - c) < -eps:
        return "topple_a"
    return "safe"


# --- exact sweep over x0 ----------------------------------------------------------------------------
def _neg_pieces(q0, q1, q2, lo, hi, eps):
    """Sub-intervals of [lo, hi] where q0 + q1 (x - m) + q2 (x - m)^2 < -eps, m = (lo + hi) / 2."""
    m = 0.5 * (lo + hi)
    cuts = [lo, hi]
    if abs(q2) > 0:
        # Roots in the cancellation-free form (q = -(q1 + sign(q1) r) / 2; roots q / q2 and c / q): a
        # criterion that is linear up to float noise (q2 ~ 1e-32) keeps its real root -c / q1 instead of
        # losing it to cancellation in -q1 + r, which put the cut at the strip's midpoint.
        c0 = q0 + eps
        disc = q1 * q1 - 4 * q2 * c0
        if disc >= 0:
            q = -0.5 * (q1 + np.copysign(np.sqrt(disc), q1))
            cuts += [m + q / q2, m + c0 / q] if q != 0 else [m]
    elif abs(q1) > 0:
        cuts.append(m - (q0 + eps) / q1)
    cuts = sorted(x for x in cuts if lo <= x <= hi)
    out = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b <= a:
            continue
        xm = 0.5 * (a + b) - m
        if q0 + q1 * xm + q2 * xm * xm < -eps:
            out.append((a, b))
    return out


def unsafe_intervals(prep: PreparedPose, alpha: float, beta: float) -> list[tuple[float, float, str]]:
    """The exact set of apex positions x0 at which T(alpha, beta, x0) is unsafe for the pose.

    Returns:
        Sorted, disjoint (x_lo, x_hi, kind) intervals (kind as in :func:`placement_state`);
        a pose not stable on the track returns one infinite interval.
    """
    if not prep.on_track:
        return [(-np.inf, np.inf, "off_track")]
    c = prep.c
    ca, cb = 1.0 / np.tan(alpha), 1.0 / np.tan(beta)
    x_alpha = c[0] + c[1] * ca  # C on l
    x_beta = c[0] + c[1] * cb  # C on r
    ev = np.concatenate(
        [prep.event_pts[:, 0] + prep.event_pts[:, 1] * ca, prep.event_pts[:, 0] + prep.event_pts[:, 1] * cb]
    )
    ev = ev[(ev > x_beta) & (ev < x_alpha)]
    ev = np.unique(np.concatenate([[x_beta, x_alpha], ev]))
    lo, hi = ev[:-1], ev[1:]
    keep = hi - lo > 1e-14 * prep.scale
    lo, hi = lo[keep], hi[keep]
    if len(lo) == 0:
        return []
    mid = 0.5 * (lo + hi)
    hl, pla, plb, gla, glb = _ray_hits(prep, mid, _direction(alpha))
    hr, pra, prb, gra, grb = _ray_hits(prep, mid, _direction(beta))
    eps = 1e-12 * prep.scale**2
    out: list[tuple[float, float, str]] = []
    for k in range(len(lo)):
        if not hl[k]:
            out.append((lo[k], hi[k], "backward"))
            continue
        if not hr[k]:
            out.append((lo[k], hi[k], "forward"))
            continue
        # topple b: cross(prb - c, plb - c) >= 0 required
        u0, gu, w0, gw = prb[k] - c, grb[k], plb[k] - c, glb[k]
        q = (_cross(u0, w0), _cross(gu, w0) + _cross(u0, gw), _cross(gu, gw))
        for a, b in _neg_pieces(*q, lo[k], hi[k], eps):
            out.append((a, b, "topple_b"))
        u0, gu, w0, gw = pla[k] - c, gla[k], pra[k] - c, gra[k]
        q = (_cross(u0, w0), _cross(gu, w0) + _cross(u0, gw), _cross(gu, gw))
        for a, b in _neg_pieces(*q, lo[k], hi[k], eps):
            out.append((a, b, "topple_a"))
    out.sort()
    merged: list[tuple[float, float, str]] = []
    for a, b, kind in out:
        if merged and a <= merged[-1][1] + 1e-14 * prep.scale:
            pa, pb, pk = merged[-1]
            merged[-1] = (pa, max(pb, b), pk if pk == kind else f"{pk}+{kind}")
        else:
            merged.append((a, b, kind))
    return merged


def trap_safe(prep: PreparedPose, alpha: float, beta: float) -> bool:
    """True when every placement of T(alpha, beta) is safe: the trap passes the pose."""
    min_len = 1e-12 * prep.scale
    return all(b - a <= min_len for a, b, _ in unsafe_intervals(prep, alpha, beta))


# --- critical trap functions -----------------------------------------------------------------------
def fall_forward_beta(prep: PreparedPose, alpha: float) -> float:
    """F_i^ff(alpha): l through C_i, r tangent to the star-hull's downstream side (section 3.2)."""
    c = prep.c
    x_s = c[0] + c[1] / np.tan(alpha)
    return float(np.max(np.arctan2(prep.verts[:, 1], x_s - prep.verts[:, 0])))


def fall_backward_beta(prep: PreparedPose, alpha: float) -> float:
    """F_i^fb(alpha): l tangent to the upstream side as it leaves the part, r through C_i."""
    c = prep.c
    x_t = float(np.min(prep.verts[:, 0] + prep.verts[:, 1] / np.tan(alpha)))
    return float(np.arctan2(c[1], x_t - c[0]))


def critical_beta(prep: PreparedPose, alpha: float, beta_cap: float = BETA_MAX_RAD) -> float:
    """F_i^c(alpha) (Def. 2): the largest beta (<= ``beta_cap``) for which T(alpha, beta) passes the pose.

    Exact to :data:`BETA_TOL_RAD`.  Returns ``-inf`` for a pose that is not stable on the track.
    """
    if not prep.on_track:
        return -np.inf
    key = ("fc", float(alpha), float(beta_cap))
    if key in prep._cache:
        return prep._cache[key]
    hi = min(beta_cap, fall_forward_beta(prep, alpha), fall_backward_beta(prep, alpha))
    lo = alpha
    if hi <= lo:
        val = lo
    elif trap_safe(prep, alpha, hi):
        val = hi
    else:
        while hi - lo > BETA_TOL_RAD:
            m = 0.5 * (lo + hi)
            if trap_safe(prep, alpha, m):
                lo = m
            else:
                hi = m
        val = lo
    prep._cache[key] = float(val)
    return float(val)


# --- the solution set ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AlphaSolution:
    """Sigma at one alpha: every beta in [beta_min, beta_max] feeds ``pose`` (None: no solution).

    ``beta_min`` is the second-highest critical beta plus twice :data:`BETA_TOL_RAD` (so that the
    runner-up pose is certainly rejected), ``beta_max`` the highest, F^s(alpha).
    """

    alpha: float
    pose: int | None
    beta_min: float
    beta_max: float


@dataclass
class Design:
    """The trap space of a part: critical betas per pose on an alpha grid, and Sigma.

    Attributes:
        alphas: sampled alphas (A,), radians.
        critical: (k, A) F_i^c at each alpha (NaN where not computed: poses pruned from the top
            two; -inf for poses not stable on the track).
        solutions: Sigma on the alpha grid (only alphas where it is non-empty).
        beta_range: the allowed beta interval.
        preps: the prepared poses (C_i projected along gravity when slope/tilt are given).
        slope_rad, tilt_rad: the track's slope and tilt the design projected C_i with (0, 0: the
            paper's floor-normal projection).
    """

    alphas: np.ndarray
    critical: np.ndarray
    solutions: list[AlphaSolution]
    beta_range: tuple[float, float]
    preps: list[PreparedPose]
    slope_rad: float = 0.0
    tilt_rad: float = 0.0
    sigma: SigmaIntervals | None = None

    def fed_pose(self, alpha: float) -> int | None:
        """P^s(alpha): the pose of Sigma's proven cell holding ``alpha`` (None where Sigma is proven empty
        there); inside an undecided strip, or without ``sigma``, at the nearest sampled alpha."""
        if self.sigma is not None and not any(u0 <= alpha <= u1 for u0, u1 in self.sigma.undecided):
            return next((c.pose for c in self.sigma.cells if c.alpha_from <= alpha <= c.alpha_to), None)
        i = int(np.argmin(np.abs(self.alphas - alpha)))
        for s in self.solutions:
            if s.alpha == self.alphas[i]:
                return s.pose
        return None


def alpha_grid(alpha_range: tuple[float, float], step_rad: float) -> np.ndarray:
    """Uniform alphas over the closed range with spacing <= ``step_rad``."""
    a0, a1 = alpha_range
    n = max(2, int(np.ceil((a1 - a0) / step_rad)) + 1)
    return np.linspace(a0, a1, n)


def solve_alpha(
    preps: list[PreparedPose], alpha: float, beta_range: tuple[float, float], *, all_curves: bool = False
) -> tuple[AlphaSolution | None, np.ndarray]:
    """Sigma at one alpha: (solution or None, critical betas (k,), NaN for pruned poses)."""
    b0, b1 = beta_range
    cap = min(b1, BETA_MAX_RAD)
    k = len(preps)
    crit = np.full(k, np.nan)
    ub = np.array(
        [
            -np.inf if not p.on_track else min(cap, fall_forward_beta(p, alpha), fall_backward_beta(p, alpha))
            for p in preps
        ]
    )
    order = np.argsort(-ub)
    for j, i in enumerate(order):
        if not all_curves:
            done = np.sort(crit[~np.isnan(crit)])[::-1]
            if len(done) >= 2 and done[1] >= ub[i]:
                crit[order[j:]] = np.where(np.isfinite(ub[order[j:]]), np.nan, -np.inf)
                break
        crit[i] = critical_beta(preps[i], alpha, cap)
    vals = np.where(np.isnan(crit), -np.inf, crit)
    top = int(np.argmax(vals))
    first = vals[top]
    second = np.max(np.delete(vals, top)) if k > 1 else -np.inf
    lo = max(second + 2 * BETA_TOL_RAD, b0, alpha + BETA_TOL_RAD)
    hi = first
    if not np.isfinite(first) or hi < lo:
        return None, crit
    return AlphaSolution(float(alpha), int(preps[top].pose.id), float(lo), float(hi)), crit


def design(
    poses: list[TrackPose],
    width_m: float,
    alpha_range: tuple[float, float],
    beta_range: tuple[float, float],
    *,
    alpha_step_rad: float = np.deg2rad(0.25),
    all_curves: bool = False,
    slope_rad: float = 0.0,
    tilt_rad: float = 0.0,
    alpha_tol_rad: float | None = ALPHA_TOL_RAD,
) -> Design:
    """Sample Sigma over ``alpha_range`` (spacing <= ``alpha_step_rad``).

    Args:
        poses: from :func:`feedsim.bowl.poses.track_poses`.
        width_m: track width (floor 0 <= y <= width).
        alpha_range, beta_range: allowed trap angles, radians, 0 < a0 < a1 < pi etc.
        all_curves: compute every pose's F_i^c (for plots) instead of only the top two.
        slope_rad, tilt_rad: the track's incline and its tilt towards the wall; each C_i is then the
            centre of mass projected along gravity (:func:`feedsim.bowl.poses.gravity_projected`),
            the quasi-static safety test on the real, tilted track.  Default 0, 0: the paper's test.
    """
    preps = [prepare(gravity_projected(p, slope_rad, tilt_rad), width_m) for p in poses]
    alphas = alpha_grid(alpha_range, alpha_step_rad)
    crit = np.full((len(preps), len(alphas)), np.nan)
    sols = []
    for j, a in enumerate(alphas):
        sol, crit[:, j] = solve_alpha(preps, float(a), beta_range, all_curves=all_curves)
        if sol is not None:
            sols.append(sol)
    sigma = None
    if alpha_tol_rad is not None and len(alphas) > 1:
        sigma = sigma_intervals(preps, alphas, crit, beta_range, alpha_tol_rad=alpha_tol_rad)
    return Design(
        alphas,
        crit,
        sols,
        (float(beta_range[0]), float(beta_range[1])),
        preps,
        float(slope_rad),
        float(tilt_rad),
        sigma,
    )


# --- Sigma between the sampled alphas ------------------------------------------------------------------------


@dataclass(frozen=True)
class SigmaCell:
    """An alpha-interval of Sigma that feeds one pose, proven between the sampled alphas.

    Every alpha in [alpha_from, alpha_to] has a non-empty Sigma(alpha) (wider than 2
    :data:`BETA_TOL_RAD`) feeding ``pose``.  The cell's true ends lie within ``alpha_error_rad`` outside
    these (an undecided strip of at most that width, or the end of the alpha range: error 0 there).
    ``beta_common``: a beta range that feeds ``pose`` for every alpha of the interval (None when the
    curves move more than the cell is wide over it).  ``beta_bracket_rad``: the largest move of the
    cell's beta ends across one of its strips (between solved alphas they are known to within it).
    """

    pose: int
    alpha_from: float
    alpha_to: float
    alpha_error_from_rad: float
    alpha_error_to_rad: float
    beta_common: tuple[float, float] | None
    beta_bracket_rad: float = 0.0


@dataclass(frozen=True)
class SigmaIntervals:
    """Sigma over the whole alpha range, with its proven bound (see :func:`sigma_intervals`).

    Attributes:
        cells: the cells, sorted by alpha.
        undecided: (alpha_from, alpha_to) strips where the samples cannot decide (each narrower than
            ``alpha_tol_rad`` unless the solve budget ran out: then listed as they are).
        alpha_tol_rad: the tolerance the ends were located to.
        beta_bracket_rad: the largest change of the top or the runner-up critical beta across one
            decided strip other than the located ``jumps``: between two solved alphas Sigma(alpha)'s
            ends are known to within it.
        solves: alphas solved beyond the grid.
        alphas: every solved alpha (grid and refinement), sorted.
        jumps: (alpha_from, alpha_to, beta_change_rad) of each decided strip narrower than
            ``alpha_tol_rad`` across which a curve still moves more than :data:`JUMP_SPLIT_RAD`: a jump
            of the top or runner-up curve, located to within the strip.
    """

    cells: list[SigmaCell]
    undecided: list[tuple[float, float]]
    alpha_tol_rad: float
    beta_bracket_rad: float
    solves: int
    alphas: np.ndarray
    jumps: tuple[tuple[float, float, float], ...] = ()


def _top_two(crit: np.ndarray) -> tuple[int, float, float]:
    """(index of the top curve, its critical beta, the largest of the others); NaN (pruned) counts -inf."""
    vals = np.where(np.isnan(crit), -np.inf, crit)
    top = int(np.argmax(vals))
    second = float(np.max(np.delete(vals, top))) if len(vals) > 1 else -np.inf
    return top, float(vals[top]), second


def sigma_intervals(
    preps: list[PreparedPose],
    alphas: np.ndarray,
    critical: np.ndarray,
    beta_range: tuple[float, float],
    *,
    alpha_tol_rad: float = ALPHA_TOL_RAD,
    max_solves: int = MAX_REFINE_SOLVES,
) -> SigmaIntervals:
    """Sigma as alpha-intervals from the sampled critical betas, refined where the samples disagree.

    The bound.  For a fixed apex, T(alpha', beta, x0) lies inside T(alpha, beta, x0) when
    alpha' > alpha, and a placement's safety is "C_i not over the trap, or in the convex hull of the
    floor features outside it" (``unsafe_intervals`` computes exactly that, see ``docs/bowl.md``): the
    smaller trap leaves a superset of the floor, so every placement safe for (alpha, beta) is safe
    for (alpha', beta).  Hence F_i^c is non-decreasing in alpha, and between solved alphas a < b
    every F_i^c(alpha) lies in [F_i^c(a), F_i^c(b)].  A strip [a, b] is therefore decided when

    * the top pose i at a satisfies F_i^c(a) >= max(max_{k != i} F_k^c(b) + 2 tol, beta_0, b + tol):
      every alpha in it feeds i, and [that max, F_i^c(a)] feeds i at every alpha of it; or
    * F^s(b) + tol <= max(second(a), beta_0, a) + 2 tol, or a >= beta_1: Sigma is empty (or narrower
      than 2 tol) there,

    (tol = :data:`BETA_TOL_RAD`, the computed critical betas' bracket), else it is halved and the
    midpoint solved, down to ``alpha_tol_rad``.  Cheap: only the strips where the fed pose changes or a
    cell opens or closes are refined (about log2(step / alpha_tol_rad) solves each).  A decided strip
    whose top or runner-up curve moves more than :data:`JUMP_SPLIT_RAD` across it is halved too (while
    the budget lasts), so a jump of a curve between samples is located to ``alpha_tol_rad`` (reported in
    ``jumps``) instead of widening ``beta_bracket_rad`` to the jump's height.

    Args:
        preps, alphas, critical, beta_range: as in :class:`Design` (alphas sorted ascending).
        alpha_tol_rad: undecided strips are split until narrower than this.
        max_solves: budget of extra alphas; strips still undecided when it is spent are reported.
    """
    b0 = float(beta_range[0])
    cap = min(float(beta_range[1]), BETA_MAX_RAD)
    tol = BETA_TOL_RAD
    samples: dict[float, tuple[int, float, float]] = {float(a): _top_two(critical[:, j]) for j, a in enumerate(alphas)}

    def m_other(s: tuple[int, float, float], i: int) -> float:
        return s[2] if s[0] == i else s[1]

    decided: list[tuple[float, float, int | None, tuple[float, float] | None, float]] = []
    undecided: list[tuple[float, float]] = []
    bracket = 0.0
    solves = 0
    jumps: list[tuple[float, float, float]] = []
    # widest strips first, so that a spent budget leaves the strips it could not split evenly wide
    # (a jump is split only after every cell end is refined: phase 1 defers such strips, phase 2 takes
    # them with what is left of the budget, so locating jumps never starves the cell ends)
    heap = [(-(float(b) - float(a)), float(a), float(b), False) for a, b in zip(alphas[:-1], alphas[1:], strict=True)]
    heapq.heapify(heap)
    deferred: list[tuple[float, float, float, bool]] = []
    while heap or deferred:
        if not heap:
            heap = [(w, a, b, True) for w, a, b, _ in deferred]
            heapq.heapify(heap)
            deferred = []
        _, a, b, jump_ok = heapq.heappop(heap)
        sa, sb = samples[a], samples[b]
        i = sa[0]
        lo = max(m_other(sb, i) + 2 * tol, b0, b + tol)
        if np.isfinite(sa[1]) and sa[1] >= lo:
            br = max(sb[1] - sa[1], m_other(sb, i) - sa[2], 0.0)
            if br > JUMP_SPLIT_RAD and b - a > alpha_tol_rad and solves < max_solves:
                if not jump_ok:
                    deferred.append((-(b - a), a, b, True))
                    continue
                m = 0.5 * (a + b)  # a curve moves a lot across it: locate where
                _, crit = solve_alpha(preps, m, beta_range)
                samples[m] = _top_two(crit)
                solves += 1
                heapq.heappush(heap, (-(m - a), a, m, True))
                heapq.heappush(heap, (-(b - m), m, b, True))
                continue
            if br > JUMP_SPLIT_RAD and b - a <= alpha_tol_rad:
                jumps.append((a, b, br))
                br_in = 0.0  # located: not counted in the bracket between samples
            else:
                br_in = br
            decided.append((a, b, int(preps[i].pose.id), (lo, sa[1]), br_in))
            bracket = max(bracket, br_in)
            continue
        # empty: F^s(alpha) <= F^s(b) + tol, second(alpha) >= second(a); and no beta <= cap exceeds alpha >= cap
        if not np.isfinite(sb[1]) or sb[1] + tol <= max(sa[2], b0, a) + 2 * tol or a >= cap:
            decided.append((a, b, None, None, 0.0))
            continue
        # a sliver: Sigma at both ends narrower than the curves rise over (b - a) / SLIVER_STRIPS (or over
        # alpha_tol): deciding it would take more sub-strips than that (the curves rise together, nearly
        # tied); left undecided rather than refined at a cost out of proportion
        width = max(sa[1] - max(sa[2], b0, a), sb[1] - max(sb[2], b0, b), 0.0)
        rise = max(sb[1] - sa[1], sb[2] - sa[2], 0.0) / (b - a)
        sliver = width < rise * max(alpha_tol_rad, (b - a) / SLIVER_STRIPS)
        if b - a <= alpha_tol_rad or solves >= max_solves or sliver:
            undecided.append((a, b))
            continue
        m = 0.5 * (a + b)
        _, crit = solve_alpha(preps, m, beta_range)
        samples[m] = _top_two(crit)
        solves += 1
        heapq.heappush(heap, (-(m - a), a, m, jump_ok))
        heapq.heappush(heap, (-(b - m), m, b, jump_ok))
    decided.sort()
    merged_u: list[tuple[float, float]] = []
    for u0, u1 in sorted(undecided):
        if merged_u and merged_u[-1][1] == u0:
            merged_u[-1] = (merged_u[-1][0], u1)
        else:
            merged_u.append((u0, u1))
    undecided = merged_u
    a_first, a_last = float(alphas[0]), float(alphas[-1])
    cells: list[SigmaCell] = []
    runs: list[list] = []
    for a, b, pose, box, br in decided:
        if pose is None:
            continue
        if runs and runs[-1][0] == pose and runs[-1][2] == a:
            r = runs[-1]
            r[2] = b
            r[4] = max(r[4], br)
            r[3] = None if r[3] is None else (max(r[3][0], box[0]), min(r[3][1], box[1]))
            if r[3] is not None and r[3][0] > r[3][1]:
                r[3] = None
        else:
            runs.append([pose, a, b, box, br])

    def gap(x: float, side: int) -> float:
        """Width of the undecided strip touching x on ``side`` (-1 below, +1 above), 0 if none."""
        for u0, u1 in undecided:
            if (side < 0 and u1 == x) or (side > 0 and u0 == x):
                return u1 - u0
        return 0.0

    for pose, a, b, box, br in runs:
        cells.append(
            SigmaCell(
                pose,
                a,
                b,
                0.0 if a == a_first else gap(a, -1),
                0.0 if b == a_last else gap(b, +1),
                None if box is None else (float(box[0]), float(box[1])),
                float(br),
            )
        )
    return SigmaIntervals(
        cells,
        undecided,
        float(alpha_tol_rad),
        float(bracket),
        solves,
        np.array(sorted(samples)),
        tuple((float(a), float(b), float(c)) for a, b, c in sorted(jumps)),
    )


def check(
    poses: list[TrackPose], width_m: float, alpha: float, beta: float, *, slope_rad: float = 0.0, tilt_rad: float = 0.0
) -> list[dict]:
    """``vtrap check``: which poses pass T(alpha, beta), with the unsafe placements of the others.

    ``overhang_depth_m``: how far C_i gets outside its support in the worst unsafe placement
    (:func:`feedsim.bowl.hopping.overhang_depth`; None where a placement leaves no support at all, 0
    for a pose that passes): a rejection resting on a topple of a few tenths of a millimetre is not
    reliable on the vibrating track (``docs/bowl.md``).  ``slope_rad``, ``tilt_rad``: C_i projected
    along gravity on the tilted track (as :func:`design`).
    """
    from feedsim.bowl.hopping import overhang_depth

    out = []
    for p in poses:
        prep = prepare(gravity_projected(p, slope_rad, tilt_rad), width_m)
        iv = unsafe_intervals(prep, alpha, beta)
        min_len = 1e-12 * prep.scale
        bad = [(a, b, k) for a, b, k in iv if b - a > min_len]
        depth = overhang_depth(prep, alpha, beta) if bad and prep.on_track else 0.0
        out.append(
            {
                "id": p.id,
                "passes": not bad,
                "on_track": prep.on_track,
                "unsafe": [{"x0_from": a, "x0_to": b, "kind": k} for a, b, k in bad],
                "overhang_depth_m": depth if np.isfinite(depth) else None,
            }
        )
    return out


# --- poses a V-trap can barely tell apart ---------------------------------------------------------------
@dataclass(frozen=True)
class TranslatedPair:
    """Two poses whose floor features, relative to C, differ by a shift along the track.

    With C_i = (x_i, y), C_j = (x_j, y) at the same distance from the wall, ``offset_m`` = d:
    F_j - C_j = F_i - C_i + (d, 0) (clipped features, metres).  A trap placement of pose j at apex x0 is
    the placement of pose i at x0 - (x_j - x_i) - d with C_i replaced by the point d behind it, because a
    trap's cone is invariant under shifts along the wall.  So wherever pose i keeps C_i over the convex
    hull H of its remaining floor (safe over the trap, or with C_i not over it and C_i on its own floor
    features, ``c_on_features_i``), C_j is at most |d| outside pose j's remaining hull: at every trap
    that passes pose i, pose j's rejection is a topple with overhang <= |d|, and vice versa
    (``c_on_features_j``).  ``overhang_bound_m`` = |d|.  ``same_height``: C is as high in both poses, so
    projecting it along gravity on the tilted track (:func:`feedsim.bowl.poses.gravity_projected`) moves
    both alike and the bound holds for that test too.
    """

    poses: tuple[int, int]
    offset_m: float
    c_on_features: tuple[bool, bool]
    same_height: bool = True

    @property
    def overhang_bound_m(self) -> float:
        return abs(self.offset_m)

    def bound_holds_when_fed(self, pose: int) -> bool:
        """The bound on the other pose's overhang holds at every trap that passes ``pose``."""
        return bool(self.c_on_features[self.poses.index(pose)]) if pose in self.poses else False

    def as_dict(self) -> dict:
        """JSON form (``vtrap design --json`` field ``translated_poses``)."""
        return {
            "poses": list(self.poses),
            "offset_m": self.offset_m,
            "overhang_bound_m": self.overhang_bound_m,
            "bound_holds_when_fed": [p for p in self.poses if self.bound_holds_when_fed(p)],
            "same_height": self.same_height,
        }


def _unique_rows(v: np.ndarray, tol: float) -> np.ndarray:
    """The rows of ``v`` ((n, 2)) with duplicates within the ``tol`` grid dropped (the first kept, unrounded)."""
    _, idx = np.unique(np.round(v / tol).astype(np.int64), axis=0, return_index=True)
    return v[np.sort(idx)]


def translated_pairs(preps: list[PreparedPose], rel_tol: float = 1e-7) -> list[TranslatedPair]:
    """Every pair of on-track poses whose clipped floor features, seen from C, are one shift along the
    track apart (:class:`TranslatedPair`; shift 0, congruent poses, excluded).  Tolerance ``rel_tol`` of
    the features' size: matched vertex sets, Hausdorff distance and area of the shifted features."""
    import shapely.affinity

    out = []
    ok = [p for p in preps if p.on_track and len(p.verts)]
    for a in range(len(ok)):
        for b in range(a + 1, len(ok)):
            pi, pj = ok[a], ok[b]
            tol = rel_tol * max(pi.scale, pj.scale)
            if abs(pi.c[1] - pj.c[1]) > tol:
                continue
            vi, vj = (_unique_rows(p.verts - p.c, tol) for p in (pi, pj))
            if len(vi) != len(vj):
                continue
            d = float(vj[:, 0].mean() - vi[:, 0].mean())
            if abs(d) <= 10 * tol or abs(vj[:, 1].mean() - vi[:, 1].mean()) > 10 * tol:
                continue
            moved = vi + np.array([d, 0.0])
            near = np.min(np.linalg.norm(moved[:, None, :] - vj[None, :, :], axis=2), axis=1)
            if near.max() > 10 * tol:
                continue
            gi = shapely.affinity.translate(pi.features.geometry(), d + pj.c[0] - pi.c[0], pj.c[1] - pi.c[1])
            gj = pj.features.geometry()
            if gi.hausdorff_distance(gj) > 10 * tol or abs(gi.area - gj.area) > 10 * tol * max(pi.scale, 1e-9):
                continue
            on = tuple(bool(p.features.geometry().buffer(tol).covers(sg.Point(p.c))) for p in (pi, pj))
            same_h = abs(float(pi.pose.com[2]) - float(pj.pose.com[2])) <= tol
            out.append(TranslatedPair((int(pi.pose.id), int(pj.pose.id)), d, on, same_h))
    return out
