"""Goal choice for the ``upm-sort`` round robin: push each chip to its half, around oncoming chips.

Pure planning (no MuJoCo).  Frame: world xy at the plate's home pose, metres.  A chip's
``side`` is +1 (light, goes to x > 0) or -1 (dark, goes to x < 0).

Why the detour (measured on ``upm-sort`` seed 1, docs/upm.md "Sort: oncoming chips"): chips of
opposite shades cross the midline in opposite directions.  Aimed straight along x, a light and a
dark chip in the same lane (|dy| < one chip diameter) meet head on; each jet on one then pushes
it into the other, which the focus (radius ``2 rho`` = 16 cm) and the collision move back, and
jets of 8-9 mm shrink to 2-6 mm.  On seed 1 that cost three chips about 12 s.  A chip whose path
to its goal is blocked by a chip of the other shade is therefore first aimed at a waypoint
beside that chip (centres :data:`PASS_CLEARANCE_M` + one diameter apart, on the side the chip
already is, so two oncoming chips choose opposite sides; the tangent point of that clearance
circle), and straight at its goal once past.
Chips of the same shade are not obstacles: pushing one pushes it towards its own half.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Rim-to-rim clearance of a detour: room for a pulse's sideways scatter (cross-talk and tracking
# noise move a chip a few mm off its aim per jet); 1 cm, the scenario's start gap.
PASS_CLEARANCE_M = 0.01


@dataclass(frozen=True)
class SortGoals:
    """The sort's goal geometry.

    Attributes:
      done_x_m: a chip is sorted at ``side * x >= done_x_m`` inside the safe box.
      goal_x_m: jets aim at ``x = side * goal_x_m``.
      goal_y_m: jets keep ``|y| <= goal_y_m`` (goals and detour waypoints).
      safe_half_m: a chip outside ``|x|, |y| <= safe_half_m`` is sent back inside.
      edge_inset_m: ... to this far inside the safe box.
      chip_radius_m: chip radius (all chips the same size).
      clearance_m: rim-to-rim clearance of a detour past an oncoming chip; 0 disables detours.
    """

    done_x_m: float
    goal_x_m: float
    goal_y_m: float
    safe_half_m: float
    edge_inset_m: float
    chip_radius_m: float
    clearance_m: float = PASS_CLEARANCE_M


def is_sorted(xy: np.ndarray, side: np.ndarray, g: SortGoals) -> np.ndarray:
    """``(N,)`` bool: each chip on its side (``side * x >= done_x_m``) and inside the safe box."""
    xy = np.asarray(xy, float)
    safe = np.all(np.abs(xy) <= g.safe_half_m, axis=-1)
    return (np.asarray(side) * xy[..., 0] >= g.done_x_m) & safe


def blocking_chip(xy: np.ndarray, side: np.ndarray, i: int, goal: np.ndarray, g: SortGoals) -> int | None:
    """Index of the nearest chip of the other shade that chip ``i`` would hit on its way to
    ``goal`` (centres closer than one diameter plus the clearance to the straight path, ahead of
    chip ``i`` and not beyond the goal), or None.  ``xy`` ``(N, 2)``, ``side`` ``(N,)``."""
    p = xy[i]
    seg = goal - p
    length = float(np.hypot(*seg))
    if length == 0.0:
        return None
    e = seg / length
    rel = xy - p
    along = rel @ e
    across = rel @ np.array([-e[1], e[0]])
    reach = 2 * g.chip_radius_m + g.clearance_m
    hit = (np.asarray(side) != side[i]) & (along > 0.0) & (along < length + reach) & (np.abs(across) < reach)
    hit[i] = False
    if not hit.any():
        return None
    idx = np.flatnonzero(hit)
    return int(idx[np.argmin(along[idx])])


def detour_waypoint(xy: np.ndarray, side: np.ndarray, i: int, j: int, goal: np.ndarray, g: SortGoals) -> np.ndarray:
    """Waypoint ``(2,)`` for chip ``i`` past the blocking chip ``j``.

    ``reach`` = one diameter plus the clearance.  The waypoint is where the line from chip
    ``i`` touches the circle of radius ``reach`` about chip ``j``'s centre (the tangent point:
    the straight move to it keeps the centres at least ``reach`` apart, and so does a pulse's
    overshoot beyond it); if chip ``i`` is already inside that circle, the point ``reach``
    from ``j`` straight beside the path.  Side: the one chip ``i`` already is on (ties:
    towards y = 0), so two oncoming chips pass each other on opposite sides; the other side
    where the first leaves ``|y| <= goal_y_m`` or lands on another chip of the other shade.
    """
    p, q = xy[i], xy[j]
    e = (goal - p) / np.hypot(*(goal - p))
    n = np.array([-e[1], e[0]])  # left of the path
    reach = 2 * g.chip_radius_m + g.clearance_m
    across = float((q - p) @ n)
    if across != 0.0:
        first = -np.sign(across)  # pass on the side away from the blocker's offset
    else:
        first = -np.sign(q[1] * n[1]) if q[1] * n[1] != 0.0 else 1.0  # towards y = 0
    d = q - p
    dist = float(np.hypot(*d))
    others = (np.asarray(side) != side[i]) & (np.arange(len(xy)) != j)
    candidates = []
    for s in (first, -first):
        if dist > reach:
            a = s * np.arcsin(reach / dist)  # turn left (s > 0) or right of the line to j
            u = d / dist
            u = np.array([np.cos(a) * u[0] - np.sin(a) * u[1], np.sin(a) * u[0] + np.cos(a) * u[1]])
            w = p + u * np.sqrt(dist**2 - reach**2)
        else:
            w = q + s * reach * n
        free = not others.any() or bool(np.all(np.hypot(*(xy[others] - w).T) >= 2 * g.chip_radius_m))
        candidates.append((w, abs(w[1]) <= g.goal_y_m and free))
    for w, ok in candidates:
        if ok:
            return w
    return candidates[0][0]


def chip_goal(xy: np.ndarray, side: np.ndarray, i: int, g: SortGoals) -> np.ndarray | None:
    """Where to aim chip ``i``'s next jet, ``(2,)``, or None when it needs none (sorted, safe).

    * outside the safe box: back to ``edge_inset_m`` inside it (sorted or not);
    * sorted: None;
    * otherwise ``(side * goal_x_m, clip(y, +-goal_y_m))``, or a detour waypoint beside the
      nearest oncoming chip of the other shade in the way (:func:`blocking_chip`,
      :func:`detour_waypoint`), clipped into the safe box.

    ``xy`` ``(N, 2)`` tracked positions, ``side`` ``(N,)`` +-1.
    """
    xy = np.asarray(xy, float)
    p = xy[i]
    inset = g.safe_half_m - g.edge_inset_m
    if np.any(np.abs(p) > g.safe_half_m):
        return np.clip(p, -inset, inset)
    s = float(side[i])
    if s * p[0] >= g.done_x_m:
        return None
    goal = np.array([s * g.goal_x_m, float(np.clip(p[1], -g.goal_y_m, g.goal_y_m))])
    if g.clearance_m <= 0.0:
        return goal
    j = blocking_chip(xy, side, i, goal, g)
    if j is None:
        return goal
    # no jet aims a chip outside the safe box, detours included
    return np.clip(detour_waypoint(xy, side, i, j, goal, g), -g.safe_half_m, g.safe_half_m)
