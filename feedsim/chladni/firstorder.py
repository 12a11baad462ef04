"""First-order simulator of planar parts in force fields (section 4.2: velocity proportional to force).

Model.  The vibration-averaged support acts on every point of the footprint like a viscous
drag of uniform density gamma (N s/m^3), and the field like a force density of magnitude sigma
(N/m^2).  Neglecting inertia (overdamped), a part with area A and polar moment J (about its
centre of area) moves with

    v     = (sigma / gamma) * F_unit / A          (m/s)
    omega = (sigma / gamma) * M_unit / J          (rad/s)

where F_unit, M_unit are the wrench of the unit-magnitude field (m^2, m^3;
:mod:`feedsim.chladni.interaction`).  The one parameter ``speed_m_s`` = sigma / gamma is the
speed of any part in a uniform unit field.  The MuJoCo plant uses the same gamma and sigma
(translational drag gamma A, rotational drag gamma J, see :mod:`feedsim.chladni.plant`), so
its terminal velocities are these; it differs only by the inertial lag m / (gamma A).

Integration: Heun (explicit RK2), vectorised over all poses, each pose with its own step
``dt <= min(max_move / |v|, max_turn / |omega|, dt_stiff)``; ``dt_stiff`` keeps the step below
0.4 / (the largest possible stiffness): translational 2 * 2R / A and rotational 4 R^3 / J per
unit speed (chord <= 2R, R the part radius).  A pose has *settled* when
``|v| <= settle_speed`` and ``|omega| * R <= settle_speed`` (default 1e-6 of ``speed_m_s``;
the distance left to the equilibrium is that speed over the local stiffness rate).

Poses ``(x, y, theta)``: centre of area (m) and rotation from the part's own frame (rad, CCW),
unwrapped (reduce mod 2 pi yourself).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from feedsim.chladni import interaction
from feedsim.planar import PlanarPart
from feedsim.sim.force_fields import Footprints, PlanarField


@dataclass(frozen=True)
class FirstOrderModel:
    """Parameters of the first-order motion.

    Attributes:
        speed_m_s: sigma / gamma, speed in a uniform unit field, m/s.
        max_move_frac: largest translation per step, fraction of the part radius.
        max_turn_rad: largest rotation per step, rad.
        settle_frac: settled when speeds fall below this fraction of ``speed_m_s``.
        step_tol: local error bound per step (fraction of the radius, or rad).
    """

    speed_m_s: float = 0.05
    max_move_frac: float = 0.02
    max_turn_rad: float = 0.01
    settle_frac: float = 1e-6
    step_tol: float = 1e-5


@dataclass(frozen=True)
class SettleResult:
    """Outcome of :func:`settle`.

    Attributes:
        poses: ``(n, 3)`` final poses (x m, y m, theta rad unwrapped).
        settled: ``(n,)`` whether each pose met the settle test.
        time_s: ``(n,)`` simulated time each pose took, s.
        steps: integration steps taken (the longest).
    """

    poses: np.ndarray
    settled: np.ndarray
    time_s: np.ndarray
    steps: int


def _radius(fp: Footprints) -> np.ndarray:
    r = np.hypot(fp.p0[:, 0], fp.p0[:, 1])
    out = np.zeros(fp.count)
    np.maximum.at(out, fp.owner, r)
    return out


class FirstOrderSimulator:
    """Vectorised first-order motion of n footprints (any parts, or many copies of one).

    Args:
        footprints: the parts (:func:`interaction.footprints_of` / :func:`interaction.tiled`).
        model: :class:`FirstOrderModel`.
    """

    def __init__(self, footprints: Footprints, model: FirstOrderModel | None = None) -> None:
        self.fp = footprints
        self.model = model or FirstOrderModel()
        self.radius = _radius(footprints)
        v = self.model.speed_m_s
        k_t = 4.0 * self.radius / footprints.area * v
        k_r = 4.0 * self.radius**3 / footprints.polar * v
        self.dt_stiff = 0.4 / np.maximum(k_t, k_r)

    @classmethod
    def for_part(cls, part: PlanarPart, count: int, model: FirstOrderModel | None = None) -> FirstOrderSimulator:
        """``count`` independent copies of ``part`` (for ``count`` initial poses)."""
        return cls(interaction.tiled(interaction.footprints_of([part]), count), model)

    def velocity(self, field: PlanarField, poses: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """``(k, 3)`` pose rates (m/s, m/s, rad/s) of the footprints ``idx`` (all if None) at ``poses`` ``(k, 3)``."""
        fp = self.fp if idx is None else _subset(self.fp, idx)
        return self._rate(field, fp, np.asarray(poses, dtype=float).reshape(-1, 3))

    def settle(
        self, field: PlanarField, poses: np.ndarray, *, max_steps: int = 200_000, max_time_s: float = np.inf
    ) -> SettleResult:
        """Integrate every pose in ``field`` until it settles (or ``max_steps`` / ``max_time_s``).

        Step control per pose (Heun-Euler pair): the local error estimate
        ``0.5 dt |k2 - k1|`` (translation scaled by the part radius, rotation in rad) must stay
        below ``model.step_tol``, and ``|k2 - k1| <= |k1| / 2`` (stability: dt times the local
        stiffness at most 1/2, which keeps the approach to an equilibrium monotone); a step that
        fails is retried at half the step, one that passes lets the next grow by up to 1.5x,
        never above the motion limits.
        """
        q = np.array(poses, dtype=float).reshape(-1, 3)
        n = len(q)
        if n != self.fp.count:
            raise ValueError(f"{n} poses for {self.fp.count} footprints")
        m = self.model
        tol = m.settle_frac * m.speed_m_s
        t = np.zeros(n)
        h = self.dt_stiff.copy()
        settled = np.zeros(n, dtype=bool)
        active = np.arange(n)
        steps = 0
        sub = self.fp
        full_field = field  # a field with per-footprint parts (``subset(idx)``) follows the active set
        while active.size and steps < max_steps:
            qa = q[active]
            r = self.radius[active]
            k1 = self._rate(field, sub, qa)
            speed = np.hypot(k1[:, 0], k1[:, 1])
            spin = np.abs(k1[:, 2])
            done = (speed <= tol) & (spin * r <= tol)
            settled[active[done]] = True
            limit = np.minimum(
                m.max_move_frac * r / np.maximum(speed, 1e-300), m.max_turn_rad / np.maximum(spin, 1e-300)
            )
            dt = np.minimum(h[active], limit)
            dt = np.minimum(dt, np.maximum(max_time_s - t[active], 0.0))
            k2 = self._rate(field, sub, qa + dt[:, None] * k1)
            diff = k2 - k1
            dlin = np.hypot(diff[:, 0], diff[:, 1]) / r
            err = 0.5 * dt * np.maximum(dlin, np.abs(diff[:, 2]))
            # stability: the rate may change by at most half of itself over a step (dt * stiffness <= 0.5)
            rel = np.maximum(
                dlin / np.maximum(speed / r + spin, 1e-300), np.abs(diff[:, 2]) / np.maximum(spin + speed / r, 1e-300)
            )
            ok = (err <= m.step_tol) & (rel <= 0.5)
            step = 0.5 * dt[:, None] * (k1 + k2)
            move = ~done & ok & (dt > 0)
            q[active[move]] += step[move]
            t[active[move]] += dt[move]
            grow = np.minimum(1.5, 0.9 * np.sqrt(m.step_tol / np.maximum(err, 1e-300)))
            h[active] = np.where(ok, np.maximum(dt, np.minimum(h[active], limit)) * np.maximum(grow, 1.0), 0.5 * dt)
            keep = ~done & (dt > 0)
            active = active[keep]
            if active.size and active.size != sub.count:
                sub = _subset(self.fp, active)
                if hasattr(full_field, "subset"):
                    field = full_field.subset(active)
            steps += 1
        return SettleResult(poses=q, settled=settled, time_s=t, steps=steps)

    def _rate(self, field, fp, q):
        if hasattr(field, "wrench_at_poses"):
            force, moment = field.wrench_at_poses(fp, q)
        else:
            p0, p1 = fp.placed(q[:, :2], q[:, 2])
            force, moment = field.wrench(p0, p1, fp.owner, q[:, :2])
        v = self.model.speed_m_s
        return np.column_stack([v * force / fp.area[:, None], v * moment / fp.polar])

    def run_sequence(self, fields: Sequence[PlanarField], poses: np.ndarray, **kw) -> list[SettleResult]:
        """Settle in each field of ``fields`` in turn (``f * g * ...``); one result per field."""
        out = []
        q = np.asarray(poses, dtype=float)
        for f in fields:
            res = self.settle(f, q, **kw)
            out.append(res)
            q = res.poses
        return out

    def trajectory(self, field: PlanarField, poses: np.ndarray, times_s: np.ndarray) -> np.ndarray:
        """Poses ``(len(times), n, 3)`` at the given increasing times (s, from 0), by Heun steps no
        longer than the stiffness and motion limits (for predictions on a time grid)."""
        q = np.array(poses, dtype=float).reshape(-1, 3)
        times = np.asarray(times_s, dtype=float)
        out = np.empty((len(times), len(q), 3))
        t = 0.0
        m = self.model
        dt_cap = float(self.dt_stiff.min())
        for k, target in enumerate(times):
            while t < target - 1e-15:
                k1 = self._rate(field, self.fp, q)
                speed = np.hypot(k1[:, 0], k1[:, 1]).max()
                spin = np.abs(k1[:, 2]).max()
                dt = min(
                    dt_cap,
                    target - t,
                    m.max_move_frac * self.radius.min() / max(speed, 1e-300),
                    m.max_turn_rad / max(spin, 1e-300),
                )
                k2 = self._rate(field, self.fp, q + dt * k1)
                q = q + 0.5 * dt * (k1 + k2)
                t += dt
            out[k] = q
        return out


def _subset(fp: Footprints, idx: np.ndarray) -> Footprints:
    """The footprints ``idx`` (in that order), renumbered ``0..len(idx)-1``."""
    idx = np.asarray(idx, dtype=np.intp)
    pos = np.full(fp.count, -1, dtype=np.intp)
    pos[idx] = np.arange(len(idx))
    keep = pos[fp.owner] >= 0
    order = np.argsort(pos[fp.owner[keep]], kind="stable")
    p0, p1, owner = fp.p0[keep][order], fp.p1[keep][order], pos[fp.owner[keep]][order]
    return Footprints(
        names=tuple(fp.names[i] for i in idx),
        p0=p0,
        p1=p1,
        owner=owner,
        area=fp.area[idx],
        polar=fp.polar[idx],
        centre=fp.centre[idx],
    )
