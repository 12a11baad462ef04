"""The vibrating plate in MuJoCo: planar parts on the averaged support, moved by force fields.

Scene (``models/chladni``): the plate's top face is the plane z = 0 (world origin at its centre).
:func:`add_part` adds a planar part as a thin extruded prism of its polygon (holes included):

* collision: an exact convex partition of the polygon (constrained Delaunay triangles merged
  greedily while the union stays convex), each piece a prism mesh (``part_collision``);
  visual: the same pieces (``part_visual``), so what is drawn is what collides;
* mass and inertia of the prism from its polygon (exact second moments of area);
* dofs: a world-aligned *carrier* body ``<name>_carrier`` with slide joints ``<name>_x``,
  ``<name>_y``, ``<name>_z`` at the part's centre of mass, and the part body ``<name>`` on a ball
  joint ``<name>_spin`` about its centre of mass: 6 dofs, like a free joint, but with the
  support's drag as joint damping - ``gamma A`` on x and y, ``gamma J`` on the ball
  (:mod:`feedsim.contact.chladni` explains the averaged support).

:class:`ChladniPlant` applies a field to all parts through :class:`feedsim.sim.force_fields.FieldApplier`
(re-evaluated every :data:`~feedsim.contact.chladni.HOLD_STEPS` steps), runs fields until the
parts settle, and reads planar poses ``(x, y, theta)``: the centre of area in the world (m) and the
rotation of the part's own frame about z (rad).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import shapely
from shapely.geometry import Polygon

from feedsim.chladni.firstorder import FirstOrderModel, FirstOrderSimulator
from feedsim.chladni.interaction import footprints_of
from feedsim.contact import chladni as regime
from feedsim.planar import PlanarPart
from feedsim.scenario import Param
from feedsim.sim.force_fields import FieldApplier, Footprints, PlanarField
from feedsim.sim.plant import Plant
from feedsim.sim.simulation import Simulation

PART_THICKNESS_M = 0.003  # assumed: thin plastic parts (the paper gives no thickness)
PART_DENSITY_KG_M3 = 1190.0  # assumed: PMMA (acrylic) parts
# Settled: every part slower than SETTLE_SPEED_M_S and turning slower than SETTLE_SPIN_RAD_S for
# SETTLE_WINDOW_S.  Tight on purpose: a part that starts within Delta of an *unstable* equilibrium
# turns at about (rate) x Delta, and a loose spin limit (2e-4 rad/s was measured) took a part that
# started 5e-4 rad from R20's unstable orientation for settled (chladni-orient sweep, seed 109).
SETTLE_SPEED_M_S = 5e-6
SETTLE_SPIN_RAD_S = 2e-5
SETTLE_WINDOW_S = 0.2

# Scenario parameters every squeeze-field scenario on this plant shares.
FIELD_SPEED_PARAM = Param(
    "field_speed_m_s",
    float,
    0.1,
    unit="m/s",
    help="part speed in a uniform unit field (sigma / gamma)",
    minimum=0.005,
    maximum=0.5,
)
MAX_FIELD_TIME_PARAM = Param(
    "max_field_time_s", float, 60.0, unit="s", help="longest time one field may run", minimum=1.0, maximum=600.0
)


# -- geometry ------------------------------------------------------------------------------------
def convex_partition(part: PlanarPart) -> list[np.ndarray]:
    """Exact convex partition of the part's polygon (holes respected), part frame, m.

    Constrained Delaunay triangles (shapely) merged greedily: two pieces sharing an edge are
    joined while their union is convex.  Returns CCW rings ``(k, 2)``; their areas sum to the
    part's (checked to 1e-9 relative).
    """
    poly = part.shapely
    if poly.convex_hull.area - poly.area <= 1e-12 * poly.area and not part.holes:
        return [np.asarray(part.vertices, dtype=float)]
    tris = [g for g in shapely.constrained_delaunay_triangles(poly).geoms if g.area > 1e-15 * poly.area]
    pieces: list[Polygon] = list(tris)
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                a, b = pieces[i], pieces[j]
                if a.intersection(b).length <= 1e-12:
                    continue  # no shared edge
                u = a.union(b)
                if u.geom_type == "Polygon" and u.convex_hull.area - u.area <= 1e-12 * u.area:
                    pieces[i] = shapely.simplify(u, 0.0)
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    total = sum(p.area for p in pieces)
    if abs(total - poly.area) > 1e-9 * poly.area:
        raise RuntimeError(f"convex partition of {part.name!r} lost area ({total} vs {poly.area})")
    out = []
    for p in pieces:
        ring = np.asarray(shapely.geometry.polygon.orient(p, 1.0).exterior.coords)[:-1]
        out.append(ring)
    return out


def area_moments(part: PlanarPart) -> tuple[float, np.ndarray, float, float, float]:
    """``(A, centroid (2,), Ixx, Iyy, Ixy)``: area (m^2), centre of area (m, part frame) and the
    second moments of area about it (m^4): Ixx = int y'^2, Iyy = int x'^2, Ixy = int x' y'."""
    c = np.asarray(part.centroid, dtype=float)
    a = ixx = iyy = ixy = 0.0
    for r in part.rings:
        q = np.asarray(r, dtype=float) - c
        x, y = q[:, 0], q[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cr = x * yn - xn * y
        a += 0.5 * cr.sum()
        ixx += float(np.sum(cr * (y * y + y * yn + yn * yn))) / 12.0
        iyy += float(np.sum(cr * (x * x + x * xn + xn * xn))) / 12.0
        ixy += float(np.sum(cr * (x * yn + 2 * x * y + 2 * xn * yn + xn * y))) / 24.0
    return a, c, ixx, iyy, ixy


@dataclass(frozen=True)
class PartBuild:
    """What :func:`add_part` built (SI units).

    Attributes:
        name: body name.
        mass_kg, area_m2, polar_m4: the prism's mass, footprint area and polar moment about its centre.
        drag_density: gamma, N s/m^3.
        pieces: number of convex collision pieces.
    """

    name: str
    mass_kg: float
    area_m2: float
    polar_m4: float
    drag_density: float
    pieces: int


def add_part(
    root,
    part: PlanarPart,
    *,
    name: str,
    pose: Sequence[float] = (0.0, 0.0, 0.0),
    thickness_m: float = PART_THICKNESS_M,
    density_kg_m3: float = PART_DENSITY_KG_M3,
    drag_time_s: float = regime.DRAG_TIME_S,
    rgba: Sequence[float] | None = None,
) -> PartBuild:
    """Add ``part`` to the MJCF ``root`` (from ``models/chladni/scene.xml``) at planar ``pose``
    (x, y of its centre of mass in m, theta in rad), resting on the plate.  That is its as-built
    (``home``) pose; move it later with :meth:`ChladniPlant.set_poses`.

    Build the pose in (rather than through ``qpos0``): MuJoCo measures slide joints from
    ``qpos0``, so a different ``qpos0`` would move their reference, not the part."""
    if root.find("body", name) is not None:
        raise ValueError(f"scene already has a body named {name!r}")
    h = float(thickness_m)
    area, c, ixx, iyy, ixy = area_moments(part)
    rho_h = density_kg_m3 * h
    mass = rho_h * area
    gamma = regime.drag_density(rho_h, drag_time_s)
    polar = ixx + iyy
    x0, y0, th0 = (float(v) for v in pose)
    carrier = root.worldbody.add("body", name=f"{name}_carrier", pos=[x0, y0, h / 2], childclass="part")
    for axis, jn, damp in (((1, 0, 0), "x", gamma * area), ((0, 1, 0), "y", gamma * area), ((0, 0, 1), "z", 0.0)):
        carrier.add("joint", name=f"{name}_{jn}", dclass="part_slide", axis=list(axis), damping=damp)
    # a light carrier (1e-6 of a gram) so that the slides move the part's centre of mass
    carrier.add("inertial", pos=[0, 0, 0], mass=1e-9, diaginertia=[1e-15, 1e-15, 1e-15])
    ct, st = math.cos(th0), math.sin(th0)
    body = carrier.add(
        "body", name=name, pos=[-(ct * c[0] - st * c[1]), -(st * c[0] + ct * c[1]), -h / 2], quat=yaw_quat(th0)
    )
    body.add("joint", name=f"{name}_spin", dclass="part_spin", pos=[c[0], c[1], h / 2], damping=gamma * polar)
    body.add(
        "inertial",
        pos=[c[0], c[1], h / 2],
        mass=mass,
        fullinertia=[
            rho_h * (ixx + area * h * h / 12),
            rho_h * (iyy + area * h * h / 12),
            rho_h * polar,
            -rho_h * ixy,
            0.0,
            0.0,
        ],
    )
    extra = {} if rgba is None else {"rgba": list(rgba)}
    pieces = convex_partition(part)
    for i, ring in enumerate(pieces):
        verts = np.concatenate(
            [np.column_stack([ring, np.zeros(len(ring))]), np.column_stack([ring, np.full(len(ring), h)])]
        )
        mesh = root.asset.add("mesh", name=f"{name}_piece{i}", vertex=verts.ravel())
        body.add("geom", name=f"{name}_collision{i}", dclass="part_collision", mesh=mesh, **extra)
        body.add("geom", name=f"{name}_visual{i}", dclass="part_visual", mesh=mesh, **extra)
    return PartBuild(name, mass, area, polar, gamma, len(pieces))


def qpos_for(model, names: Sequence[str], poses: np.ndarray) -> np.ndarray:
    """``(nq,)`` generalized positions of ``model`` with parts ``names`` at planar ``poses`` ``(n, 3)``
    (x, y of the centre of mass in m, theta in rad), resting on the plate; other dofs at ``qpos0``."""
    poses = np.asarray(poses, dtype=float).reshape(len(names), 3)
    q = model.qpos0.copy()
    q0 = model.qpos0
    for k, n in enumerate(names):
        carrier = model.body(f"{n}_carrier").pos
        # MuJoCo places slide joints at (qpos - qpos0) along their axis: qpos0 is their reference
        for j, target in (("x", poses[k, 0] - carrier[0]), ("y", poses[k, 1] - carrier[1]), ("z", 0.0)):
            a = model.joint(f"{n}_{j}").qposadr[0]
            q[a] = q0[a] + target
        a = model.joint(f"{n}_spin").qposadr[0]
        theta0 = 2.0 * math.atan2(model.body(n).quat[3], model.body(n).quat[0])  # as-built yaw
        q[a : a + 4] = yaw_quat(poses[k, 2] - theta0)
    return q


def build_scene(
    parts: Mapping[str, PlanarPart],
    poses: Mapping[str, Sequence[float]] | None = None,
    *,
    rgba: Mapping[str, Sequence[float]] | None = None,
    **kw,
):
    """``models/chladni`` with ``parts`` (name -> part) added at ``poses`` (name -> (x, y, theta);
    default the plate centre) and :data:`CHLADNI_AVERAGED` applied; returns the compiled scene
    (:class:`feedsim.sim.scene.CompiledScene`)."""
    from feedsim.sim.scene import compile_scene, load_scene

    root = load_scene("chladni")
    for name, part in parts.items():
        pose = (0.0, 0.0, 0.0) if poses is None else poses.get(name, (0.0, 0.0, 0.0))
        add_part(root, part, name=name, pose=pose, rgba=None if rgba is None else rgba.get(name), **kw)
    regime.CHLADNI_AVERAGED.apply(root)
    return compile_scene(root)


def pose_error(a: np.ndarray, b: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """``(position error (n,) m, orientation error (n,) rad modulo period)`` between planar poses."""
    a = np.asarray(a, dtype=float).reshape(-1, 3)
    b = np.asarray(b, dtype=float).reshape(-1, 3)
    d = np.mod(a[:, 2] - b[:, 2], period)
    return np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1]), np.minimum(d, period - d)


def yaw_quat(theta: float) -> np.ndarray:
    """``(4,)`` wxyz quaternion of a rotation by ``theta`` (rad) about z."""
    return np.array([math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2)])


@dataclass(frozen=True)
class FieldRun:
    """One field applied until the parts settled (or the time ran out).

    Attributes:
        field: the field's name.
        duration_s: simulated time it ran, s.
        settled: whether every part met the settle test (speeds below
            :data:`SETTLE_SPEED_M_S` / :data:`SETTLE_SPIN_RAD_S` for :data:`SETTLE_WINDOW_S`).
        poses: ``(n, 3)`` planar poses at the end (x m, y m, theta rad in (-pi, pi]).
        t_end_s: simulation time at the end, s.
    """

    field: str
    duration_s: float
    settled: bool
    poses: np.ndarray
    t_end_s: float


class ChladniPlant(Plant):
    """Parts on the averaged plate.

    Args:
        sim: the simulation of a scene built with :func:`add_part`.
        parts: the planar parts by body name (in the order poses are reported).
        field_speed_m_s: sigma / gamma, the parts' speed in a uniform unit field (m/s); the
            field's density on each part is ``gamma * field_speed_m_s`` (N/m^2 for a unit field).
        hold_steps: steps between field evaluations (zero-order hold).
    """

    def __init__(
        self,
        sim: Simulation,
        parts: Mapping[str, PlanarPart],
        *,
        field_speed_m_s: float = regime.FIELD_SPEED_M_S,
        hold_steps: int = regime.HOLD_STEPS,
    ) -> None:
        super().__init__(sim)
        self.parts = dict(parts)
        self.names = list(self.parts)
        m = self.model
        self.field_speed_m_s = float(field_speed_m_s)
        self.hold_steps = int(hold_steps)
        self.footprints = Footprints.from_rings(self.names, [p.rings for p in self.parts.values()])
        self.drag = np.array(
            [m.joint(f"{n}_x").damping[0] / a for n, a in zip(self.names, self.footprints.area, strict=True)]
        )
        self.applier = FieldApplier(m, self.data, self.footprints, None, gain=self.drag * self.field_speed_m_s)
        self._gain0 = self.applier.gain.copy()
        self._qx = np.array([m.joint(f"{n}_x").qposadr[0] for n in self.names])
        self._qy = np.array([m.joint(f"{n}_y").qposadr[0] for n in self.names])
        self._qz = np.array([m.joint(f"{n}_z").qposadr[0] for n in self.names])
        self._qq = np.array([m.joint(f"{n}_spin").qposadr[0] for n in self.names])
        self._vx = np.array([m.joint(f"{n}_x").dofadr[0] for n in self.names])
        self._vy = np.array([m.joint(f"{n}_y").dofadr[0] for n in self.names])
        self._vs = np.array([m.joint(f"{n}_spin").dofadr[0] for n in self.names])
        self._carrier_xy = np.array([m.body(f"{n}_carrier").pos[:2] for n in self.names])
        self.radius = np.array([p.radius_m for p in self.parts.values()])

    # -- named accessors ---------------------------------------------------------------------
    def first_order_model(self) -> FirstOrderModel:
        """The first-order model whose terminal velocities this plant reproduces."""
        return FirstOrderModel(speed_m_s=self.field_speed_m_s)

    def first_order_simulator(self) -> FirstOrderSimulator:
        """The first-order simulator of this plant's parts (one footprint per part, in the plant's
        order) with :meth:`first_order_model`: the prediction MuJoCo is checked against."""
        return FirstOrderSimulator(footprints_of(list(self.parts.values()), self.names), self.first_order_model())

    def poses(self) -> np.ndarray:
        """``(n, 3)`` planar poses of the parts: centre of mass x, y (m) and yaw (rad, (-pi, pi])."""
        xy, yaw = self.applier.poses()
        return np.column_stack([xy, yaw])

    def pose(self, name: str) -> np.ndarray:
        """``(3,)`` planar pose of part ``name``."""
        return self.poses()[self.names.index(name)]

    def speeds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(planar speed (n,) m/s, spin about the part's normal (n,) rad/s)``."""
        v = self.data.qvel
        return np.hypot(v[self._vx], v[self._vy]), np.abs(v[self._vs + 2])

    def velocities(self) -> np.ndarray:
        """``(n, 3)`` planar velocities: centre of mass vx, vy (m/s, world) and spin about z (rad/s)."""
        v = self.data.qvel
        return np.column_stack([v[self._vx], v[self._vy], v[self._vs + 2]])

    def heights(self) -> np.ndarray:
        """``(n,)`` height of each part's centre of mass above the plate, m."""
        return self.data.xipos[self.applier.body_ids, 2].copy()

    def qpos_for(self, poses: np.ndarray) -> np.ndarray:
        """``(nq,)`` generalized positions with the parts at planar ``poses`` ``(n, 3)`` resting on the plate."""
        return qpos_for(self.model, self.names, poses)

    def body_pose_for(self, name: str, pose: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """World pose of body ``name``'s frame (origin (3,) m, quat wxyz) when the part is at planar
        ``pose`` (x, y of its centre of mass, theta) on the plate: for ``ctx.predict_pose``."""
        x, y, th = (float(v) for v in pose)
        c = self.footprints.centre[self.names.index(name)]
        ct, st = math.cos(th), math.sin(th)
        origin = np.array([x - (ct * c[0] - st * c[1]), y - (st * c[0] + ct * c[1]), 0.0])
        return origin, yaw_quat(th)

    def set_poses(self, poses: np.ndarray) -> None:
        """Put the parts at planar ``poses`` ``(n, 3)``, at rest."""
        self.data.qpos[:] = self.qpos_for(poses)
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def place(self, name: str, pose: Sequence[float], *, active: bool = True) -> None:
        """Move part ``name`` alone to planar ``pose``, at rest; ``active`` False takes it out of
        the field (gain 0: a part parked off the plate, waiting or fed out)."""
        k = self.names.index(name)
        full = qpos_for(self.model, [name], np.asarray(pose, dtype=float)[None, :])
        idx = [self._qx[k], self._qy[k], self._qz[k], *range(self._qq[k], self._qq[k] + 4)]
        self.data.qpos[idx] = full[idx]
        for adr in (self._vx[k], self._vy[k], self.model.joint(f"{name}_z").dofadr[0]):
            self.data.qvel[adr] = 0.0
        self.data.qvel[self._vs[k] : self._vs[k] + 3] = 0.0
        self.applier.gain[k] = self._gain0[k] if active else 0.0
        mujoco.mj_forward(self.model, self.data)

    # -- running fields ----------------------------------------------------------------------
    def run_field(
        self,
        field: PlanarField | None,
        *,
        max_time_s: float = 60.0,
        min_time_s: float = 0.0,
        settle: bool = True,
        name: str | None = None,
        rest: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    ) -> FieldRun:
        """Apply ``field`` (None: none) until the parts settle, or for ``max_time_s``.

        The field wrench is re-evaluated every ``hold_steps`` steps and held in between; MuJoCo
        steps the chunks itself (no per-step Python).  Settling is checked every 20 ms: the parts
        in the field count as at rest when ``rest(poses (n, 3), velocities (n, 3)) -> (n,) bool``
        holds for all of them (default: speed <= :data:`SETTLE_SPEED_M_S` and spin <=
        :data:`SETTLE_SPIN_RAD_S`), and settled after :data:`SETTLE_WINDOW_S` at rest.  A custom
        ``rest`` serves equilibria that are not points, e.g. a node line along which a part
        still creeps (``chladni-modes``).
        """
        m, d, sim = self.model, self.data, self.sim
        self.applier.field = field
        total = int(round(max_time_s / sim.timestep_s))
        min_steps = int(round(min_time_s / sim.timestep_s))
        check = max(1, int(round(0.02 / sim.timestep_s)))
        window = int(round(SETTLE_WINDOW_S / sim.timestep_s))
        t0 = sim.time_s
        done = 0
        quiet = 0
        settled = False
        next_check = check
        next_apply = 0  # step count at which the held wrench is re-evaluated
        if field is None:
            self.applier.clear()
        while done < total:
            k = min(
                next_apply - done if done < next_apply else self.hold_steps,
                sim.steps_to_next_frame(),
                total - done,
                next_check - done,
            )
            if field is not None and done >= next_apply:
                self.applier.apply()
                next_apply = done + self.hold_steps
            mujoco.mj_step(m, d, nstep=k)
            sim.advanced(k)
            done += k
            if done >= next_check:
                next_check += check
                if settle:
                    live = self.applier.gain > 0
                    if rest is None:
                        v, w = self.speeds()
                        still = bool(np.all(v[live] <= SETTLE_SPEED_M_S) and np.all(w[live] <= SETTLE_SPIN_RAD_S))
                    else:
                        still = bool(np.all(np.asarray(rest(self.poses(), self.velocities()))[live]))
                    if still:
                        quiet += check
                    else:
                        quiet = 0
                    if quiet >= window and done >= min_steps:
                        settled = True
                        break
        self.applier.clear()
        label = name if name is not None else getattr(field, "name", "") or ""
        return FieldRun(label, sim.time_s - t0, settled, self.poses(), sim.time_s)

    def run_sequence(self, fields: Sequence[PlanarField], **kw) -> list[FieldRun]:
        """Each field in turn until settled (``f * g * ...``); one :class:`FieldRun` per field."""
        return [self.run_field(f, **kw) for f in fields]


# -- MuJoCo against the first-order prediction -------------------------------------------------
@dataclass(frozen=True)
class StepsVsFirstOrder:
    """Fields run one after another in MuJoCo, each compared with the first-order prediction.

    Attributes:
        runs: one :class:`FieldRun` per field, in order.
        predicted: per field, ``(n, 3)`` first-order poses of the plant's parts after it (x m,
            y m, theta rad), the whole sequence predicted from the same start as MuJoCo's.
        position_errors_m: per field, the largest distance over the parts between MuJoCo's and
            the predicted centre, m.
        orientation_errors_rad: per field, the largest orientation difference over the parts,
            modulo the period, rad.
    """

    runs: list[FieldRun]
    predicted: list[np.ndarray]
    position_errors_m: list[float]
    orientation_errors_rad: list[float]

    @property
    def settled(self) -> bool:
        """Whether every field ran until the parts settled."""
        return all(r.settled for r in self.runs)

    @property
    def max_position_error_m(self) -> float:
        """The largest of :attr:`position_errors_m`, m."""
        return max(self.position_errors_m)

    @property
    def max_orientation_error_rad(self) -> float:
        """The largest of :attr:`orientation_errors_rad`, rad."""
        return max(self.orientation_errors_rad)


METRICS_EVERY_FRAMES = 10  # a sample every 10th recorded frame: 10 Hz at the default 100 Hz /tf rate


FrameMetrics = Callable[[mujoco.MjModel, mujoco.MjData], dict[str, float]]


def every_nth_frame(sample: FrameMetrics, n: int = METRICS_EVERY_FRAMES) -> FrameMetrics:
    """A frame-metrics function (``Simulation.add_frame_metrics``) that calls ``sample(model, data)``
    at every ``n``-th recorded frame and returns nothing ({}) at the others."""
    frames = 0

    def frame(model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, float]:
        nonlocal frames
        frames += 1
        return {} if frames % n else sample(model, data)

    return frame


class FieldMetrics:
    """A field-sequence scenario's metrics over time, written only to a recording (nothing without one).

    ``sample(poses (n, 3)) -> {name: value}``: the scenario's own per-frame values (poses: x, y m,
    theta rad in the plate frame, as :meth:`ChladniPlant.poses`), taken every
    :data:`METRICS_EVERY_FRAMES`-th recorded frame together with ``field_step`` (the field running,
    from 1).  Handed to :func:`run_vs_first_order` as ``metrics``: at every field's end it logs
    :meth:`field_done`'s ``step_position_error_vs_first_order_m`` and
    ``step_orientation_error_vs_first_order_rad`` (MuJoCo's largest pose error against the field's
    first-order prediction, m; rad modulo the period) and advances :attr:`step` (fields done).
    """

    def __init__(self, plant: ChladniPlant, sample: Callable[[np.ndarray], dict[str, float]]) -> None:
        self.plant, self.step, self._sample = plant, 0, sample
        plant.sim.add_frame_metrics(every_nth_frame(self._frame))

    def _frame(self, model, data) -> dict[str, float]:
        return {"field_step": self.step + 1, **self._sample(self.plant.poses())}

    def field_done(self, k: int, position_error_m: float, orientation_error_rad: float) -> None:
        """Field ``k`` (from 0) ended with these largest errors against its first-order prediction."""
        self.step = k + 1
        self.plant.sim.metrics(
            step_position_error_vs_first_order_m=position_error_m,
            step_orientation_error_vs_first_order_rad=orientation_error_rad,
        )


def run_vs_first_order(
    plant: ChladniPlant,
    fields: Sequence[PlanarField],
    start: np.ndarray,
    *,
    period: float,
    max_time_s: float,
    predict_pose: Callable[..., None],
    label: Callable[[int, PlanarField], str],
    after: Callable[[int, PlanarField, FieldRun], None] | None = None,
    metrics: FieldMetrics | None = None,
) -> StepsVsFirstOrder:
    """Run ``fields`` in turn on ``plant`` (each until settled), against the first-order prediction.

    :meth:`ChladniPlant.first_order_simulator` predicts the whole sequence from ``start`` ``(n, 3)``
    (the poses the scene was built with).  After field ``k`` ends, each part's predicted pose is
    handed to ``predict_pose`` (``ctx.predict_pose``) at the run's end time with ``label(k, field)``,
    MuJoCo's poses are compared with it (orientation modulo ``period``, rad: the part's symmetry),
    the largest errors go to ``metrics`` (:meth:`FieldMetrics.field_done`), and then
    ``after(k, field, run)`` is called (the scenario's event).  ``max_time_s``: the longest one
    field may run, s.
    """
    predicted = [r.poses for r in plant.first_order_simulator().run_sequence(fields, start)]
    runs, errs_p, errs_t = [], [], []
    for k, (f, pred) in enumerate(zip(fields, predicted, strict=True)):
        r = plant.run_field(f, max_time_s=max_time_s)
        for i, nm in enumerate(plant.names):
            predict_pose(nm, r.t_end_s, *plant.body_pose_for(nm, pred[i]), label=label(k, f))
        dp, dt = pose_error(r.poses, pred, period)
        errs_p.append(float(dp.max()))
        errs_t.append(float(dt.max()))
        runs.append(r)
        if metrics is not None:
            metrics.field_done(k, errs_p[-1], errs_t[-1])
        if after is not None:
            after(k, f, r)
    return StepsVsFirstOrder(runs, predicted, errs_p, errs_t)
