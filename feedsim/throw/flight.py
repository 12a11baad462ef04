"""One throw and catch (§3.1.2, §3.2, §5): free flight, sticking impact, rolling until settled.

Vectorised over N initial states ``(edge, R)``.  World frame ``F`` at the arm pivot, x along
the horizontal arm, y opposite gravity (``g < 0`` along y), arm surface the line ``y = h``.
Lengths m, times s, angles rad (CCW positive), rates rad/s, energies per unit mass (J/kg).

The throw is impulsive at ``theta = 0`` (eq. 5).  The catch assumes sticking impacts (eqs.
7-9): at every impact the impacting vertex stops, angular momentum about it is conserved, and
the part then rolls without slipping about that vertex, a pendulum under gravity, until another
vertex strikes the arm.  Rolling between impacts is solved exactly by energy conservation (no
time stepping): a vertex pivot with angular rate ``omega`` reaches the next edge in its
direction of rotation unless the centre of mass cannot climb over the pivot, in which case it
swings back to the other neighbouring edge.  A roll fast enough that the pivot would have to pull,
with the free part's pivot point accelerating away from the arm, leaves the pivot instead: free
flight (time search) to the next vertex impact, sticking as well.  The part has settled when it
lies flat on a stable edge with too little kinetic energy to roll over either vertex of that edge
(every later rocking impact only removes energy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.throw.part import ThrowPart

TWO_PI = 2.0 * math.pi
_CHUNK = 1024  # states per block in the first-impact grid search
_ANGLE_TOL = 1e-9  # rad: an orientation this close to an edge's rest orientation is "flat on it"


def _rot(angle: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Rotate ``xy`` ``(N, 2)`` by ``angle`` ``(N,)`` rad CCW."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]], axis=1)


def free_flight(
    part: ThrowPart, i: int, R: float, t: np.ndarray, *, h: float, theta_dot: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. 5-6 for one state: centre of mass ``(T, 3)`` = (x, y, phi) and vertices ``(T, m, 2)``.

    ``t``: ``(T,)`` times after release, s; ``phi`` is the rotation from the rest orientation.
    """
    t = np.asarray(t, dtype=float)
    hd = h + float(part.d[i])
    x = R - hd * theta_dot * t
    y = hd + R * theta_dot * t + 0.5 * g * t * t
    phi = theta_dot * t
    uv = part.edge_frame(i)
    c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
    xv = x[:, None] + c * uv[None, :, 0] - s * uv[None, :, 1]
    yv = y[:, None] + s * uv[None, :, 0] + c * uv[None, :, 1]
    return np.stack([x, y, phi], axis=1), np.stack([xv, yv], axis=2)


def sticking_impact(r: np.ndarray, v: np.ndarray, omega: np.ndarray, rho: float) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. 7-9: post-impact centre-of-mass velocity ``(N, 2)`` m/s and rate ``(N,)`` rad/s.

    Args:
        r: ``(N, 2)`` vector from the centre of mass to the impact vertex, m.
        v: ``(N, 2)`` pre-impact centre-of-mass velocity, m/s.
        omega: ``(N,)`` pre-impact angular rate, rad/s.
        rho: radius of gyration, m.
    """
    r = np.atleast_2d(r)
    v = np.atleast_2d(v)
    rho2 = rho * rho
    w_plus = (rho2 * omega + r[:, 1] * v[:, 0] - r[:, 0] * v[:, 1]) / (rho2 + np.sum(r * r, axis=1))
    v_plus = np.stack([r[:, 1] * w_plus, -r[:, 0] * w_plus], axis=1)
    return v_plus, w_plus


@dataclass(frozen=True)
class Impact:
    """The first impact after an impulsive release, per state (all arrays ``(N,)`` unless noted).

    Attributes:
        t_s: flight time, s (nan where the throw is invalid).
        vertex: hull index of the impacting vertex.
        psi: part orientation at impact, rad (rest orientation of the start edge + flight angle).
        com: ``(N, 2)`` centre of mass at impact, m.
        vel: ``(N, 2)`` pre-impact centre-of-mass velocity, m/s.
        omega: pre-impact angular rate, rad/s (= theta_dot).
        r: ``(N, 2)`` centre of mass to impact vertex, m.
        valid: False where a vertex of the resting edge starts downward (part not right of the pivot).
    """

    t_s: np.ndarray
    vertex: np.ndarray
    psi: np.ndarray
    com: np.ndarray
    vel: np.ndarray
    omega: np.ndarray
    r: np.ndarray
    valid: np.ndarray


def first_impact(
    part: ThrowPart, edge: np.ndarray, R: np.ndarray, *, h: float, theta_dot: float, g: float, n_grid: int = 64
) -> Impact:
    """First vertex to strike the arm after release from ``(edge, R)`` (vectorised eqs. 5-6).

    The earliest sign change of every vertex's height above the arm on an ``n_grid`` grid up to
    a bound on the flight time, refined by bisection and Newton steps to machine precision.
    """
    edge = np.asarray(edge, dtype=int)
    R = np.asarray(R, dtype=float)
    n, m = len(R), part.n_edges
    uv_all = part.edge_frames  # (m edges, m vertices, 2)
    uv = uv_all[edge]  # (N, m, 2)
    d = part.d[edge]
    hd = h + d
    vy0 = R * theta_dot
    t_max = (vy0 + np.sqrt(vy0 * vy0 + 2.0 * abs(g) * (d + part.radius_m))) / abs(g)

    def height(t: np.ndarray) -> np.ndarray:  # t (N, m) -> vertex heights above the arm (N, m)
        ph = theta_dot * t
        return d[:, None] + vy0[:, None] * t + 0.5 * g * t * t + uv[:, :, 0] * np.sin(ph) + uv[:, :, 1] * np.cos(ph)

    tg = t_max[:, None] * (np.arange(1, n_grid + 1) / n_grid)[None, :]  # (N, G)
    jstar = np.empty(n, dtype=int)
    crosses = np.empty((n, m), dtype=bool)
    for a in range(0, n, _CHUNK):  # blocks of states keep the (n, m, G) temporaries in cache
        b = min(n, a + _CHUNK)
        t_blk = tg[a:b]
        ph = theta_dot * t_blk
        hv = (
            (d[a:b, None] + vy0[a:b, None] * t_blk + 0.5 * g * t_blk * t_blk)[:, None, :]
            + uv[a:b, :, 0, None] * np.sin(ph)[:, None, :]
            + uv[a:b, :, 1, None] * np.cos(ph)[:, None, :]
        )  # (n_blk, m, G)
        below = hv <= 0.0
        below[:, :, -1] |= hv[:, :, -1] <= hv[:, :, -1].min(axis=1, keepdims=True)  # t_max bounds the flight
        js = np.argmax(below.any(axis=1), axis=1)  # first grid cell with a vertex below
        jstar[a:b] = js
        crosses[a:b] = below[np.arange(b - a), :, js]
    rows = np.arange(n)
    hi = np.broadcast_to(tg[rows, jstar][:, None], (n, m)).copy()
    lo = np.where(jstar > 0, tg[rows, np.maximum(jstar - 1, 0)], 0.0)[:, None] * np.ones((1, m))
    hlo = height(lo)
    crosses &= ~((lo == 0.0) & (hlo <= 1e-15))  # the resting edge's vertices start at zero height
    for _ in range(12):  # bisection narrows the bracket to 1/4096 of a grid cell ...
        mid = 0.5 * (lo + hi)
        hm = height(mid)
        up = hm > 0.0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    tr = 0.5 * (lo + hi)
    for _ in range(4):  # ... then Newton on the smooth height converges to machine precision
        ph = theta_dot * tr
        dh = vy0[:, None] + g * tr + theta_dot * (uv[:, :, 0] * np.cos(ph) - uv[:, :, 1] * np.sin(ph))
        tr = np.clip(tr - height(tr) / np.where(dh == 0.0, -1.0, dh), lo, hi)
    t_k = np.where(crosses, tr, np.inf)
    k = np.argmin(t_k, axis=1)
    t_f = t_k[rows, k]
    valid = np.isfinite(t_f)
    # resting-edge vertices must rise at release: x of both is > 0 (part right of the pivot)
    ul = uv_all[edge, edge, 0]
    valid &= (R + ul) > 0.0
    t_f = np.where(valid, t_f, np.nan)
    phi = theta_dot * t_f
    com = np.stack([R - hd * theta_dot * t_f, hd + vy0 * t_f + 0.5 * g * t_f * t_f], axis=1)
    vel = np.stack([-hd * theta_dot * np.ones(n), vy0 + g * t_f], axis=1)
    r = _rot(phi, uv[rows, k])
    psi = part.psi_rest[edge] + phi
    return Impact(t_f, k, psi, com, vel, np.full(n, float(theta_dot)), r, valid)


@dataclass(frozen=True)
class Settled:
    """Where rolling ends, per state (arrays ``(N,)``).

    Attributes:
        edge: the edge the part rests on (-1 where not settled).
        psi: final orientation, rad, continuous from the start (the net rotation is
            ``psi - psi_rest[start edge]``).
        com_x: centre-of-mass x at rest (the new throwing radius R1), m.
        impacts: number of impacts during rolling (the flight's first impact included).
        settled: False where ``max_events`` was reached first.
        mu_needed: with ``friction=True``, the largest tangential-to-normal force (rolling, sampled
            along each roll) or impulse (impacts) ratio the sticking/rolling model asked of the
            contact (``inf`` where the normal force would pull); else nan.
    """

    edge: np.ndarray
    psi: np.ndarray
    com_x: np.ndarray
    impacts: np.ndarray
    settled: np.ndarray
    mu_needed: np.ndarray


def _ratio(ft: np.ndarray, fn: np.ndarray) -> np.ndarray:
    """|tangential| / normal, ``inf`` where the normal component is not positive."""
    return np.where(fn > 0.0, np.abs(ft) / np.where(fn > 0.0, fn, 1.0), np.inf)


def _target(part: ThrowPart, k: np.ndarray, psi: np.ndarray, s: np.ndarray):
    """Edge reached rolling about vertex ``k`` in direction ``s`` (-1 CW, +1 CCW): edge, new contact, angle."""
    m = part.n_edges
    cw = s < 0
    j = np.where(cw, k, (k - 1) % m)
    q = np.where(cw, (k + 1) % m, (k - 1) % m)
    rest = part.psi_rest[j]
    d_cw = -np.minimum(np.mod(psi - rest + _ANGLE_TOL, TWO_PI) - _ANGLE_TOL, TWO_PI)
    d_ccw = np.mod(rest - psi + _ANGLE_TOL, TWO_PI) - _ANGLE_TOL
    delta = np.where(cw, np.minimum(d_cw, 0.0), np.maximum(d_ccw, 0.0))
    return j, q, delta


_LIFT_SAMPLES = 49  # points per roll at which the pivot's normal force is tested (then bisection)
_FLIGHT_GRID = 64  # grid cells of a secondary flight's impact search


def _pivot_normal(a_y0: np.ndarray, w0: np.ndarray, inertia: np.ndarray, rho2: float, ga: float, a_y: np.ndarray):
    """Normal force per unit mass at a rolling pivot when the centre of mass is ``a_y`` above it.

    Rolling without slipping about a fixed pivot from height ``a_y0`` at rate ``w0``:
    ``w^2 = w0^2 + 2 |g| (a_y0 - a_y) / I`` (energy) and the contact force F = a_com - g has the
    normal component ``|g| (rho^2 + a_y^2) / I - w^2 a_y`` (a function of the height alone).
    Also returns ``w^2`` (negative where the roll cannot reach ``a_y``).
    """
    w2 = w0 * w0 + 2.0 * ga * (a_y0 - a_y) / inertia
    return ga * (rho2 + a_y * a_y) / inertia - w2 * a_y, w2


def _separates(nf: np.ndarray, w2: np.ndarray, a_y: np.ndarray, ga: float) -> np.ndarray:
    """Where the part leaves a rolling pivot: the roll would need a pulling pivot (``nf < 0``) *and*
    the free part's pivot point accelerates away from the arm (``w^2 a_y > |g|``: the centripetal
    acceleration about the centre of mass beats gravity), so free flight is consistent.

    Between the two (``|g| (rho^2 + a_y^2) / I < w^2 a_y <= |g|``) neither rolling nor flight is
    consistent: a real contact slides there (Coulomb, finite friction); the model keeps rolling
    (a slightly pulling pivot, flagged by ``mu_needed = inf``).
    """
    return (nf < 0.0) & (w2 >= 0.0) & (w2 * a_y > ga)


def _liftoff(a: np.ndarray, ww: np.ndarray, inertia: np.ndarray, delta: np.ndarray, rho2: float, ga: float):
    """First rotation along a roll of ``delta`` (rad, signed) at which the part leaves its pivot.

    ``a``: ``(N, 2)`` pivot -> centre of mass at the start; ``ww``: ``(N,)`` rate at the start (its
    magnitude is used; the motion is in the direction of ``delta``).  The arm cannot pull, so where
    :func:`_separates` holds the part leaves the pivot and flies.  Returns ``lift`` ``(N,)`` bool and
    ``d_lift`` ``(N,)`` the rotation at lift-off (rad).  The condition is tested at ``_LIFT_SAMPLES``
    points along the roll, then bisected to ~1e-13 rad.
    """
    n = len(delta)
    f = np.linspace(0.0, 1.0, _LIFT_SAMPLES)[None, :]
    dd = delta[:, None] * f  # (N, S)
    c, s = np.cos(dd), np.sin(dd)
    ay = s * a[:, 0, None] + c * a[:, 1, None]
    nf, w2 = _pivot_normal(a[:, 1, None], np.abs(ww)[:, None], inertia[:, None], rho2, ga, ay)
    neg = _separates(nf, w2, ay, ga)
    lift = neg.any(axis=1)
    i = np.argmax(neg, axis=1)
    d_lift = np.zeros(n)
    b = np.flatnonzero(lift & (i > 0))  # lift-off inside the roll: bisect between two samples
    if b.size:
        hi, lo = dd[b, i[b]], dd[b, i[b] - 1]
        ab, wb, ib = a[b], np.abs(ww[b]), inertia[b]
        for _ in range(48):
            mid = 0.5 * (lo + hi)
            aym = np.sin(mid) * ab[:, 0] + np.cos(mid) * ab[:, 1]
            nm, w2m = _pivot_normal(ab[:, 1], wb, ib, rho2, ga, aym)
            bad = _separates(nm, w2m, aym, ga)
            hi = np.where(bad, mid, hi)
            lo = np.where(bad, lo, mid)
        d_lift[b] = hi
    return lift, d_lift


def _flight_impact(part: ThrowPart, com: np.ndarray, vel: np.ndarray, psi: np.ndarray, w: np.ndarray, g: float):
    """The next vertex to strike the arm (the line y = 0) in a free flight of the part.

    ``com`` ``(N, 2)`` centre of mass (m, y above the arm), ``vel`` ``(N, 2)`` m/s, ``psi``, ``w``
    ``(N,)`` orientation and rate at t = 0.  Vertices at (or within 1e-12 m of) the arm at t = 0
    (the pivot that just lifted off) are counted only once they have risen above it.
    Returns the time ``(N,)`` s and the vertex ``(N,)``.
    """
    H = part.hull
    n, m = len(psi), part.n_edges
    ga = abs(g)
    lowest = float(np.min(part.d))  # the hull reaches at least this far below the centre of mass
    t_max = (vel[:, 1] + np.sqrt(vel[:, 1] ** 2 + 2.0 * ga * np.maximum(com[:, 1] - lowest, 0.0))) / ga
    t_max = np.maximum(t_max, 1e-9) * 1.001

    def height(t: np.ndarray) -> np.ndarray:  # (N, m) or (N, m, G) times -> vertex heights
        ex = (slice(None),) + (None,) * (t.ndim - 1)
        ph = psi[ex] + w[ex] * t
        hx = H[:, 0].reshape((1, m) + (1,) * (t.ndim - 2))
        hy = H[:, 1].reshape((1, m) + (1,) * (t.ndim - 2))
        return com[:, 1][ex] + vel[:, 1][ex] * t + 0.5 * g * t * t + np.sin(ph) * hx + np.cos(ph) * hy

    tg = t_max[:, None, None] * (np.arange(0, _FLIGHT_GRID + 1) / _FLIGHT_GRID)[None, None, :]
    hv = height(np.broadcast_to(tg, (n, m, _FLIGHT_GRID + 1)))
    start_on = hv[:, :, 0] <= 1e-12  # (N, m): vertices on the arm at the lift-off
    risen = np.cumsum(hv > 1e-12, axis=2) > 0
    below = (hv <= 0.0) & (~start_on[:, :, None] | risen)
    below[:, :, 0] = False
    below[:, :, -1] |= True  # t_max bounds the flight (a vertex is below by then)
    js = np.argmax(below.any(axis=1), axis=1)  # first grid point with a vertex below
    rows = np.arange(n)
    crosses = below[rows, :, js]
    hi = np.broadcast_to(tg[rows, 0, js][:, None], (n, m)).copy()
    lo = np.broadcast_to(tg[rows, 0, js - 1][:, None], (n, m)).copy()
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        up = height(mid) > 0.0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    t_k = np.where(crosses, hi, np.inf)
    k = np.argmin(t_k, axis=1)
    return t_k[rows, k], k


def roll(
    part: ThrowPart,
    k: np.ndarray,
    psi: np.ndarray,
    px: np.ndarray,
    omega: np.ndarray,
    *,
    g: float,
    max_events: int = 200,
    friction: bool = False,
    liftoff: bool = True,
) -> Settled:
    """Roll without slipping about vertex ``k`` (at world x ``px``, on the arm) until settled.

    The arm pushes and cannot pull: where rolling about the pivot would need a negative normal
    force (a fast roll, ``w^2 a_y > |g| (rho^2 + a_y^2) / I``) the part lifts off the pivot and flies
    freely until its next vertex strikes the arm; that impact is sticking too (eqs. 7-9 with the
    flight's velocity) and rolling resumes about the new vertex.

    Args:
        k: ``(N,)`` hull index of the pivot vertex.
        psi: ``(N,)`` orientation, rad.
        px: ``(N,)`` world x of the pivot, m.
        omega: ``(N,)`` angular rate right after the pivot's impact, rad/s.
        friction: also compute :attr:`Settled.mu_needed` (slower).
        liftoff: ``False`` keeps the part on its pivot whatever the normal force (a pulling pivot:
            the rolling model without lift-off, for comparison).
    """
    H = part.hull
    rho2 = part.rho_m**2
    stable = part.stable
    d = part.d
    ga = abs(g)
    n = len(k)
    k = np.asarray(k, dtype=int).copy()
    psi = np.asarray(psi, dtype=float).copy()
    px = np.asarray(px, dtype=float).copy()
    w = np.asarray(omega, dtype=float).copy()
    edge_out = np.full(n, -1)
    impacts = np.ones(n, dtype=int)
    active = np.ones(n, dtype=bool)
    mu_need = np.zeros(n) if friction else np.full(n, np.nan)
    fr = np.linspace(0.0, 1.0, 9)
    for _ in range(max_events):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        kk, ps, ww = k[idx], psi[idx], w[idx]
        hk = H[kk]
        a = -_rot(ps, hk)  # pivot -> centre of mass, world
        inertia = rho2 + np.sum(hk * hk, axis=1)
        s = np.sign(ww)
        s = np.where(s == 0, np.where(a[:, 0] > 0, -1.0, 1.0), s)
        j, q, delta = _target(part, kk, ps, s)
        delta0 = delta
        a_land = _rot(delta, a)
        beta0 = np.arctan2(a[:, 1], a[:, 0]) - 0.5 * math.pi
        beta1 = beta0 + delta
        lk = np.sqrt(np.sum(a * a, axis=1))
        apex = np.where(beta0 * beta1 < 0.0, lk, np.maximum(a[:, 1], a_land[:, 1]))
        blocked = 0.5 * inertia * ww * ww < ga * (apex - a[:, 1])
        if blocked.any():
            s = np.where(blocked, -s, s)
            j2, q2, delta2 = _target(part, kk, ps, s)
            j, q, delta = np.where(blocked, j2, j), np.where(blocked, q2, q), np.where(blocked, delta2, delta)
            a_land = _rot(delta, a)
        # lift-off: the first point of the roll (or of a blocked roll's excursion up and back) where the
        # pivot would have to pull; the rate there has the sign of the motion
        lift = np.zeros(len(idx), dtype=bool)
        d_lift = np.zeros(len(idx))
        s_lift = s
        if liftoff:
            lift, d_lift = _liftoff(a, ww, inertia, delta, rho2, ga)
            if blocked.any():
                d_ex = np.where(beta0 * (beta0 + delta0) < 0.0, -beta0, delta0)
                lift_ex, d_ex_l = _liftoff(a, ww, inertia, np.where(blocked, d_ex, 0.0), rho2, ga)
                lift_ex &= blocked
                d_lift = np.where(lift_ex, d_ex_l, d_lift)
                s_lift = np.where(lift_ex, -s, s)
                lift = lift | lift_ex
        w2 = ww * ww + 2.0 * ga * (a[:, 1] - a_land[:, 1]) / inertia
        w_land = s * np.sqrt(np.maximum(w2, 0.0))
        ps_new = ps + delta
        hq = H[q]
        qx = px[idx] + _rot(ps_new, hq - hk)[:, 0]
        kappa = (rho2 + np.sum(hq * hk, axis=1)) / (rho2 + np.sum(hq * hq, axis=1))
        w_post = kappa * w_land
        if friction:
            # rolling about the pivot: contact force per unit mass F = a_com - g along the path
            for f in fr:
                af = _rot(f * np.where(lift, d_lift, delta), a)
                w2f = np.maximum(ww * ww + 2.0 * ga * (a[:, 1] - af[:, 1]) / inertia, 0.0)
                wdot = g * af[:, 0] / inertia
                acc = wdot[:, None] * np.stack([-af[:, 1], af[:, 0]], axis=1) - w2f[:, None] * af
                mu_need[idx] = np.maximum(mu_need[idx], _ratio(acc[:, 0], acc[:, 1] + ga))
            # the impact at q: impulse = change of centre-of-mass velocity (q sticks; or both stop)
            aq = -_rot(ps_new, hq)
            al = _rot(delta, a)
            v_minus = w_land[:, None] * np.stack([-al[:, 1], al[:, 0]], axis=1)
            w_after = np.where(kappa <= 0.0, 0.0, w_post)
            v_plus = w_after[:, None] * np.stack([-aq[:, 1], aq[:, 0]], axis=1)
            jmp = v_plus - v_minus
            mu_need[idx] = np.where(lift, mu_need[idx], np.maximum(mu_need[idx], _ratio(jmp[:, 0], jmp[:, 1])))
        impacts[idx] += 1
        psi[idx] = ps_new
        # flat on edge j now; the new pivot is q unless the impact stops the part on the edge
        stops = kappa <= 0.0
        st = stable[j]
        ke = 0.5 * (rho2 + np.sum(hq * hq, axis=1)) * w_post * w_post
        bar_q = ga * (np.sqrt(np.sum(hq * hq, axis=1)) - d[j])
        bar_k = ga * (np.sqrt(np.sum(hk * hk, axis=1)) - d[j])
        done = st & (stops | (ke < np.minimum(bar_q, bar_k)))
        # unstable edge, stopped: tip from rest about the vertex on the centre of mass's side
        ur = part.u_r[j]
        tip_k = np.where(ur <= 0.0, (j + 1) % part.n_edges, j)
        left_v = j  # V^j is the left vertex of edge j
        left_x = np.where(q == left_v, qx, px[idx])
        tip_x = np.where(tip_k == left_v, left_x, left_x + (part.u_r[j] - part.u_l[j]))
        new_k = np.where(stops & ~st, tip_k, q)
        new_px = np.where(stops & ~st, tip_x, qx)
        new_w = np.where(stops, 0.0, w_post)
        if lift.any():
            # free flight from the lift-off to the next vertex impact, which sticks (eqs. 7-9)
            li = np.flatnonzero(lift)
            dl = d_lift[li]
            al = _rot(dl, a[li])
            _, w2l = _pivot_normal(a[li, 1], ww[li], inertia[li], rho2, ga, al[:, 1])
            wl = s_lift[li] * np.sqrt(np.maximum(w2l, 0.0))
            com0 = np.stack([px[idx[li]] + al[:, 0], al[:, 1]], axis=1)
            vel0 = wl[:, None] * np.stack([-al[:, 1], al[:, 0]], axis=1)
            ps_l = ps[li] + dl
            tf, kv = _flight_impact(part, com0, vel0, ps_l, wl, g)
            vel_i = vel0 + np.stack([np.zeros_like(tf), g * tf], axis=1)
            com_i = com0 + vel0 * tf[:, None] + np.stack([np.zeros_like(tf), 0.5 * g * tf * tf], axis=1)
            ps_i = ps_l + wl * tf
            r_i = _rot(ps_i, H[kv])
            v_p, w_p = sticking_impact(r_i, vel_i, wl, part.rho_m)
            if friction:
                jmp = v_p - vel_i
                mu_need[idx[li]] = np.maximum(mu_need[idx[li]], _ratio(jmp[:, 0], jmp[:, 1]))
            new_k[li], new_px[li], new_w[li] = kv, com_i[:, 0] + r_i[:, 0], w_p
            ps_new[li] = ps_i
            done[li] = False
            psi[idx] = ps_new
        k[idx] = new_k
        px[idx] = new_px
        w[idx] = new_w
        edge_out[idx[done]] = j[done]
        active[idx[done]] = False
    # centre of mass x: pivot + (pivot -> com)
    com_x = px - _rot(psi, H[k])[:, 0]
    settled = ~active
    return Settled(np.where(settled, edge_out, -1), psi, com_x, impacts, settled, mu_need)


@dataclass(frozen=True)
class ThrowOutcome:
    """A throw and catch from N states ``(edge0, R0)`` (arrays ``(N,)``).

    Attributes:
        edge1, r1_m: resting edge and throwing radius after the catch (-1 / nan where invalid).
        jog: True for a jog (same edge, zero net rotation), False for a flip.
        rotation_rad: net rotation during flight and rolling, rad.
        valid: the throw is defined (``R0 >= R_grasp`` is checked by the caller) and settled.
        impact: the first impact of the flight.
        omega_plus: rate right after the first impact, rad/s.
        impacts: impacts until settled.
        mu_needed: with ``friction=True``, the largest friction ratio the catch asked for (first
            impact, rolling and later impacts); a catch needing more than the arm's mu slips.
    """

    edge1: np.ndarray
    r1_m: np.ndarray
    jog: np.ndarray
    rotation_rad: np.ndarray
    valid: np.ndarray
    impact: Impact
    omega_plus: np.ndarray
    impacts: np.ndarray
    mu_needed: np.ndarray


def throw(
    part: ThrowPart,
    edge0: np.ndarray,
    r0: np.ndarray,
    *,
    h: float,
    theta_dot: float,
    g: float,
    friction: bool = False,
    liftoff: bool = True,
) -> ThrowOutcome:
    """Throw (impulsive, eq. 5) and catch (eqs. 7-9 and rolling) from every ``(edge0, r0)``.

    ``friction``: also report the friction ratio the catch needs (:attr:`ThrowOutcome.mu_needed`).
    ``liftoff``: see :func:`roll` (``False``: the rolling model without lift-off, for comparison).
    """
    edge0 = np.atleast_1d(np.asarray(edge0, dtype=int))
    r0 = np.atleast_1d(np.asarray(r0, dtype=float))
    edge0, r0 = np.broadcast_arrays(edge0, r0)
    imp = first_impact(part, edge0, r0, h=h, theta_dot=theta_dot, g=g)
    ok = imp.valid
    r = np.where(ok[:, None], imp.r, 0.0)
    vel = np.where(ok[:, None], imp.vel, 0.0)
    v_plus, w_plus = sticking_impact(r, vel, imp.omega, part.rho_m)
    px = np.where(ok, imp.com[:, 0] + r[:, 0], 0.0)
    psi0 = np.where(ok, imp.psi, part.psi_rest[edge0])
    st = roll(part, imp.vertex, psi0, px, w_plus, g=g, friction=friction, liftoff=liftoff)
    valid = ok & st.settled
    rotation = st.psi - part.psi_rest[edge0]
    edge1 = np.where(valid, st.edge, -1)
    jog = valid & (edge1 == edge0) & (np.abs(rotation) < math.pi)
    mu_needed = st.mu_needed
    if friction:
        jmp = v_plus - vel
        mu_needed = np.maximum(mu_needed, _ratio(jmp[:, 0], jmp[:, 1]))
    return ThrowOutcome(
        edge1, np.where(valid, st.com_x, np.nan), jog, rotation, valid, imp, w_plus, st.impacts, mu_needed
    )
