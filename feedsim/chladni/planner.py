"""Orienting plans from a squeeze function: Goldberg's algorithm (Theorem 8, Corollary 9).

Backward pass (Goldberg 1993): ``l_1`` is the widest step of the squeeze function; ``l_{i+1}``
is the longest run of consecutive steps ``[starts[i], starts[j+1])`` whose images span an arc
shorter than ``l_i``.  The plan has N squeezes where N is the first index with ``l_N`` >= the
period T: the first squeeze (any angle) leaves the part in its stable orientations, an arc
shorter than ``l_{N-1}``, and each later squeeze shrinks the arc below the next ``l``.

Forward pass (what is returned): the set of possible orientations is tracked exactly.  For
each squeeze after the first, the squeeze-line angles are cut into pieces at the breakpoints
where an orientation of the current set meets a step start; within a piece every orientation
goes to the same step, so the outcome is the same set (shifted with the angle).  A piece is
feasible when the image spans less than the required ``l`` (a single orientation mod T for
the last squeeze); the angle is the middle of the widest feasible piece.

Margins: an error d in angle j leaves its outcome set intact but shifted by d, which squeeze
j + 1 sees as an error of -d in its own angle.  So angle j may err by
``min(h_j, h_{j+1})``, h the half-widths of the chosen pieces (h = inf for the first squeeze,
which may be at any angle, and after the last) - one angle at a time, the others exact.

The plan is then verified by composing the squeeze functions over a dense set of initial
orientations (:func:`verify_plan`).  Plan angles are squeeze-line directions, rad CCW from the
x axis, in ``[0, pi)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.chladni.squeeze import BASE_LINE_ANGLE, SqueezeFunction, arc_span, compose

SPAN_TOL = 1e-9  # rad: arcs this short count as one orientation


@dataclass(frozen=True)
class Plan:
    """An orienting plan.

    Attributes:
        angles: squeeze-line angles, rad CCW from x, in ``[0, pi)``, applied in order.
        margins: per angle, rad: the error that angle alone may have, the others exact
            (``inf`` for a one-squeeze plan, whose angle is arbitrary).
        final_orientations: the orientations (rad, ``[0, 2 pi)``) the part can end in; all
            equal modulo the period.
        period: rad, the symmetry the plan orients up to (2 pi / lcm(k, 2), k the part's order).
        lengths: Goldberg's arc lengths l_1 .. l_N, rad.
        verified_samples: initial orientations checked by :func:`verify_plan`.
    """

    angles: list[float]
    margins: list[float]
    final_orientations: list[float]
    period: float
    lengths: list[float]
    verified_samples: int


def goldberg_lengths(sq: SqueezeFunction, *, max_steps: int | None = None) -> list[float]:
    """Goldberg's l_1, l_2, ... (rad) until one reaches the period; raises if no progress."""
    n = len(sq.starts)
    T = sq.period
    ext_starts = np.concatenate([sq.starts + k * T for k in range(3)])
    ext_values = np.concatenate([sq.values + k * T for k in range(3)])
    widths = sq.widths
    lengths = [float(widths.max())]
    if n == 1:
        return [T]
    limit = max_steps if max_steps is not None else 4 * n + 8
    while lengths[-1] < T - 1e-12:
        best = 0.0
        target = lengths[-1]
        for i in range(n):
            for j in range(i, i + n):
                span = ext_values[j] - ext_values[i]
                if span >= target - SPAN_TOL:
                    break
                best = max(best, ext_starts[j + 1] - ext_starts[i])
        if best <= lengths[-1] + 1e-12:
            raise ValueError("the squeeze function admits no orienting plan (no progress in Goldberg's algorithm)")
        lengths.append(min(best, T))
        if len(lengths) > limit:
            raise ValueError("orienting plan too long")
    return lengths


def _image_span(sq: SqueezeFunction, xs: np.ndarray, shift: float) -> float:
    return arc_span(sq(xs - shift), sq.period)


def _feasible_shift(sq: SqueezeFunction, xs: np.ndarray, target: float) -> tuple[float, float]:
    """Middle and half-width (rad) of the widest feasible piece of shifts.

    A piece is an interval of shifts between consecutive breakpoints (where some orientation of
    ``xs`` meets a step start), so every shift in it sends each orientation to the same step;
    it is feasible when the image spans less than ``target``.
    """
    T = sq.period
    r = np.mod(xs, T)
    brk = np.unique(np.mod(r[:, None] - sq.starts[None, :], T).ravel())
    ends = np.concatenate([brk, [brk[0] + T]])
    mids = 0.5 * (ends[:-1] + ends[1:])
    ok = np.array([_image_span(sq, r, m) < target for m in mids])
    if not ok.any():
        raise ValueError("no feasible squeeze angle (internal error in the planner)")
    widths = np.where(ok, np.diff(ends), -1.0)
    k = int(np.argmax(widths))
    return float(np.mod(mids[k], T)), 0.5 * float(widths[k])


def plan_orienting(sq: SqueezeFunction, *, samples: int = 20000) -> Plan:
    """Shortest squeeze plan orienting the part up to the period of ``sq`` (Goldberg), verified.

    Args:
        sq: the base squeeze function (squeeze line x = 0).
        samples: initial orientations used by :func:`verify_plan`.

    Raises:
        ValueError: no plan exists (degenerate squeeze function) or verification failed.
    """
    T = sq.period
    lengths = goldberg_lengths(sq)
    n_steps = len(lengths)
    # squeeze 1: line x = 0 (any angle works); the part ends in one of its stable orientations
    shifts = [0.0]
    half_widths = [math.inf]
    xs = np.unique(np.mod(sq.values, 2 * math.pi))
    for step in range(2, n_steps + 1):
        remaining = n_steps - step  # squeezes still to come after this one
        target = lengths[remaining - 1] if remaining >= 1 else SPAN_TOL
        shift, half = _feasible_shift(sq, xs, target)
        shifts.append(shift)
        half_widths.append(half)
        xs = np.unique(np.round(np.mod(sq(xs - shift) + shift, 2 * math.pi), 12))
    # an error d in angle j shifts its outcome by d, which the next squeeze sees as an error -d
    half_widths.append(math.inf)
    margins = [min(half_widths[j], half_widths[j + 1]) for j in range(n_steps)]
    angles = [float(np.mod(BASE_LINE_ANGLE + s, math.pi)) for s in shifts]
    finals = verify_plan(sq, angles, samples=samples)
    return Plan(angles, margins, finals, T, lengths, samples)


def verify_plan(sq: SqueezeFunction, angles: list[float], *, samples: int = 20000) -> list[float]:
    """Compose the squeeze functions from ``samples`` initial orientations (plus every step edge
    and its neighbours) and check that all end in one orientation modulo the period.

    Returns:
        the distinct final orientations in ``[0, 2 pi)``, rad.

    Raises:
        ValueError: if the final orientations differ modulo the period.
    """
    T = sq.period
    base = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    edges = []
    for phi in angles[:1]:
        shift = phi - BASE_LINE_ANGLE
        e = np.concatenate([sq.starts + shift + k * T for k in range(int(round(2 * math.pi / T)) + 1)])
        edges.append(np.concatenate([e, e - 1e-9, e + 1e-9]))
    theta0 = np.mod(np.concatenate([base, *edges]), 2 * math.pi)
    out = np.mod(compose(sq, angles, theta0), 2 * math.pi)
    if arc_span(out, T) > SPAN_TOL:
        raise ValueError(f"plan verification failed: final orientations span {arc_span(out, T):.3g} rad")
    finals = np.unique(np.round(out, 9))
    finals = finals[np.concatenate([[True], np.diff(finals) > 1e-8])] if finals.size else finals
    if finals.size > 1 and finals[-1] - finals[0] > 2 * math.pi - 1e-8:
        finals = finals[1:]
    return [float(f) for f in finals]
