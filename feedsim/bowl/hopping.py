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

from dataclasses import dataclass

import numpy as np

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


def check_solution(
    design: Design, sol: AlphaSolution, jump_m: float, slide_m: float, beta: float | None = None
) -> JumpCheck:
    """Def. 6 for one trap T(alpha, beta) of Sigma (default beta = F^s(alpha) = ``sol.beta_max``)."""
    b = sol.beta_max if beta is None else float(beta)
    longest: dict[int, float] = {}
    escapes = []
    for prep in design.preps:
        pid = prep.pose.id
        if pid == sol.pose or not prep.on_track:
            continue
        iv = [(lo, hi) for lo, hi, _ in unsafe_intervals(prep, sol.alpha, b)]
        merged = merge_false_safety(iv, slide_m)
        L = longest_unsafe(merged)
        longest[pid] = L
        if not L > jump_m:
            escapes.append(pid)
    return JumpCheck(sol.alpha, b, int(sol.pose), not escapes, longest, tuple(escapes))


def jump_valid_set(design: Design, jump_m: float, slide_m: float) -> list[JumpCheck]:
    """A^s on the design's alpha samples: the jump check of every T^s(alpha) in Sigma."""
    if not (np.isfinite(jump_m) and jump_m >= 0 and np.isfinite(slide_m) and slide_m >= 0):
        raise ValueError("jump and slide distances must be finite and >= 0")
    return [check_solution(design, s, jump_m, slide_m) for s in design.solutions]


def most_robust(design: Design, *, beta_fraction: float = 0.5) -> tuple[AlphaSolution, JumpCheck] | None:
    """The solution trap whose shortest "longest unsafe stretch" over the rejected poses is longest.

    That length is the largest jump distance d_j the trap tolerates (section 4 with d_s = 0); on a
    vibrating track a part advances in steps, so this is the trap least likely to let a rejected
    pose slip across.  Each alpha's trap is taken at beta = beta_min + ``beta_fraction`` (beta_max -
    beta_min): the middle of Sigma by default, so that the fed pose keeps half the interval as margin
    below its own critical curve (a trap at F^s itself rejected the fed l-block pose in 6 of 17 MuJoCo
    crossings: yaw jitter and vibration eat a 0.3 degree margin).
    """
    best: tuple[float, AlphaSolution, JumpCheck] | None = None
    for s in design.solutions:
        beta = s.beta_min + beta_fraction * (s.beta_max - s.beta_min)
        chk = check_solution(design, s, 0.0, 0.0, beta=beta)
        score = min(chk.longest_unsafe_m.values(), default=np.inf)
        if best is None or score > best[0]:
            best = (score, s, chk)
    return None if best is None else (best[1], best[2])
