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

from feedsim.bowl.traps import AlphaSolution, Design, unsafe_intervals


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


def jump_valid_set(design: Design, jump_m: float, slide_m: float) -> list[JumpCheck]:
    """A^s on the design's alpha samples: the jump check of every T^s(alpha) in Sigma."""
    if not (np.isfinite(jump_m) and jump_m >= 0 and np.isfinite(slide_m) and slide_m >= 0):
        raise ValueError("jump and slide distances must be finite and >= 0")
    return [check_solution(design, s, jump_m, slide_m) for s in design.solutions]


def perturbed_pose(pose, *, wall_gap_m: float = 0.0, yaw_rad: float = 0.0):
    """``pose`` turned by ``yaw_rad`` about C_i and moved ``wall_gap_m`` off the wall (its lowest floor
    point at y = ``wall_gap_m``): a part that does not hug the wall exactly."""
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
    allv = np.vstack([*polys, *segs, *(np.reshape(q, (1, 2)) for q in pts)])
    dy = wall_gap_m - float(allv[:, 1].min())
    sh = np.array([0.0, dy])
    feats = FloorFeatures(
        tuple(q + sh for q in polys),
        tuple(tuple(h + sh for h in hs) for hs in holes),
        tuple(q + sh for q in segs),
        tuple(q + sh for q in pts),
    )
    com = pose.com + np.array([0.0, dy, 0.0])
    return TrackPose(pose.id, pose.floor_normal, pose.transform, com, feats, pose.wall_edge, pose.multiplicity)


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
    wall_gap_m: float = 0.0005,
    yaw_rad: float = float(np.deg2rad(1.0)),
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
