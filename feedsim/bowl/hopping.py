"""Section 4: hopping parts.  A part moves up the track in hops: per vibration cycle it flies an
effective jump distance d_j and then slides d_s (Boothroyd's motion modulus, Fig. 17).  In the
worst case a pose jumps from the last safe placement before an unsafe stretch and so escapes a trap
whose unsafe stretch is not longer than d_j.

For the solution trap T^s(alpha) = T(alpha, F^s(alpha)) and each pose P_i other than the fed one:
 1. the unsafe apex positions x0 form disjoint intervals (``traps.unsafe_intervals``, exact; all
    four kinds together: forward, backward and both topples, so A_i = A_i^ff u A_i^fb u A_i^ta u A_i^tb);
 2. *eliminating false safety*: a safe gap shorter than d_s between two unsafe intervals is merged
    into them (wherever the part lands in it, its slide carries it into the next unsafe stretch);
 3. alpha is jump-unsafe for P_i (P_i is still rejected) iff the longest merged unsafe interval is
    longer than d_j.
alpha is *jump-valid* (Def. 6) iff it is jump-unsafe for every pose but P^s(alpha); A^s is the set
of jump-valid alphas.  Distances are along the track (x), metres; x0 moves relative to the part by
exactly the part's displacement relative to the track.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import shapely.geometry as sg

from feedsim.bowl.conveying import G
from feedsim.bowl.track import TRAP_DRIVE  # the straight track's trap drive (accel_g, freq_hz, angle_rad)
from feedsim.bowl.traps import BETA_TOL_RAD, AlphaSolution, Design, unsafe_intervals

__all__ = ["TRAP_DRIVE"]  # re-exported: callers read hopping.TRAP_DRIVE

# The fed pose's cap (most_robust, robust_dynamic, vtrap design's --fed-wall-gap/--fed-yaw defaults): a trap
# must still pass the fed pose with its wall contact this far off the wall and turned by +- this angle
FED_WALL_GAP_M = 0.0005
FED_YAW_RAD = float(np.deg2rad(1.0))


def merge_false_safety(intervals: list[tuple[float, float]], slide_m: float) -> list[tuple[float, float]]:
    """Merge safe gaps shorter than ``slide_m`` that lie between two unsafe intervals (sorted input)."""
    out: list[tuple[float, float]] = []
    for a, b in intervals:
        if out and a - out[-1][1] < slide_m:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def longest_unsafe(intervals: list[tuple[float, float]]) -> float:
    """Length of the longest interval (0 for none), metres."""
    return max((b - a for a, b in intervals), default=0.0)


@dataclass(frozen=True)
class JumpCheck:
    """Jump analysis of one solution trap.

    Attributes:
        alpha, beta: the trap T^s(alpha) (radians).
        fed_pose: P^s(alpha).
        jump_valid: every other pose is still rejected when hopping.
        longest_unsafe_m: per other pose id, its longest merged unsafe stretch (m).
        escapes: ids of poses that can jump the trap (longest stretch <= d_j).
    """

    alpha: float
    beta: float
    fed_pose: int
    jump_valid: bool
    longest_unsafe_m: dict[int, float]
    escapes: tuple[int, ...]


def _per_pose(value: float | Mapping[int, float], pid: int) -> float:
    """``value`` itself, or its entry for pose ``pid`` (0 where a mapping has none)."""
    if isinstance(value, Mapping):
        return float(value.get(pid, 0.0))
    return float(value)


def check_solution(
    design: Design,
    sol: AlphaSolution,
    jump_m: float | Mapping[int, float],
    slide_m: float | Mapping[int, float],
    beta: float | None = None,
) -> JumpCheck:
    """Def. 6 for one trap T(alpha, beta) of Sigma (default beta = F^s(alpha) = ``sol.beta_max``).

    ``jump_m``, ``slide_m``: one d_j, d_s for every pose, or per pose id (the MuJoCo-measured motion of
    each pose, :func:`feedsim.bowl.plant.measure_hop_distances`; a pose missing from the mapping gets 0).
    """
    b = sol.beta_max if beta is None else float(beta)
    longest: dict[int, float] = {}
    escapes = []
    for prep in design.preps:
        pid = prep.pose.id
        if pid == sol.pose or not prep.on_track:
            continue
        iv = [(lo, hi) for lo, hi, _ in unsafe_intervals(prep, sol.alpha, b)]
        merged = merge_false_safety(iv, _per_pose(slide_m, pid))
        L = longest_unsafe(merged)
        longest[pid] = L
        if not L > _per_pose(jump_m, pid):
            escapes.append(pid)
    return JumpCheck(sol.alpha, b, int(sol.pose), not escapes, longest, tuple(escapes))


@dataclass(frozen=True)
class JumpSolution:
    """One jump-valid alpha of A^s and the betas of Sigma that still feed with hopping parts.

    Attributes:
        pose: the fed pose P^s(alpha); alpha: radians.
        beta_min: the smallest beta of [F^s_min, F^s(alpha)] at which T(alpha, beta) is jump-valid
            (radians; raised above the quasi-static beta_min where a rejected pose's stretch is jumpable
            there), located to ``beta_tolerance_rad`` (a bracket [beta_min - tol, beta_min] holds the
            true end); beta_max: F^s(alpha), unchanged (the jump check holds there).
        beta_tolerance_rad: the bracket width reached (<= the tolerance asked; 0 where beta_min is the
            quasi-static end itself).
        bisections: jump checks spent on locating beta_min.
    """

    pose: int
    alpha: float
    beta_min: float
    beta_max: float
    beta_tolerance_rad: float
    bisections: int

    def as_dict(self) -> dict:
        """JSON form (a row of ``vtrap design --jump --json`` field ``solutions``)."""
        return {"pose": self.pose, "alpha": self.alpha, "beta_min": self.beta_min, "beta_max": self.beta_max}


def jump_valid_set(
    design: Design,
    jump_m: float | Mapping[int, float],
    slide_m: float | Mapping[int, float] = 0.0,
    *,
    tol_rad: float | None = None,
) -> list[JumpSolution]:
    """A^s on the design's alpha samples (Def. 6) and, per jump-valid alpha, the betas still feeding.

    An alpha is kept iff T^s(alpha) = T(alpha, F^s(alpha)) is jump-valid (:func:`check_solution`).  Its
    beta_min is then raised to the smallest jump-valid beta, by bisection on beta in
    [sol.beta_min, sol.beta_max] until the bracket is <= ``tol_rad`` (default
    :data:`feedsim.bowl.traps.BETA_TOL_RAD`, the design's stated beta tolerance: about 31 halvings of a
    1.3 rad interval to 1e-9 rad).  Jump-validity is taken as monotone in beta within Sigma's strip (a
    larger beta opens the cone's right edge further, so no unsafe stretch of a rejected pose shrinks).
    ``jump_m``, ``slide_m``: one d_j, d_s (m, finite, >= 0) or per pose id.
    """
    tol = BETA_TOL_RAD if tol_rad is None else float(tol_rad)
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError("tol_rad must be finite and > 0")
    vals = [*(jump_m.values() if isinstance(jump_m, Mapping) else [jump_m])]
    vals += [*(slide_m.values() if isinstance(slide_m, Mapping) else [slide_m])]
    if not all(np.isfinite(v) and v >= 0 for v in vals):
        raise ValueError("jump and slide distances must be finite and >= 0")
    out = []
    for s in design.solutions:
        if not check_solution(design, s, jump_m, slide_m).jump_valid:
            continue
        lo, hi, n = float(s.beta_min), float(s.beta_max), 0
        if check_solution(design, s, jump_m, slide_m, beta=lo).jump_valid:
            out.append(JumpSolution(int(s.pose), float(s.alpha), lo, hi, 0.0, 0))
            continue
        while hi - lo > tol:  # lo not jump-valid, hi jump-valid
            m = 0.5 * (lo + hi)
            if m <= lo or m >= hi:  # float resolution reached
                break
            n += 1
            if check_solution(design, s, jump_m, slide_m, beta=m).jump_valid:
                hi = m
            else:
                lo = m
        out.append(JumpSolution(int(s.pose), float(s.alpha), hi, float(s.beta_max), hi - lo, n))
    return out


def perturbed_pose(pose, *, wall_gap_m: float = 0.0, yaw_rad: float = 0.0):
    """``pose`` turned by ``yaw_rad`` about C_i, then moved across the track until its wall contact is
    ``wall_gap_m`` off the wall: a part that does not hug the wall exactly.

    The wall contact is the pose's wall edge (the projected hull's edge on y = 0), not its floor
    features: a part whose floor face stops short of the wall (the chamfered peg lying on an octagon
    facet touches the wall with the facet beside it; its floor face begins 3.25 mm out) stays that far
    out.  Turned, the part touches the wall with one end of that edge (the lower rotated endpoint: exact
    while ``yaw_rad`` is below the hull's exterior angles there), so a turn about C_i against the wall is
    a turn about the edge's end.  Positive yaw turns +x towards +y (counter-clockwise seen from above)."""
    from feedsim.bowl.poses import FloorFeatures, TrackPose

    c = pose.com_xy
    cs, sn = np.cos(yaw_rad), np.sin(yaw_rad)
    rot = np.array([[cs, -sn], [sn, cs]])
    f = pose.features

    def move(a):
        return (np.asarray(a, float) - c) @ rot.T + c

    polys = [move(q) for q in f.polygons]
    holes = [tuple(move(h) for h in hs) for hs in f.holes]
    segs = [move(q) for q in f.segments]
    pts = [move(q) for q in f.points]
    wall = move(pose.wall_edge)
    dy = wall_gap_m - float(wall[:, 1].min())
    sh = np.array([0.0, dy])
    feats = FloorFeatures(
        tuple(q + sh for q in polys),
        tuple(tuple(h + sh for h in hs) for hs in holes),
        tuple(q + sh for q in segs),
        tuple(q + sh for q in pts),
    )
    com = pose.com + np.array([0.0, dy, 0.0])
    return TrackPose(pose.id, pose.floor_normal, pose.transform, com, feats, wall + sh, pose.multiplicity)


def fed_pose_margin_beta(design: Design, sol: AlphaSolution, *, wall_gap_m: float, yaw_rad: float) -> float:
    """The fed pose's critical beta at ``sol.alpha`` when it is off the wall by ``wall_gap_m`` and turned by
    +-``yaw_rad`` (the smallest of the three cases)."""
    from feedsim.bowl.traps import critical_beta, prepare

    prep = next(p for p in design.preps if p.pose.id == sol.pose)
    out = np.inf
    for yaw in (-yaw_rad, 0.0, yaw_rad):
        pp = perturbed_pose(prep.pose, wall_gap_m=wall_gap_m, yaw_rad=yaw)
        out = min(out, critical_beta(prepare(pp, prep.width_m), sol.alpha, design.beta_range[1]))
    return float(out)


def most_robust(
    design: Design,
    *,
    wall_gap_m: float = FED_WALL_GAP_M,
    yaw_rad: float = FED_YAW_RAD,
    candidates: int = 36,
    jump_m: float | Mapping[int, float] = 0.0,
    slide_m: float | Mapping[int, float] = 0.0,
) -> tuple[AlphaSolution, JumpCheck] | None:
    """The trap least likely to misfeed on a vibrating track, among Sigma's solutions.

    Two ways a quasi-static design fails in MuJoCo (``docs/bowl.md``): a rejected pose slips across a
    short unsafe stretch (the part advances in steps), and the fed pose falls because it is not
    exactly against the wall (a V-trap's apex sits on the wall; at small alpha the fed pose's
    critical beta drops from 2.85 to 1.55 rad for the l-block 0.5 mm off the wall).  So: the fed pose
    must still pass when ``wall_gap_m`` off the wall and turned by +-``yaw_rad`` (beta capped there),
    beta is the middle of what is left of Sigma, and among those traps the one whose rejected poses'
    shortest "longest unsafe stretch" (the largest jump it tolerates, section 4) is longest wins.
    ``candidates``: at most this many solutions, evenly spread over Sigma's alphas, are tried.

    Hop-aware (section 4 with measured distances): with ``jump_m``/``slide_m`` (one value or per pose
    id) a candidate must be jump-valid at its beta (safe gaps shorter than d_s merged, every rejected
    pose's longest stretch > its d_j), and the score is the smallest margin min_i (L_i - d_j,i) over the
    rejected poses instead of min_i L_i (the two agree for d_j = d_s = 0).
    """
    sols = design.solutions
    if len(sols) > candidates:
        sols = [sols[int(round(k))] for k in np.linspace(0, len(sols) - 1, candidates)]
    best: tuple[float, AlphaSolution, JumpCheck] | None = None
    for s in sols:
        cap = fed_pose_margin_beta(design, s, wall_gap_m=wall_gap_m, yaw_rad=yaw_rad)
        hi = min(s.beta_max, cap)
        if hi <= s.beta_min:
            continue
        chk = check_solution(design, s, jump_m, slide_m, beta=0.5 * (s.beta_min + hi))
        if not chk.jump_valid:
            continue
        score = min((L - _per_pose(jump_m, pid) for pid, L in chk.longest_unsafe_m.items()), default=np.inf)
        if best is None or score > best[0]:
            best = (score, s, chk)
    return None if best is None else (best[1], best[2])


def overhang_depth(prep, alpha: float, beta: float, samples: int = 41) -> float:
    """How far C_i lies outside its support in the worst placement of T(alpha, beta), metres.

    Over each finite unsafe x0 interval (``samples`` evenly spaced interior placements), the distance
    from C_i to the convex hull of the floor features left outside the open trap cone; infinite when a
    placement leaves no support at all, 0 for a pose the trap passes.  The quasi-static topple test only
    asks whether C_i is outside (distance > 0); on the vibrating track a part tips over the support
    edge like an inverted pendulum, theta(t) = (e / h) (cosh(t / tau) - 1), so an overhang e of a tenth of
    a millimetre takes several drive cycles to tip the part and it can slide out of the stretch first
    (``docs/bowl.md``: the poses that crossed their trap in MuJoCo are exactly those with e < 0.5 mm).
    """
    from feedsim.bowl.traps import unsafe_intervals

    feats = prep.features.geometry()
    pt = sg.Point(prep.c)
    worst = 0.0
    for lo, hi, _ in unsafe_intervals(prep, alpha, beta):
        if not (np.isfinite(lo) and np.isfinite(hi)):
            return float("inf")
        for x0 in np.linspace(lo, hi, samples + 2)[1:-1]:
            apex = np.array([x0, 0.0])
            cone = sg.Polygon(
                [
                    apex,
                    apex + 10.0 * np.array([-np.cos(alpha), np.sin(alpha)]),
                    apex + 10.0 * np.array([-np.cos(beta), np.sin(beta)]),
                ]
            )
            rest = feats.difference(cone)
            if rest.is_empty:
                return float("inf")
            worst = max(worst, float(rest.convex_hull.distance(pt)))
    return worst


# --- dynamic topple criterion -----------------------------------------------------------------------------
G_M_S2 = G  # m/s^2 (conveying.G: the one definition)
TIP_ANGLE_RAD = 0.1  # tilt taken as "tipped": docs/bowl.md (parts that crossed never tilted > 0.03 rad)
TIP_SAFETY = 2.0  # required tip_ratio of a reliable rejection (dwell time / tipping time)
PROFILE_SAMPLES = 15  # overhang samples per unsafe interval


def gyration_track(part, pose) -> np.ndarray:
    """The part's inertia about C per unit mass in track axes, (3, 3), m^2 (``part``: a Part3D)."""
    R = np.asarray(pose.transform)[:3, :3]
    return R @ (np.asarray(part.inertia_com) / float(part.mass_kg)) @ R.T


def overhang_profile(prep, alpha: float, beta: float, samples: int = PROFILE_SAMPLES) -> list[dict]:
    """Signed overhang of C_i along each unsafe x0 interval of T(alpha, beta), in the order the part meets it.

    Per finite unsafe interval: ``x0`` ((n,) apex positions from the interval's upper end, where the part
    enters, down to its lower end), ``e`` ((n,) distance from C_i to the convex hull of the floor features
    outside the open trap cone, positive outside, negative inside; +inf where nothing is left), ``pivot``
    ((2,) unit direction of the hull edge nearest C_i at the deepest sample: the edge the part tips
    about) and ``kind``.  Vectorised over the samples with shapely.
    """
    import shapely
    import shapely.ops

    feats = prep.features.geometry()
    pt = sg.Point(prep.c)
    d_l = np.array([-np.cos(alpha), np.sin(alpha)])
    d_r = np.array([-np.cos(beta), np.sin(beta)])
    out = []
    for lo, hi, kind in unsafe_intervals(prep, alpha, beta):
        if not (np.isfinite(lo) and np.isfinite(hi)):
            continue
        x0 = hi - (np.arange(samples) + 0.5) * (hi - lo) / samples
        cones = [
            sg.Polygon([(x, 0.0), (x + 10.0 * d_l[0], 10.0 * d_l[1]), (x + 10.0 * d_r[0], 10.0 * d_r[1])]) for x in x0
        ]
        rest = shapely.difference(feats, np.array(cones, dtype=object))
        hulls = shapely.convex_hull(rest)
        empty = shapely.is_empty(hulls)
        inside = shapely.contains(hulls, pt)
        dist = np.where(inside, -shapely.distance(shapely.boundary(hulls), pt), shapely.distance(hulls, pt))
        e = np.where(empty, np.inf, dist)
        k = int(np.argmax(np.where(np.isfinite(e), e, -np.inf))) if np.isfinite(e).any() else 0
        pivot = np.array([1.0, 0.0])
        if not empty[k] and e[k] > 0:
            q = np.asarray(shapely.ops.nearest_points(hulls[k], pt)[0].coords)[0]
            n = prep.c - q
            if np.linalg.norm(n) > 0:
                n = n / np.linalg.norm(n)
                pivot = np.array([-n[1], n[0]])
        out.append({"x0": x0, "e": e, "pivot": pivot, "kind": kind, "length_m": float(hi - lo)})
    return out


def normal_accel(t: np.ndarray, accel_g: float, freq_hz: float, angle_rad: float, slope_rad: float = 0.0):
    """Apparent gravity normal to the track floor under the drive, m/s^2 (>= 0: no pull off the floor).

    The track accelerates A g sin(omega t) along a line ``angle_rad`` above the floor, so the part's normal
    load is g (cos(slope) + A sin(angle) sin(omega t)) per unit mass (0.15 g to 1.85 g at 2.5 g, 20 degrees).
    """
    w = 2 * np.pi * freq_hz
    return np.maximum(0.0, G_M_S2 * (np.cos(slope_rad) + accel_g * np.sin(angle_rad) * np.sin(w * t)))


@dataclass(frozen=True)
class TipCheck:
    """The dynamic topple check of one rejected pose crossing T(alpha, beta) at speed v.

    Attributes:
        pose: pose id.
        overhang_m: largest overhang of C_i over the interval the part tips fastest in (inf: no support).
        stretch_m: that interval's length (m); dwell_s: its length / v.
        tip_time_s: time from entering it to a tilt of :data:`TIP_ANGLE_RAD` in the slowest drive phase
            (inf: not reached before the part leaves it).
        tilt_at_exit_rad: the slowest phase's tilt when it leaves (linearised; large values capped at 10).
        tip_ratio: dwell_s / tip_time_s where it tips in time, else tilt_at_exit_rad / TIP_ANGLE_RAD (< 1):
            continuous at 1, the boundary of a rejection; >= :data:`TIP_SAFETY` counts as reliable.
        tau_s: the pendulum time constant sqrt(I_pivot / (m g h)) at the deepest overhang.
    """

    pose: int
    overhang_m: float
    stretch_m: float
    dwell_s: float
    tip_time_s: float
    tilt_at_exit_rad: float
    tip_ratio: float
    tau_s: float
    kind: str

    @property
    def reliable(self) -> bool:
        return self.tip_ratio >= TIP_SAFETY


_BLOCK = 64  # integrate_tilt evaluates the drive this many steps at a time


def _first_step_past(k: int, j: int, dt: float, dwell_s: float, n: int) -> int:
    """The smallest step k' > k whose time k' dt lies in a sample after ``j`` (as the loop indexes
    samples: int(k' dt / dwell * n)); exponential search then bisection, so float rounding at huge k
    cannot stall it."""

    def past(kk: int) -> bool:
        return min(int(kk * dt / dwell_s * n), n - 1) > j

    lo = k  # not past
    hi = max(k + 1, int(np.ceil((j + 1) * dwell_s / (n * dt))))
    stride = 1
    while not past(hi):
        lo, hi = hi, hi + stride
        stride *= 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if past(mid):
            hi = mid
        else:
            lo = mid
    return hi


def integrate_tilt(
    e_over_h: np.ndarray, dwell_s: float, rate2, period_s: float, phases: int = 8
) -> tuple[np.ndarray, np.ndarray]:
    """Tilt of a part pivoting about a support edge while it crosses an unsafe stretch.

    phi'' = r(t) (phi + e(t) / h), phi >= 0 (the support stops it tipping back), phi(0) = phi'(0) = 0,
    where the part meets the overhang samples ``e_over_h`` ((n,), e / h, evenly over the stretch) in order
    over ``dwell_s`` seconds and ``rate2(t)`` = g_n(t) h / (I_pivot / m) (1/s^2, vectorised over t).
    Exact per step of constant coefficients (cosh/sinh), steps of min(period / 40, dwell / n), for
    ``phases`` start times spread over ``period_s``.

    Settled states are skipped, not stepped through: while every phase is either at rest on its support
    (phi = phi' = 0 over a sample with e <= 0: it stays there exactly) or at the 10 rad cap (tipped; it
    stays capped while phi + e/h > 0), nothing changes until the part reaches the next sample, so the loop
    jumps there (the same state and step times as stepping; a long dwell at small alpha costs
    O(n x settling steps), not O(dwell / dt)).

    Returns:
        (t_tip (phases,): time to reach :data:`TIP_ANGLE_RAD`, inf where it is not reached within the
        dwell; phi (phases,): the tilt at the end (capped at 10 rad)).
    """
    n = len(e_over_h)
    dt = min(period_s / 40.0, dwell_s / n)
    n_steps = int(np.ceil(dwell_s / dt))
    t0 = np.arange(phases) / phases * period_s
    phi = np.zeros(phases)
    dphi = np.zeros(phases)
    t_tip = np.full(phases, np.inf)
    k, kb = 0, -_BLOCK
    chb = qb = pb = np.empty((0, phases))
    tipped = 0
    with np.errstate(over="ignore", invalid="ignore"):  # capped phases' phi' overflows harmlessly
        while k < n_steps:
            t = k * dt
            j = min(int(t / dwell_s * n), n - 1)
            ek = float(e_over_h[j])  # the sample under the part now
            if k % 8 == 0:  # (settled states are skipped exactly whenever they are noticed)
                rest = (phi == 0.0) & (dphi == 0.0) & (ek <= 0.0)
                capped = (phi >= 10.0) & (ek > -10.0)
                if (rest | capped).all():  # settled until the next sample
                    if j == n - 1:
                        break
                    k = _first_step_past(k, j, dt, dwell_s, n)
                    continue
            if not kb <= k < kb + _BLOCK:  # the drive's coefficients for the next _BLOCK steps at once
                kb = k
                tb = (k + np.arange(_BLOCK, dtype=float))[:, None] * dt
                wb = np.sqrt(np.maximum(rate2((t0[None, :] + tb + 0.5 * dt).ravel()), 0.0)).reshape(_BLOCK, phases)
                shb = np.sinh(wb * dt)
                chb = np.cosh(wb * dt)
                qb = np.where(wb > 0, shb / np.where(wb > 0, wb, 1.0), dt)  # sinh(w dt) / w (dt at w = 0)
                pb = wb * shb  # w sinh(w dt) (0 at w = 0)
            i = k - kb
            y = phi + ek
            ch = chb[i]
            phi = y * ch + dphi * qb[i] - ek
            dphi = y * pb[i] + dphi * ch
            back = phi <= 0
            if back.any():
                phi = np.where(back, 0.0, phi)
                dphi = np.where(back, np.maximum(dphi, 0.0), dphi)
            new = (phi >= TIP_ANGLE_RAD) & np.isinf(t_tip)
            if new.any():
                t_tip[new] = t + dt
                tipped += int(new.sum())
                if tipped == phases:
                    phi = np.minimum(phi, 10.0)
                    break
            phi = np.minimum(phi, 10.0)
            k += 1
    return t_tip, phi


def tip_check(
    prep,
    alpha: float,
    beta: float,
    gyration: np.ndarray,
    speed_m_s: float,
    drive: tuple[float, float, float] | None = None,
    *,
    samples: int = PROFILE_SAMPLES,
    phases: int = 8,
    slope_rad: float = 0.0,
) -> TipCheck:
    """Does a rejected pose tip over before it leaves its unsafe stretch? (the dynamic topple criterion).

    The part slides across the trap at the mean conveying speed ``speed_m_s`` (x0 falls by v per second).
    Over an unsafe placement it is a rigid body pivoting about the support edge nearest C_i with
    overhang e(x0) (:func:`overhang_profile`): linearised about the upright pose,
    I_p phi'' = m g_n(t) (e + h phi), I_p = m (k_u^2 + h^2 + e^2) (k_u^2 = u^T K u about C along the edge
    u, K = ``gyration``, (3, 3) m^2 in track axes), g_n(t) the normal load under ``drive``
    ((accel_g, freq_hz, angle_rad); None: steady g), phi >= 0 (the support stops it tipping back).
    Integrated exactly per step of constant coefficients (1/40 of a period), for ``phases`` drive
    phases; the slowest phase counts.  Every finite unsafe interval is tried; the one that tips it
    fastest is reported.  A pose off the track is rejected for sure (tip_ratio inf); one the trap passes
    has tip_ratio 0.
    """
    pid = int(prep.pose.id)
    h = float(prep.pose.com[2])
    if not prep.on_track:
        return TipCheck(pid, np.inf, np.inf, np.inf, 0.0, np.inf, np.inf, 0.0, "off_track")
    prof = overhang_profile(prep, alpha, beta, samples)
    if not prof:  # the trap passes the pose: nothing to tip over
        return TipCheck(pid, 0.0, 0.0, 0.0, np.inf, 0.0, 0.0, 0.0, "safe")
    v = max(float(speed_m_s), 1e-6)
    best: TipCheck | None = None
    for iv in prof:
        e = np.where(np.isfinite(iv["e"]), iv["e"], 10.0 * h)  # nothing left: a 10 h overhang (falls freely)
        L = iv["length_m"]
        dwell = L / v
        u = np.array([iv["pivot"][0], iv["pivot"][1], 0.0])
        e_max = float(np.max(e))
        i_p = float(u @ gyration @ u) + h * h + max(e_max, 0.0) ** 2  # I_pivot / m
        tau = float(np.sqrt(i_p / (G_M_S2 * h)))
        scale = h / i_p
        if drive is None:
            period = 4 * tau

            def rate2(t, scale=scale):
                return np.full_like(t, G_M_S2 * np.cos(slope_rad) * scale)
        else:
            period = 1.0 / drive[1]

            def rate2(t, scale=scale):
                return normal_accel(t, drive[0], drive[1], drive[2], slope_rad) * scale

        t_tip, phi = integrate_tilt(e / h, dwell, rate2, period, phases)
        slow = float(np.max(t_tip))
        tilt_exit = float(np.min(phi)) if not np.isfinite(slow) else float(TIP_ANGLE_RAD)
        ratio = dwell / slow if np.isfinite(slow) and slow > 0 else (np.inf if slow == 0 else tilt_exit / TIP_ANGLE_RAD)
        chk = TipCheck(pid, e_max, L, dwell, slow, tilt_exit, float(ratio), tau, iv["kind"])
        if best is None or chk.tip_ratio > best.tip_ratio:
            best = chk
    return best


def stability_margin(prep, alpha: float, beta: float, samples: int = 41) -> float:
    """How far inside its support C_i stays over T(alpha, beta) at worst, metres (negative: it tips).

    Placements with C_i over the trap cone, ``samples`` of them evenly over the apex range where it is;
    the fed pose's quasi-static margin against vibration and misplacement.
    """
    import shapely
    import shapely.ops

    c = prep.c
    x_b, x_a = c[0] + c[1] / np.tan(beta), c[0] + c[1] / np.tan(alpha)
    x0 = np.linspace(x_b, x_a, samples + 2)[1:-1]
    d_l = np.array([-np.cos(alpha), np.sin(alpha)])
    d_r = np.array([-np.cos(beta), np.sin(beta)])
    cones = [sg.Polygon([(x, 0.0), (x + 10.0 * d_l[0], 10.0 * d_l[1]), (x + 10.0 * d_r[0], 10.0 * d_r[1])]) for x in x0]
    hulls = shapely.convex_hull(shapely.difference(prep.features.geometry(), np.array(cones, dtype=object)))
    pt = sg.Point(c)
    inside = shapely.contains(hulls, pt)
    d = np.where(inside, shapely.distance(shapely.boundary(hulls), pt), -shapely.distance(hulls, pt))
    return float(np.min(np.where(shapely.is_empty(hulls), -np.inf, d)))


@dataclass(frozen=True)
class DynamicTrap:
    """The trap of Sigma chosen for the largest robustness margin on the vibrating track.

    Attributes:
        alpha, beta: the trap (radians); pose: the fed pose.
        beta_margin_rad: distance of beta to the nearer of its bounds in beta (below: the runner-up's
            critical beta with C_i and with C_i'; above: the fed pose's, and its perturbation cap).
        alpha_margin_rad: distance of alpha to the nearest sampled alpha where Sigma feeds another pose or
            none (the cell boundary in alpha; sampled, so exact to the alpha step).
        beta_cap: the fed pose's critical beta off the wall by ``wall_gap_m`` and turned +-``yaw_rad``
            (with C_i and with C_i', the smaller).
        fed_stability_m: how far inside its support the fed pose's C_i stays at worst (quasi-static margin).
        tips: per rejected pose id, its :class:`TipCheck`.
        min_tip_ratio: the smallest tip ratio (>= :data:`TIP_SAFETY`: every rejection reliable).
        min_overhang_m: the smallest largest-overhang over the rejected poses.
        min_jump_margin_m: min_i (longest unsafe stretch_i - d_j,i).
        reliable: every rejection meets the dynamic criterion.
        unreliable: ids of the rejected poses that do not.
        candidates: how many (alpha, beta) were scored.
    """

    alpha: float
    beta: float
    pose: int
    beta_margin_rad: float
    alpha_margin_rad: float
    beta_cap: float
    fed_stability_m: float
    tips: dict
    min_tip_ratio: float
    min_overhang_m: float
    min_jump_margin_m: float
    reliable: bool
    candidates: int
    unreliable: tuple = ()

    def as_dict(self) -> dict:
        """JSON form (``vtrap design --json`` field ``dynamic_trap``)."""
        return {
            "pose": self.pose,
            "alpha": self.alpha,
            "beta": self.beta,
            "reliable": self.reliable,
            "unreliable_poses": list(self.unreliable),
            "min_tip_ratio": self.min_tip_ratio,
            "required_tip_ratio": TIP_SAFETY,
            "min_overhang_m": self.min_overhang_m,
            "min_jump_margin_m": self.min_jump_margin_m,
            "beta_margin_rad": self.beta_margin_rad,
            "alpha_margin_rad": self.alpha_margin_rad,
            "beta_cap_rad": self.beta_cap,
            "fed_stability_margin_m": self.fed_stability_m,
            "candidates": self.candidates,
            "rejections": {
                str(pid): {
                    "tip_ratio": t.tip_ratio,
                    "overhang_m": t.overhang_m,
                    "stretch_m": t.stretch_m,
                    "dwell_s": t.dwell_s,
                    "tip_time_s": t.tip_time_s,
                    "tau_s": t.tau_s,
                    "kind": t.kind,
                }
                for pid, t in sorted(self.tips.items())
            },
        }


def _alpha_margins(design: Design) -> dict[float, float]:
    """Per sampled solution alpha: distance to the nearest sampled alpha with another fed pose or none."""
    fed = {s.alpha: s.pose for s in design.solutions}
    alphas = np.asarray(design.alphas)
    poses = [fed.get(float(a)) for a in alphas]
    out = {}
    for i, a in enumerate(alphas):
        if poses[i] is None:
            continue
        other = [abs(alphas[j] - a) for j in range(len(alphas)) if poses[j] != poses[i]]
        edge = min(a - alphas[0], alphas[-1] - a)  # the alpha range's own ends bound the cell too
        out[float(a)] = float(min(other + [edge]))
    return out


def _intersect(design: Design, other: Design) -> list[AlphaSolution]:
    """Per sampled alpha, Sigma of ``design`` intersected with Sigma of ``other`` (same fed pose)."""
    by_alpha = {s.alpha: s for s in other.solutions}
    out = []
    for s in design.solutions:
        o = by_alpha.get(s.alpha)
        if o is None or o.pose != s.pose:
            continue
        lo, hi = max(s.beta_min, o.beta_min), min(s.beta_max, o.beta_max)
        if hi > lo:
            out.append(AlphaSolution(s.alpha, s.pose, lo, hi))
    return out


def robust_dynamic(
    design: Design,
    part,
    *,
    speed_m_s: float | Mapping[int, float],
    drive: tuple[float, float, float] | None,
    wall_gap_m: float = FED_WALL_GAP_M,
    yaw_rad: float = FED_YAW_RAD,
    jump_m: float | Mapping[int, float] = 0.0,
    slide_m: float | Mapping[int, float] = 0.0,
    slope_rad: float = 0.0,
    tilt_rad: float = 0.0,
    alphas: int = 18,
    fractions: tuple[float, ...] = (0.3, 0.55, 0.8, 0.95),
    min_fed_stability_m: float = 0.0,
) -> DynamicTrap | None:
    """Among Sigma's traps, the one with the largest robustness margin on the vibrating track.

    Tilted track (``slope_rad``, ``tilt_rad``; ``design`` made with the paper's C_i): where the track's
    tilt load goes (into the wall contact or into the floor support) decides whether C_i or its gravity
    projection C_i' (:func:`feedsim.bowl.poses.gravity_projected`) must lie in the support, and MuJoCo
    shows both (``docs/bowl.md``: poses rejected with C_i but passed with C_i' crossed in 0-60 % of
    runs).  So the candidates come from Sigma intersected with Sigma' (the same design with C_i') at each
    sampled alpha, and every test is made for both projections, the worse counting.

    Candidates: up to ``alphas`` of Sigma's solutions and up to ``alphas`` of the intersection's, each
    spread evenly, each at the betas ``fractions`` of the way from its beta_min to the smaller of its
    beta_max and the fed pose's perturbation cap (its critical beta ``wall_gap_m`` off the wall and
    turned by 0, +-``yaw_rad``, both projections: :func:`fed_pose_margin_beta`).  Feasible: jump-valid
    for ``jump_m``/``slide_m`` (section 4).  Score, in order: fewest rejected poses whose tip ratio
    (:func:`tip_check` at ``speed_m_s``, one value or per pose id, under ``drive``; 0 for a pose that
    passes with C_i') is below :data:`TIP_SAFETY`; the smallest tip ratio, counted up to
    :data:`TIP_SAFETY` (beyond, a rejection is reliable and more buys nothing); for poses that pass with
    C_i', how near C_i' comes to leaving the support (the largest smallest signed overhang); the beta
    margin to the bounds; the alpha margin.  ``part``: the Part3D (its inertia).  ``min_fed_stability_m``
    (> 0): a candidate must also keep the fed pose's centre of mass that far inside its support at every
    placement (:func:`stability_margin`, both projections; the chamfered peg's fed pose fell in MuJoCo
    at 1.39 mm and passed at 1.90 mm, ``docs/bowl.md``).  None when no candidate is feasible.
    """
    from feedsim.bowl.poses import gravity_projected
    from feedsim.bowl.traps import design as make_design
    from feedsim.bowl.traps import prepare

    tilted = not (slope_rad == 0.0 and tilt_rad == 0.0)
    sols = design.solutions
    other = None
    if tilted and len(design.alphas) > 1:
        other = make_design(
            [p.pose for p in design.preps],
            design.preps[0].width_m,
            (float(design.alphas[0]), float(design.alphas[-1])),
            design.beta_range,
            alpha_step_rad=float(design.alphas[1] - design.alphas[0]) * (1 + 1e-12),
            slope_rad=slope_rad,
            tilt_rad=tilt_rad,
            alpha_tol_rad=None,  # only its sampled solutions are used: no Sigma bound
        )
        if len(other.alphas) != len(design.alphas):
            other = None

    def spread(ss: list[AlphaSolution]) -> list[AlphaSolution]:
        return ss if len(ss) <= alphas else [ss[int(round(k))] for k in np.linspace(0, len(ss) - 1, alphas)]

    sols = spread(sols)
    if other is not None:  # Sigma's own alphas (beyond it every trap feeds the fed pose only with C_i) first
        sols = sols + spread(_intersect(design, other))
    a_margin = _alpha_margins(design)
    gyr = {p.pose.id: gyration_track(part, p.pose) for p in design.preps}
    variants = {
        p.pose.id: [p] + ([prepare(gravity_projected(p.pose, slope_rad, tilt_rad), p.width_m)] if tilted else [])
        for p in design.preps
    }
    best = None
    count = 0
    for s in sols:
        cap = fed_pose_margin_beta(design, s, wall_gap_m=wall_gap_m, yaw_rad=yaw_rad)
        if other is not None:
            cap = min(cap, fed_pose_margin_beta(other, s, wall_gap_m=wall_gap_m, yaw_rad=yaw_rad))
        hi = min(s.beta_max, cap)
        if hi <= s.beta_min:
            continue
        for f in fractions:
            b = s.beta_min + f * (hi - s.beta_min)
            jc = check_solution(design, s, jump_m, slide_m, beta=b)
            if not jc.jump_valid:
                continue
            if min_fed_stability_m > 0 and (
                min(stability_margin(q, s.alpha, b) for q in variants[s.pose]) < min_fed_stability_m
            ):
                continue
            count += 1
            tips = {}
            for pid, qs in variants.items():
                if pid == s.pose:
                    continue
                v = _per_pose(speed_m_s, pid)
                tc = [tip_check(q, s.alpha, b, gyr[pid], v, drive, slope_rad=slope_rad) for q in qs]
                tips[pid] = min(tc, key=lambda t: t.tip_ratio)
            ratio = min((t.tip_ratio for t in tips.values()), default=np.inf)
            bm = float(min(b - s.beta_min, hi - b))
            unreliable = sum(not t.reliable for t in tips.values())
            # poses that pass with C_i': how close C_i' comes to leaving its support (<= 0; larger is better)
            near = min(
                (
                    -stability_margin(variants[pid][-1], s.alpha, b, samples=15)
                    for pid, t in tips.items()
                    if t.kind == "safe"
                ),
                default=0.0,
            )
            score = (-unreliable, round(min(ratio, TIP_SAFETY), 3), round(near, 6), bm, a_margin.get(s.alpha, 0.0))
            if best is None or score > best[0]:
                best = (score, s, b, cap, tips, jc, bm)
    if best is None:
        return None
    score, s, b, cap, tips, jc, bm = best
    return DynamicTrap(
        alpha=float(s.alpha),
        beta=float(b),
        pose=int(s.pose),
        beta_margin_rad=bm,
        alpha_margin_rad=float(a_margin.get(s.alpha, 0.0)),
        beta_cap=float(cap),
        fed_stability_m=min(stability_margin(q, s.alpha, b) for q in variants[s.pose]),
        tips=tips,
        min_tip_ratio=float(min((t.tip_ratio for t in tips.values()), default=np.inf)),
        min_overhang_m=float(min((t.overhang_m for t in tips.values()), default=np.inf)),
        min_jump_margin_m=float(
            min((L - _per_pose(jump_m, pid) for pid, L in jc.longest_unsafe_m.items()), default=np.inf)
        ),
        reliable=bool(all(t.reliable for t in tips.values())),
        candidates=count,
        unreliable=tuple(sorted(pid for pid, t in tips.items() if not t.reliable)),
    )


def dynamic_check(
    part,
    poses,
    width_m: float,
    alpha: float,
    beta: float,
    *,
    speed_m_s: float | None = None,
    drive: tuple[float, float, float] = TRAP_DRIVE,
    slope_rad: float | None = None,
    tilt_rad: float | None = None,
) -> dict[int, dict]:
    """Per pose id, the dynamic criterion for T(alpha, beta) (the tests :func:`robust_dynamic` scores).

    ``passes_tilted``: the pose also passes with C_i projected along gravity; ``tip_ratio``: for a pose
    rejected with C_i or C_i', the smaller :class:`TipCheck` ratio (0 where one of the two passes it; inf
    off the track); ``rejection_reliable``: tip_ratio >= :data:`TIP_SAFETY`; ``stability_margin_m``
    (poses passed by either test): the smaller of the two :func:`stability_margin`.  Defaults: the bowl
    track's slope, tilt and mu, the conveying theory's speed under ``drive``.
    """
    from feedsim.bowl import conveying
    from feedsim.bowl.poses import gravity_projected
    from feedsim.bowl.track import TRACK
    from feedsim.bowl.traps import prepare, trap_safe

    slope = TRACK.slope_rad if slope_rad is None else float(slope_rad)
    tilt = TRACK.tilt_rad if tilt_rad is None else float(tilt_rad)
    v = speed_m_s
    if v is None:
        v = float(conveying.steady_state(drive[0], drive[1], drive[2], slope, TRACK.mu).speed_m_s)
    out: dict[int, dict] = {}
    for p in poses:
        preps = [prepare(q, width_m) for q in (p, gravity_projected(p, slope, tilt))]
        passes = [trap_safe(q, alpha, beta) for q in preps]
        row: dict = {"passes_tilted": bool(passes[1]), "tip_ratio": None, "rejection_reliable": None}
        if not preps[0].on_track:
            row.update(tip_ratio=float("inf"), rejection_reliable=True)
        elif not all(passes):
            g = gyration_track(part, p)
            ratios = [
                0.0 if ok else tip_check(q, alpha, beta, g, v, drive, slope_rad=slope).tip_ratio
                for q, ok in zip(preps, passes, strict=True)
            ]
            row.update(tip_ratio=float(min(ratios)), rejection_reliable=bool(min(ratios) >= TIP_SAFETY))
        if any(passes) and preps[0].on_track:
            row["stability_margin_m"] = float(min(stability_margin(q, alpha, beta) for q in preps))
        out[p.id] = row
    return out
