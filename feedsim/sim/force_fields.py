"""Averaged planar force fields applied to named bodies through ``data.xfrc_applied``.

A vibrating plate (or any other field device) acts on a part lying flat on it through a
force *density* f(x, y) (N/m^2) that, averaged over the vibration, acts on every point of the
part's footprint (source paper eqs. 1-2).  This module is generic: it knows nothing about any
device.  A *field object* (see :class:`PlanarField`) turns footprints placed in the world into
their net force and moment; :class:`FieldApplier` places the footprints of named bodies at
their current poses, asks the field, and writes the result into ``xfrc_applied``.

Frames and units: world frame, z up; the plate is the plane z = const, and only the planar
components are written: force (x, y) in N at the body's centre of mass (``xfrc_applied`` acts
there) and moment about z in N m.  A footprint is given in its body's frame by its boundary
rings (metres, any orientation; the first ring is the outer boundary, the rest are holes); it
is re-centred on the body's centre of mass, which for a uniform prism is the centre of area.
A body's orientation in the plane is the yaw of its frame (rotation about world z); tilt is
ignored (a thin part lying flat).

Cost per application: two fancy-indexed reads of ``xipos``/``xquat``, one (E, 2) rotation of
all bodies' edges at once (E = total edge count) and the field's own vectorised integral;
no Python loop over bodies.  Apply it every ``period_steps`` steps (zero-order hold: MuJoCo
keeps ``xfrc_applied`` until it is overwritten) so that its cost is amortised; the hold error
is bounded by how far a part moves in ``period_steps * timestep`` (report it, see
:meth:`FieldApplier.hold_displacement_bound`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np


class PlanarField(Protocol):
    """A force-density field over the plane, integrated over footprints.

    ``wrench(p0, p1, owner, centres)`` gets the directed boundary edges of n footprints in the
    world plane - ``p0``, ``p1`` ``(E, 2)`` metres, material on the left of each edge (outer
    rings CCW, holes CW), ``owner`` ``(E,)`` int in ``[0, n)`` the footprint of each edge - and
    their reference points ``centres`` ``(n, 2)`` metres.  It returns ``(force (n, 2) N,
    moment (n,) N m)``: the integral of the field over each footprint and the integral of
    ``(r - centre) x f`` (z component, CCW positive).
    """

    def wrench(
        self, p0: np.ndarray, p1: np.ndarray, owner: np.ndarray, centres: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]: ...


# A field may also offer ``wrench_at_poses(footprints, poses (n, 3)) -> (force, moment)``: the same
# wrench from the :class:`Footprints` (body frame, centred) and the poses (x, y of the centres, yaw),
# e.g. by turning the field into each body frame instead of moving the edges; and
# ``wrench_lists(footprints, poses [(x, y, yaw), ...]) -> [(fx, fy, moment), ...]`` in plain Python
# floats (for a few bodies, where numpy's per-call overhead dominates).  The applier uses them when
# present.


def _ring_area_moment(ring: np.ndarray) -> tuple[float, np.ndarray]:
    x, y = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    return 0.5 * float(cr.sum()), np.array([np.sum((x + xn) * cr), np.sum((y + yn) * cr)]) / 6.0


@dataclass(frozen=True)
class Footprints:
    """Boundary edges of n footprints, each centred on its centre of area, in its body's frame.

    Attributes:
        names: ``(n,)`` body names.
        p0, p1: ``(E, 2)`` directed edges, metres, centred body frame, material on the left.
        owner: ``(E,)`` footprint index of each edge.
        area: ``(n,)`` m^2.
        polar: ``(n,)`` polar second moment of area about the centre of area, m^4.
        centre: ``(n, 2)`` centre of area in the body frame, metres.
    """

    names: tuple[str, ...]
    p0: np.ndarray
    p1: np.ndarray
    owner: np.ndarray
    area: np.ndarray
    polar: np.ndarray
    centre: np.ndarray

    @property
    def count(self) -> int:
        return len(self.names)

    def small_edges(self) -> list[tuple[int, float, float, float, float]]:
        """The edges as Python tuples ``(owner, x0, y0, x1, y1)`` (cached): for scalar kernels."""
        cached = self.__dict__.get("_small_edges")
        if cached is None:
            cached = [
                (int(k), float(a[0]), float(a[1]), float(b[0]), float(b[1]))
                for k, a, b in zip(self.owner, self.p0, self.p1, strict=True)
            ]
            object.__setattr__(self, "_small_edges", cached)
        return cached

    def small_areas(self) -> list[float]:
        """The areas as Python floats (cached): for scalar kernels."""
        cached = self.__dict__.get("_small_areas")
        if cached is None:
            cached = [float(a) for a in self.area]
            object.__setattr__(self, "_small_areas", cached)
        return cached

    @classmethod
    def from_rings(cls, names: Sequence[str], rings: Sequence[Sequence[np.ndarray]]) -> Footprints:
        """Pack footprints given as lists of rings ``(k, 2)`` (outer first, then holes), body frame, m.

        Ring orientation is normalised (outer CCW, holes CW).  Raises ``ValueError`` for a
        footprint without area.
        """
        if len(names) != len(rings):
            raise ValueError("one list of rings per name")
        p0s, p1s, owners, areas, polars, centres = [], [], [], [], [], []
        for i, part_rings in enumerate(rings):
            oriented = []
            for j, r in enumerate(part_rings):
                r = np.asarray(r, dtype=float)
                if r.ndim != 2 or r.shape[1] != 2 or len(r) < 3:
                    raise ValueError(f"footprint {names[i]!r}: ring {j} must be (k >= 3, 2)")
                a, _ = _ring_area_moment(r)
                want_ccw = j == 0
                oriented.append(r if (a > 0) == want_ccw else r[::-1])
            area = 0.0
            s = np.zeros(2)
            for r in oriented:
                a, m = _ring_area_moment(r)
                area += a
                s += m
            if not area > 0:
                raise ValueError(f"footprint {names[i]!r} has no area")
            c = s / area
            jz = 0.0
            for r in oriented:
                q = r - c
                x, y = q[:, 0], q[:, 1]
                xn, yn = np.roll(x, -1), np.roll(y, -1)
                cr = x * yn - xn * y
                jz += float(np.sum(cr * (x * x + x * xn + xn * xn + y * y + y * yn + yn * yn))) / 12.0
                p0s.append(q)
                p1s.append(np.roll(q, -1, axis=0))
                owners.append(np.full(len(q), i, dtype=np.intp))
            areas.append(area)
            polars.append(jz)
            centres.append(c)
        return cls(
            names=tuple(names),
            p0=np.concatenate(p0s),
            p1=np.concatenate(p1s),
            owner=np.concatenate(owners),
            area=np.array(areas),
            polar=np.array(polars),
            centre=np.array(centres),
        )

    def placed(self, xy: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World edges ``(p0, p1)`` ``(E, 2)`` with footprint i's centre at ``xy[i]`` rotated by ``theta[i]``."""
        c = np.cos(theta)[self.owner]
        s = np.sin(theta)[self.owner]
        t = np.asarray(xy, dtype=float)[self.owner]
        x0, y0 = self.p0[:, 0], self.p0[:, 1]
        x1, y1 = self.p1[:, 0], self.p1[:, 1]
        p0 = np.stack([c * x0 - s * y0, s * x0 + c * y0], axis=1) + t
        p1 = np.stack([c * x1 - s * y1, s * x1 + c * y1], axis=1) + t
        return p0, p1


def yaw_from_quat(quat_wxyz: np.ndarray) -> np.ndarray:
    """Rotation about world z (rad, in (-pi, pi]) of orientations ``(..., 4)`` wxyz: the angle
    of the body x axis projected on the plane."""
    q = np.asarray(quat_wxyz, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class FieldApplier:
    """Writes a planar field's wrench on named bodies into ``xfrc_applied``.

    Use it as a per-step hook (``sim.add_hook(applier, period_steps=k)``) or call
    :meth:`apply` yourself.  The field may be swapped at any time (:attr:`field`; ``None``
    clears the applied wrench), which is how a sequence of fields ``f * g`` is executed.

    Args:
        model, data: the MuJoCo model and data (only named ids and arrays are used; this
            module does not import mujoco).
        footprints: the bodies' footprints, in their body frames (names are body names).
        field: a :class:`PlanarField` or None.
        gain: ``()`` or ``(n,)`` factor on each body's wrench (e.g. a field density that scales
            with each part's weight per area); 1 by default.

    The body's centre of mass must coincide (in the plane) with its footprint's centre of
    area (uniform prism); the constructor checks it to 1e-9 m.
    """

    def __init__(
        self, model, data, footprints: Footprints, field: PlanarField | None = None, gain: float | np.ndarray = 1.0
    ) -> None:
        self.footprints = footprints
        self.field = field
        self.gain = np.broadcast_to(np.asarray(gain, dtype=float), (footprints.count,)).copy()
        self._data = data
        self.body_ids = np.array([model.body(n).id for n in footprints.names], dtype=np.intp)
        self._ids = [int(i) for i in self.body_ids]
        # per-body row views of MjData's arrays (their buffers live as long as ``data``): the scalar path
        # reads and writes them without fancy indexing or numpy scalars (``row.tolist()``: one call a row)
        self._rows = [(data.xipos[i], data.xquat[i], data.xfrc_applied[i]) for i in self._ids]
        ipos = np.asarray(model.body_ipos[self.body_ids])[:, :2]
        # inertial frame offset only matters in the plane; the body frame itself is the footprint frame
        off = np.abs(ipos - footprints.centre).max() if len(ipos) else 0.0
        if off > 1e-9:
            raise ValueError(f"body centres of mass differ from footprint centres of area by {off:.3g} m")
        self.applications = 0

    def pose_array(self) -> np.ndarray:
        """``(n, 3)`` current planar poses: centre of mass x, y (m) and yaw (rad, (-pi, pi])."""
        d = self._data
        ids = self._ids
        if len(ids) > 8:
            out = np.empty((len(ids), 3))
            out[:, :2] = d.xipos[self.body_ids, :2]
            out[:, 2] = yaw_from_quat(d.xquat[self.body_ids])
            return out
        xi, xq = d.xipos, d.xquat
        rows = []
        for i in ids:  # a few bodies: scalar reads beat numpy's fancy indexing
            w, x, y, z = xq[i]
            rows.append((xi[i, 0], xi[i, 1], math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))))
        return np.array(rows, dtype=float).reshape(len(ids), 3)

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Current ``(xy (n, 2) m, yaw (n,) rad)`` of the footprints' centres (the bodies' centres of mass)."""
        q = self.pose_array()
        return q[:, :2], q[:, 2]

    def wrench(self) -> tuple[np.ndarray, np.ndarray]:
        """``(force (n, 2), moment (n,))`` of the field on the bodies at their current poses (before ``gain``)."""
        n = self.footprints.count
        if self.field is None:
            return np.zeros((n, 2)), np.zeros(n)
        q = self.pose_array()
        fast = getattr(self.field, "wrench_at_poses", None)
        if fast is not None:
            return fast(self.footprints, q)
        p0, p1 = self.footprints.placed(q[:, :2], q[:, 2])
        return self.field.wrench(p0, p1, self.footprints.owner, q[:, :2])

    def apply(self) -> None:
        """Write the current wrench into ``data.xfrc_applied`` (force x, y; torque z)."""
        lists = getattr(self.field, "wrench_lists", None)
        if lists is not None and len(self._ids) <= 8:
            self._apply_small(lists)
            return
        force, moment = self.wrench()
        g = self.gain
        x = self._data.xfrc_applied
        if len(self._ids) > 8:
            x[self.body_ids, 0] = g * force[:, 0]
            x[self.body_ids, 1] = g * force[:, 1]
            x[self.body_ids, 5] = g * moment
        else:
            for j, i in enumerate(self._ids):
                row = x[i]
                gj = g[j]
                row[0] = gj * force[j, 0]
                row[1] = gj * force[j, 1]
                row[5] = gj * moment[j]
        self.applications += 1

    def _apply_small(self, lists) -> None:
        """A few bodies and a field with a scalar kernel: no numpy between MjData and MjData.

        Poses are read as Python floats from cached row views (``tolist``), the gain is read afresh
        (``gain.tolist()``, so in-place changes of :attr:`gain` take effect at once) and the wrench is
        written into the rows of ``xfrc_applied``; measured 39 -> 27 us per application for one R20 in
        a field of two squeeze lines (``benchmarks/bench_chladni_rollout.py``), most of the rest being the
        field's own kernel.
        """
        atan2 = math.atan2
        poses = []
        for xi, xq, _ in self._rows:
            x0, y0, _z = xi.tolist()
            w, x, y, z = xq.tolist()
            poses.append((x0, y0, atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))))
        wrenches = lists(self.footprints, poses)
        for (_, _, row), g, (fx, fy, m) in zip(self._rows, self.gain.tolist(), wrenches, strict=True):
            row[0] = g * fx
            row[1] = g * fy
            row[5] = g * m
        self.applications += 1

    def clear(self) -> None:
        """Zero the bodies' rows of ``xfrc_applied``."""
        self._data.xfrc_applied[self.body_ids] = 0.0

    def __call__(self, model, data) -> None:  # Simulation hook signature
        self.apply()

    @staticmethod
    def hold_displacement_bound(speed_max_m_s: float, period_steps: int, timestep_s: float) -> float:
        """Largest distance (m) a point of a part moving at ``speed_max_m_s`` covers while one
        zero-order-held wrench is applied: the pose error of the held field."""
        return float(speed_max_m_s) * int(period_steps) * float(timestep_s)
