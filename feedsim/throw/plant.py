"""The MuJoCo 1JAG arm: scene with a part, named accessors, throws inside ``mujoco.rollout``.

The only MuJoCo-facing module of :mod:`feedsim.throw`.  Frames: world x along the horizontal
arm from the pivot, world z opposite gravity (the paper's y), plane of motion x-z.  The part
body's joints are ``part_x``, ``part_z`` (slides, m: its centre of mass) and ``part_rot``
(hinge about -y, rad: the paper's CCW orientation ``psi``), so ``qpos`` of the part *is* the
analytic state ``(x, y, psi)``.  The arm joint ``arm_hinge`` (about -y, rad, CCW positive) is
held by the stiff servo ``arm_servo``.

Contact geometry: the part touches the arm through small spheres at its hull vertices, inset
by their radius so that the rounded hull's edges coincide with the true edges (resting heights
are exact).  That is the paper's contact model (only hull vertices meet a flat arm); the prism
is the visual geometry and its mass properties are set explicitly (radius of gyration of the
real part, not of its hull).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from dm_control import mjcf
from mujoco import rollout as mj_rollout

from feedsim.contact.regime import Regime
from feedsim.contact.throw import STICKING_CATCH
from feedsim.sim.plant import Plant
from feedsim.throw.part import ThrowPart

SPHERE_RADIUS_M = 0.0005  # vertex contact spheres: small against the part (cm) and the 3 mm goal
PART_THICKNESS_M = 0.005  # prism depth along y (visual and mass only)
PART_DENSITY = 1200.0  # kg/m^3, acrylic-like plastic
SETTLE_SPEED = 2e-3  # m/s: |v| of the centre of mass below this ...
SETTLE_RATE = 2e-2  # rad/s: ... and |omega| below this ...
SETTLE_WINDOW_S = 0.05  # ... for this long, after the first impact: settled
PART_JOINTS = ("part_x", "part_z", "part_rot")
LONG_SETTLE_S = 30.0  # s: the longest a throw may take to settle (slow tipping over a vertex)
AUTO_THROWS_MAX = 800  # cap on a scenario's automatic throw count
CONTACT_GAP_M = 2e-5  # a vertex sphere closer than this to the arm counts as touching


def inset_hull(hull: np.ndarray, r: float) -> np.ndarray:
    """``(m, 2)`` the convex polygon ``hull`` (CCW) offset inward by ``r`` (m): sphere centres."""
    m = len(hull)
    out = np.empty_like(hull)
    for k in range(m):
        p0, p1, p2 = hull[k - 1], hull[k], hull[(k + 1) % m]
        e0, e1 = p1 - p0, p2 - p1
        n0 = np.array([-e0[1], e0[0]]) / np.hypot(*e0)  # inward normals (CCW polygon: left)
        n1 = np.array([-e1[1], e1[0]]) / np.hypot(*e1)
        # intersection of the two offset lines
        a = np.array([n0, n1])
        b = np.array([n0 @ p1 + r, n1 @ p1 + r])
        out[k] = np.linalg.solve(a, b)
    return out


def _prism_mesh(hull: np.ndarray, depth: float) -> tuple[np.ndarray, np.ndarray]:
    m = len(hull)
    verts = [(x, -depth / 2, z) for x, z in hull] + [(x, depth / 2, z) for x, z in hull]
    faces = []
    for k in range(1, m - 1):
        faces.append((0, k + 1, k))
        faces.append((m, m + k, m + k + 1))
    for k in range(m):
        j = (k + 1) % m
        faces.append((k, j, m + j))
        faces.append((k, m + j, m + k))
    return np.array(verts, dtype=float), np.array(faces, dtype=int)


def build_scene(
    part: ThrowPart,
    *,
    h: float,
    regime: Regime = STICKING_CATCH,
    sphere_radius: float = SPHERE_RADIUS_M,
    start: tuple[float, float, float] | None = None,
) -> mjcf.RootElement:
    """``models/1jag/scene.xml`` with the catch surface at offset ``h`` (m) and ``part`` added.

    The part body ``part`` starts at the origin, or, with ``start`` = (x m, z m, psi rad), in that
    pose (a recording's first frame then shows the real start, e.g. :meth:`ThrowPlant.rest_state`).
    Either way the joints read the absolute pose: the body is placed at ``start`` and each joint's
    ``ref`` is the start value (MuJoCo measures slide and hinge joints from ``qpos0`` = ``ref``), and
    the slide axes are given in the rotated body frame so that they stay world x and z.
    """
    from feedsim.sim.scene import load_scene

    root = load_scene("1jag")
    catch = root.find("geom", "catch_surface")
    half = float(catch.size[2])
    catch.pos = [catch.pos[0], catch.pos[1], h - half]
    beam = root.find("geom", "arm_beam_visual")
    beam.pos = [beam.pos[0], beam.pos[1], h - 2 * half - float(beam.size[2])]
    root.find("site", "arm_surface").pos = [0.0, 0.0, h]
    x0, z0, psi0 = (0.0, 0.0, 0.0) if start is None else (float(v) for v in start)
    body = root.worldbody.add("body", name="part", childclass="part", pos=[x0, 0, z0], quat=part_quat_wxyz(psi0))
    c, s = math.cos(psi0), math.sin(psi0)  # world x and z in the body frame rotated by psi0 about -y
    body.add("joint", name="part_x", type="slide", axis=[c, 0, -s], ref=x0)
    body.add("joint", name="part_z", type="slide", axis=[s, 0, c], ref=z0)
    body.add("joint", name="part_rot", type="hinge", axis=[0, -1, 0], ref=psi0)
    area = abs(
        0.5
        * float(
            np.sum(
                part.vertices_given[:, 0] * np.roll(part.vertices_given[:, 1], -1)
                - np.roll(part.vertices_given[:, 0], -1) * part.vertices_given[:, 1]
            )
        )
    )
    mass = PART_DENSITY * PART_THICKNESS_M * area
    iyy = mass * part.rho_m**2
    body.add("inertial", pos=[0, 0, 0], mass=mass, diaginertia=[iyy, iyy + mass * PART_THICKNESS_M**2 / 12, iyy])
    verts, faces = _prism_mesh(part.hull, PART_THICKNESS_M)
    root.asset.add("mesh", name="part_prism", vertex=verts.ravel(), face=faces.ravel())
    body.add("geom", name="part_visual", type="mesh", mesh="part_prism", dclass="part_visual", mass=0)
    for k, (x, z) in enumerate(inset_hull(part.hull, sphere_radius)):
        body.add(
            "geom",
            name=f"part_vertex{k}",
            type="sphere",
            size=[sphere_radius],
            pos=[x, 0, z],
            dclass="part_collision",
            mass=0,
        )
    regime.apply(root)
    return root


@dataclass(frozen=True)
class SimThrows:
    """Throws simulated from N states (arrays ``(N,)``).

    Attributes:
        edge1, r1_m: resting edge and centre-of-mass x after the catch (-1 / nan: not settled).
        rotation_rad: net rotation of the part, rad.
        jog: same edge and |rotation| < pi.
        settled: came to rest within the simulated time.
        orient_err_rad: |psi - psi_rest[edge1]| at rest (how flat the part lies).
        t_impact_s, t_settle_s: first contact after release and settling, s after release.
        slip_m: horizontal travel of the first impact's vertex during the 20 ms after impact.
        bounce_m: the largest height of that vertex above the arm in those 20 ms.

    The actuated throw (:meth:`ThrowPlant.actuated_throw`) reports its release rate and grasp check
    separately.
    """

    edge1: np.ndarray
    r1_m: np.ndarray
    rotation_rad: np.ndarray
    jog: np.ndarray
    settled: np.ndarray
    orient_err_rad: np.ndarray
    t_impact_s: np.ndarray
    t_settle_s: np.ndarray
    slip_m: np.ndarray
    bounce_m: np.ndarray


class ThrowPlant(Plant):
    """The arm with one part: named accessors and batched throws.

    Args:
        sim: a simulation of a :func:`build_scene` model.
        part: the part in it; ``h``: the catch surface offset, m.
    """

    def __init__(self, sim, *, part: ThrowPart, h: float, sphere_radius: float = SPHERE_RADIUS_M) -> None:
        super().__init__(sim)
        self.part = part
        self.h = float(h)
        self.sphere_radius = float(sphere_radius)
        self._qadr = np.array([self.model.joint(n).qposadr[0] for n in PART_JOINTS])
        self._vadr = np.array([self.model.joint(n).dofadr[0] for n in PART_JOINTS])
        self._arm_q = int(self.model.joint("arm_hinge").qposadr[0])
        self._arm_v = int(self.model.joint("arm_hinge").dofadr[0])
        self._centres = inset_hull(part.hull, sphere_radius)
        self._datas: list[mujoco.MjData] = []

    @classmethod
    def for_part(cls, part: ThrowPart, *, h: float, regime: Regime = STICKING_CATCH) -> ThrowPlant:
        """An unrecorded plant for ``part`` with the catch surface at ``h`` (m)."""
        from feedsim.sim.scene import compile_scene
        from feedsim.sim.simulation import Simulation

        return cls(Simulation(compile_scene(build_scene(part, h=h, regime=regime))), part=part, h=h)

    # -- named state -------------------------------------------------------------------
    def arm_angle(self) -> float:
        """Arm angle theta, rad (CCW from horizontal)."""
        return float(self.data.qpos[self._arm_q])

    def arm_rate(self) -> float:
        """Arm rate, rad/s."""
        return float(self.data.qvel[self._arm_v])

    def part_state(self) -> np.ndarray:
        """``(3,)`` the part's (x m, y m, psi rad): centre of mass and CCW orientation."""
        return self.data.qpos[self._qadr].copy()

    def part_rates(self) -> np.ndarray:
        """``(3,)`` the part's (x_dot, y_dot m/s, psi_dot rad/s)."""
        return self.data.qvel[self._vadr].copy()

    def rest_state(self, edge: int, r: float) -> np.ndarray:
        """``(3,)`` the part's qpos resting on ``edge`` at throwing radius ``r`` (m)."""
        return np.array([r, self.h + float(self.part.d[edge]), float(self.part.psi_rest[edge])])

    def place(self, edge: int, r: float, *, rates: np.ndarray | None = None) -> None:
        """Put the part at rest (or with ``rates``) on ``edge`` at radius ``r``, arm horizontal and still.

        Simulated time is kept (a recording's clock runs on).
        """
        t = float(self.data.time)
        mujoco.mj_resetData(self.model, self.data)
        self.data.time = t
        self.data.qpos[self._qadr] = self.rest_state(edge, r)
        if rates is not None:
            self.data.qvel[self._vadr] = rates
        mujoco.mj_forward(self.model, self.data)

    def release_rates(self, edge: int, r: float, theta_dot: float) -> np.ndarray:
        """Eq. 5: ``(3,)`` the part's velocity right after an impulsive throw at ``theta_dot`` (rad/s)."""
        hd = self.h + float(self.part.d[edge])
        return np.array([-hd * theta_dot, r * theta_dot, theta_dot])

    # -- batched throws ------------------------------------------------------------------
    def initial_states(self, edges: np.ndarray, rs: np.ndarray, theta_dot: float) -> np.ndarray:
        """``(N, nstate)`` full-physics states right after impulsive throws from ``(edges, rs)``."""
        out = []
        for e, r in zip(edges, rs, strict=True):
            self.place(int(e), float(r), rates=self.release_rates(int(e), float(r), theta_dot))
            out.append(self.state())
        return np.array(out)

    def _thread_datas(self, n: int) -> list[mujoco.MjData]:
        while len(self._datas) < n:
            self._datas.append(mujoco.MjData(self.model))
        return self._datas[:n]

    def place_tilted(self, edge: int, r: float, angle: float) -> None:
        """Part at rest on ``edge`` at ``r`` (m along the arm) with the arm held at ``angle`` (rad)."""
        self.place(edge, r)
        c, s = math.cos(angle), math.sin(angle)
        hd = self.h + float(self.part.d[edge])
        self.data.qpos[self._arm_q] = angle
        self.data.qpos[self._qadr] = [c * r - s * hd, s * r + c * hd, float(self.part.psi_rest[edge]) + angle]
        self.data.ctrl[:] = angle
        mujoco.mj_forward(self.model, self.data)

    def rollout_states(
        self, states0: np.ndarray, nstep: int, *, threads: int = 2, arm_angle: float = 0.0
    ) -> np.ndarray:
        """``(N, nstep, nstate)`` states of N rollouts inside ``mujoco.rollout``, servo held at ``arm_angle`` rad."""
        ctrl = np.full((len(states0), nstep, self.model.nu), float(arm_angle))
        datas = self._thread_datas(max(1, min(threads, len(states0))))
        st, _ = mj_rollout.rollout(self.model, datas if len(datas) > 1 else datas[0], states0, ctrl)
        return st

    def analyse(self, states0: np.ndarray, states: np.ndarray, edge0: np.ndarray) -> SimThrows:
        """Landing edge, radius, rotation, settling and first-impact slip/bounce from rollout states."""
        dt = float(self.model.opt.timestep)
        nq = self.model.nq
        q = states[:, :, 1 : 1 + nq][:, :, self._qadr]  # (N, T, 3)
        v = states[:, :, 1 + nq : 1 + nq + self.model.nv][:, :, self._vadr]
        n, T, _ = q.shape
        c, s = np.cos(q[:, :, 2]), np.sin(q[:, :, 2])
        cx = (
            q[:, :, 0, None]
            + c[:, :, None] * self._centres[None, None, :, 0]
            - s[:, :, None] * self._centres[None, None, :, 1]
        )
        cz = (
            q[:, :, 1, None]
            + s[:, :, None] * self._centres[None, None, :, 0]
            + c[:, :, None] * self._centres[None, None, :, 1]
        )
        gap = cz - self.sphere_radius - self.h  # (N, T, m) sphere bottom height above the arm
        touching = gap.min(axis=2) < CONTACT_GAP_M
        lifted = np.cumsum(~touching, axis=1) > 0  # has left the arm since release
        contact_after = touching & lifted
        t_imp_i = np.where(contact_after.any(axis=1), np.argmax(contact_after, axis=1), -1)
        speed = np.hypot(v[:, :, 0], v[:, :, 1])
        rest = self.part.psi_rest
        flat = np.min(np.abs(np.angle(np.exp(1j * (q[:, :, 2, None] - rest[None, None, :])))), axis=2) < 0.05
        # still and flat on an edge (a part slowly tipping over a vertex near R_flip is momentarily still)
        still = (speed < SETTLE_SPEED) & (np.abs(v[:, :, 2]) < SETTLE_RATE) & flat
        win = max(1, int(round(SETTLE_WINDOW_S / dt)))
        cs = np.concatenate([np.zeros((n, 1)), np.cumsum(still, axis=1)], axis=1)
        run = cs[:, win:] - cs[:, :-win]  # run[t] = still steps in [t, t + win)
        ok_run = run >= win
        # a part whose vertex never clears the arm by CONTACT_GAP_M (tiny throws near R_clear) pivots
        # about it instead of flying: its "impact" is the release itself
        after = np.arange(T - win + 1)[None, :] > np.maximum(t_imp_i, 0)[:, None]
        ok_run &= after
        settled = ok_run.any(axis=1)
        t_set_i = np.where(settled, np.argmax(ok_run, axis=1), -1)
        rows = np.arange(n)
        psi_end = q[rows, np.maximum(t_set_i, 0), 2]
        x_end = q[rows, np.maximum(t_set_i, 0), 0]
        diff = np.angle(np.exp(1j * (psi_end[:, None] - rest[None, :])))
        edge1 = np.argmin(np.abs(diff), axis=1)
        err = np.abs(diff[rows, edge1])
        settled &= err < 0.05
        psi0 = states0[:, 1 : 1 + nq][:, self._qadr][:, 2]
        rot = psi_end - psi0
        edge1 = np.where(settled, edge1, -1)
        jog = settled & (edge1 == edge0) & (np.abs(rot) < math.pi)
        # first impact: slip and bounce of the vertex that struck first, over 20 ms
        w = max(1, int(round(0.02 / dt)))
        slip = np.full(n, np.nan)
        bounce = np.full(n, np.nan)
        for k in range(n):
            t0 = t_imp_i[k]
            if t0 < 0:
                continue
            vk = int(np.argmin(gap[k, t0]))
            seg = slice(t0, min(T, t0 + w))
            slip[k] = float(np.max(np.abs(cx[k, seg, vk] - cx[k, t0, vk])))
            bounce[k] = float(max(0.0, np.max(gap[k, seg, vk])))
        t_rel = states0[:, 0]
        t_imp = np.where(t_imp_i >= 0, states[rows, np.maximum(t_imp_i, 0), 0] - t_rel, np.nan)
        t_set = np.where(settled, states[rows, np.maximum(t_set_i, 0), 0] - t_rel, np.nan)
        return SimThrows(edge1, np.where(settled, x_end, np.nan), rot, jog, settled, err, t_imp, t_set, slip, bounce)

    def throw_batch(
        self,
        edges: np.ndarray,
        rs: np.ndarray,
        theta_dot: float,
        *,
        duration_s: float = 1.0,
        max_duration_s: float = 6.0,
        threads: int = 2,
    ) -> SimThrows:
        """Impulsive throws (eq. 5 velocities at theta = 0) from every ``(edges, rs)``, caught and settled.

        Rolls out ``duration_s`` at a time (inside ``mujoco.rollout``, ``threads`` threads) until every
        part has settled or ``max_duration_s`` has passed.
        """
        edges = np.asarray(edges, dtype=int)
        rs = np.asarray(rs, dtype=float)
        s0 = self.initial_states(edges, rs, theta_dot)
        nstep = int(math.ceil(duration_s / self.model.opt.timestep))
        chunks = [self.rollout_states(s0, nstep, threads=threads)]
        while True:
            st = np.concatenate(chunks, axis=1)
            res = self.analyse(s0, st, edges)
            if res.settled.all() or st.shape[1] * self.model.opt.timestep >= max_duration_s:
                break
            chunks.append(self.rollout_states(st[:, -1], nstep, threads=threads))
        late = np.flatnonzero(~res.settled)
        if late.size and max_duration_s < LONG_SETTLE_S:
            # a throw ending near a balance over a vertex (close to R_flip) tips over slowly: give
            # the few unsettled ones a long rollout of their own
            more = self.throw_batch(
                edges[late], rs[late], theta_dot, duration_s=2.0, max_duration_s=LONG_SETTLE_S, threads=threads
            )
            merged = {}
            for f in SimThrows.__dataclass_fields__:
                a = np.array(getattr(res, f), copy=True)
                a[late] = getattr(more, f)
                merged[f] = a
            res = SimThrows(**merged)
        return res

    def chain(
        self, edge0: np.ndarray, r0: np.ndarray, theta_dot, n_throws: int, *, threads: int = 2
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[SimThrows]]:
        """``n_throws`` successive throws from every initial state, each from the last simulated rest state.

        ``theta_dot``: the release rate (rad/s), one for all throws or ``(n_throws,)`` one per throw
        (a design's rate schedule).

        Each throw starts from the measured ``(edge1, R1)`` with the part placed exactly at rest there
        (the sub-millimetre settling residuals of height and angle are not carried over).

        Returns:
            edges ``(T+1, N)``, radii ``(T+1, N)`` m, flips ``(T, N)`` (-1 / nan after a failure),
            and every throw's :class:`SimThrows`.
        """
        e = np.asarray(edge0, dtype=int).copy()
        r = np.asarray(r0, dtype=float).copy()
        n = len(r)
        edges = np.full((n_throws + 1, n), -1)
        radii = np.full((n_throws + 1, n), np.nan)
        flips = np.zeros((n_throws, n), dtype=bool)
        edges[0], radii[0] = e, r
        alive = np.ones(n, dtype=bool)
        rates = np.broadcast_to(np.asarray(theta_dot, dtype=float), (n_throws,))
        log = []
        for t in range(n_throws):
            idx = np.flatnonzero(alive)
            if idx.size == 0:
                break
            res = self.throw_batch(e[idx], r[idx], float(rates[t]), threads=threads)
            log.append(res)
            ok = res.settled & self.part.stable[np.maximum(res.edge1, 0)]
            alive[idx[~ok]] = False
            good = idx[ok]
            e[good], r[good] = res.edge1[ok], res.r1_m[ok]
            edges[t + 1, good], radii[t + 1, good] = e[good], r[good]
            flips[t, good] = ~res.jog[ok]
        return edges, radii, flips, log

    # -- actuated throw --------------------------------------------------------------------
    def actuated_throw(
        self,
        edge: int,
        r: float,
        theta_dot: float,
        *,
        carry_angle: float = 0.02,
        stop_decel: float = 2000.0,
        mu: float,
        duration_s: float = 3.0,
    ) -> dict:
        """A throw by the arm's motor: accelerate from ``-carry_angle`` (rad) to ``theta_dot`` at theta = 0,
        then stop at ``stop_decel`` (rad/s^2) and hold theta = 0 for the catch.

        The part starts at rest on the tilted arm, centre of mass at radius ``r`` along the arm.
        Returns the measured release rate, whether the carry stayed in a dynamic grasp (the wrench
        cone test on the arm's measured (theta, theta_dot, theta_ddot) with friction ``mu``, and
        the part's slip along the arm during the carry), and the landing ``SimThrows`` fields.
        """
        from feedsim.throw.grasp import is_dynamic_grasp

        m, d = self.model, self.data
        dt = float(m.opt.timestep)
        alpha = theta_dot**2 / (2.0 * carry_angle)
        t1 = theta_dot / alpha
        t2 = t1 + theta_dot / stop_decel
        n = int(math.ceil(duration_s / dt))
        t = (np.arange(n) + 1) * dt
        th = np.where(
            t < t1,
            -carry_angle + 0.5 * alpha * t**2,
            np.where(t < t2, theta_dot * (t - t1) - 0.5 * stop_decel * (t - t1) ** 2, theta_dot**2 / (2 * stop_decel)),
        )
        thd = np.where(t < t1, alpha * t, np.where(t < t2, theta_dot - stop_decel * (t - t1), 0.0))
        thdd = np.where(t < t1, alpha, np.where(t < t2, -stop_decel, 0.0))
        back = t >= t2 + 0.002  # return to exactly 0 after the stop (well before any landing)
        th = np.where(back, 0.0, th)
        thd = np.where(back, 0.0, thd)
        act = m.actuator("arm_servo")
        kp, kv = float(act.gainprm[0]), -float(act.biasprm[2])
        mujoco.mj_resetData(m, d)
        d.qpos[self._arm_q] = -carry_angle
        inertia = self._arm_inertia()
        ctrl = (th + kv / kp * thd + inertia / kp * thdd)[:, None]
        c, s = math.cos(-carry_angle), math.sin(-carry_angle)
        hd = self.h + float(self.part.d[edge])
        d.qpos[self._qadr] = [c * r - s * hd, s * r + c * hd, float(self.part.psi_rest[edge]) - carry_angle]
        d.ctrl[:] = ctrl[0]
        mujoco.mj_forward(m, d)
        s0 = self.state()[None]
        datas = self._thread_datas(1)
        st, _ = mj_rollout.rollout(m, datas[0], s0, ctrl[None])
        nq = m.nq
        q = st[0, :, 1 : 1 + nq]
        v = st[0, :, 1 + nq : 1 + nq + m.nv]
        arm_q, arm_v = q[:, self._arm_q], v[:, self._arm_v]
        arm_a = np.gradient(arm_v, dt)
        # the part in the arm frame: radius along the arm and slip during the carry
        pq = q[:, self._qadr]
        ca, sa = np.cos(arm_q), np.sin(arm_q)
        u_arm = ca * pq[:, 0] + sa * pq[:, 1]
        carry = (t < t1 - 0.001) & (t > 0.002)  # the carry, without the servo's start and the stop
        slip = float(np.max(np.abs(u_arm[carry] - u_arm[0]))) if carry.any() else 0.0
        grasp = all(
            is_dynamic_grasp(
                self.part,
                edge,
                float(u_arm[k]),
                h=self.h,
                g=float(m.opt.gravity[2]),
                mu=mu,
                theta=float(arm_q[k]),
                theta_dot=float(arm_v[k]),
                theta_ddot=float(arm_a[k]),
            )
            for k in np.flatnonzero(carry)
        )
        k_rel = int(np.argmin(np.abs(t - t1)))
        res = self.analyse(st[0, k_rel][None], st[:, k_rel:], np.array([edge]))
        # the release rate is the part's own rate in free flight (constant there), 3-6 ms after t1
        fl = (t > t1 + 0.003) & (t < t1 + 0.006)
        rate = float(np.mean(v[fl][:, self._vadr[2]]))
        k_imp = k_rel + int(round(res.t_impact_s[0] / dt)) if np.isfinite(res.t_impact_s[0]) else n - 1
        return {
            "release_rate": rate,
            "release_angle": float(arm_q[k_rel]),
            "carry_slip_m": slip,
            "grasp_ok": bool(grasp and slip < 1e-4),
            "edge1": int(res.edge1[0]),
            "r1_m": float(res.r1_m[0]),
            "jog": bool(res.jog[0]),
            "settled": bool(res.settled[0]),
            "arm_rate_at_impact": float(arm_v[min(k_imp, n - 1)]),
            "arm_angle_at_impact": float(arm_q[min(k_imp, n - 1)]),
            "r_release_m": float(pq[k_rel, 0]),
            "psi_release": float(pq[k_rel, 2]),
        }

    def _arm_inertia(self) -> float:
        """The arm's moment of inertia about its hinge, kg m^2 (from the compiled model)."""
        b = self.model.body("arm")
        com = np.asarray(b.ipos)
        iyy = float(b.inertia[1])
        return iyy + float(b.mass[0]) * float(com[0] ** 2 + com[2] ** 2)


def _nanmedian(x: np.ndarray) -> float | None:
    return float(np.nanmedian(x)) if np.isfinite(x).any() else None


# -- comparisons with the analytic model (used by the CLI's --sim and the scenarios) -------------
def compare_map(part: ThrowPart, s, *, n_r: int = 12, threads: int = 2) -> dict:
    """MuJoCo against the analytic throw map on a grid of (stable edge, R) from R_min to R_max.

    Returns a JSON-ready dict: ``same_edge_fraction``, ``same_kind_fraction``, ``median_abs_dr1_m``,
    ``p95_abs_dr1_m``, first-impact ``slip_m``/``bounce_m`` medians and maxima, and
    ``disagreements`` (every grid state whose landing edge or jog/flip differs, or |dR1| > 3 mm, with
    the friction ratio ``mu_needed`` its analytic catch asks for), and the median |dR1| split by
    whether that catch stays within the arm's friction (``inf``: a pivot would unload).
    """
    from feedsim.throw.flight import throw
    from feedsim.throw.throwmap import initial_grid, throw_map

    e0, r0 = initial_grid(part, s, n_r)
    an = throw_map(part, e0, r0, s)
    need = throw(part, e0, r0, h=s.h, theta_dot=s.theta_dot, g=s.g, friction=True).mu_needed
    plant = ThrowPlant.for_part(part, h=s.h)
    sim = plant.throw_batch(e0, r0, s.theta_dot, threads=threads)
    both = an.valid & sim.settled
    same = both & (an.edge1 == sim.edge1)
    dr = np.abs(an.r1_m - sim.r1_m)
    dis = []
    for k in np.flatnonzero(~same | (dr > 0.003) | (an.jog != sim.jog)):
        dis.append(
            {
                "edge": int(e0[k]),
                "r": float(r0[k]),
                "analytic": {"edge1": int(an.edge1[k]), "r1": float(an.r1_m[k]), "kind": str(an.kind[k])},
                "sim": {"edge1": int(sim.edge1[k]), "r1": float(sim.r1_m[k]), "kind": "jog" if sim.jog[k] else "flip"},
                "mu_needed": float(need[k]),
            }
        )
    slips = need > s.mu  # the sticking/rolling catch asks for more friction than the arm has (or unloads)
    dr_ok = np.where(same & ~slips, dr, np.nan)
    dr_slip = np.where(same & slips, dr, np.nan)
    return {
        "states": int(len(r0)),
        "same_edge_fraction": float(np.mean(same)),
        "same_kind_fraction": float(np.mean(both & (an.jog == sim.jog))),
        "median_abs_dr1_m": float(np.nanmedian(np.where(same, dr, np.nan))),
        "p95_abs_dr1_m": float(np.nanpercentile(np.where(same, dr, np.nan), 95)),
        "slip_median_m": float(np.nanmedian(sim.slip_m)),
        "slip_max_m": float(np.nanmax(sim.slip_m)),
        "bounce_median_m": float(np.nanmedian(sim.bounce_m)),
        "bounce_max_m": float(np.nanmax(sim.bounce_m)),
        "catch_needs_more_friction_fraction": float(np.mean(slips)),
        "median_abs_dr1_m_catch_within_friction": _nanmedian(dr_ok),
        "median_abs_dr1_m_catch_beyond_friction": _nanmedian(dr_slip),
        "disagreements": dis,
        "_arrays": {"edge0": e0, "r0": r0, "analytic": an, "sim": sim, "mu_needed": need},
    }


def compare_cycle(part: ThrowPart, s, ls, *, n_states: int = 4, n_throws: int = 60, threads: int = 2) -> dict:
    """Chain ``n_throws`` MuJoCo throws from ``n_states`` of the limit set's initial states (upper half in R).

    Each simulated throw is also predicted by the analytic map from the same simulated state.
    Returns the MuJoCo cycle (:func:`feedsim.throw.throwmap.find_cycle`), throws per cycle, the
    fraction of states reaching the analytic cycle, and per-throw agreement.
    """
    from collections import Counter

    from feedsim.throw.throwmap import find_cycle, throw_map

    # states spread over the upper half of the grid's radii: their analytic transients are short, so
    # ``n_throws`` shows the cycle (states near R_clear jog for hundreds of throws first)
    upper = np.flatnonzero(ls.r0_m >= np.median(ls.r0_m))
    pick = upper[np.linspace(0, len(upper) - 1, n_states).round().astype(int)]
    plant = ThrowPlant.for_part(part, h=s.h)
    edges, radii, flips, _ = plant.chain(ls.edge0[pick], ls.r0_m[pick], s.theta_dot, n_throws, threads=threads)
    tail = max(2, min(n_throws // 2, 150))
    cycles = [find_cycle(edges[:, k], radii[:, k], flips[:, k], tail=tail) for k in range(n_states)]
    # throw-by-throw: the analytic map from every simulated state
    ok = (edges[:-1] >= 0) & (edges[1:] >= 0)
    pe, pr = edges[:-1][ok], radii[:-1][ok]
    pred = throw_map(part, pe, pr, s)
    same = pred.edge1 == edges[1:][ok]
    dr = np.abs(pred.r1_m - radii[1:][ok])
    counts = Counter(c.edges for c in cycles if c.edges)
    best = counts.most_common(1)[0][0] if counts else ()
    tpc = [c.throws_per_cycle for c in cycles if c.edges == best]
    return {
        "states": int(n_states),
        "throws_per_state": int(n_throws),
        "cycle": list(best),
        "throws_per_cycle": None if not tpc else float(np.mean(tpc)),
        "same_cycle_as_analytic": tuple(best) == tuple(ls.cycle),
        "converged_fraction": float(np.mean([c.edges == tuple(ls.cycle) for c in cycles])),
        "throws": int(ok.sum()),
        "same_edge_fraction": float(np.mean(same)) if same.size else float("nan"),
        "median_abs_dr1_m": float(np.nanmedian(np.where(same, dr, np.nan))) if same.size else float("nan"),
        "_arrays": {"edges": edges, "radii": radii, "flips": flips},
    }


def confirm_design(
    part: ThrowPart,
    edge: int,
    h: float,
    rates: np.ndarray,
    *,
    n_states: int = 50,
    seed: int = 0,
    mu: float = 1.0,
    g: float = -2.2,
    threads: int = 2,
) -> dict:
    """Throw ``n_states`` random initial states through a design on the MuJoCo arm (impulsive throws).

    ``rates``: ``(n,)`` the design's release rate per throw (rad/s; constant for a fixed setting);
    initial states: :func:`feedsim.throw.design.random_states` (a uniform stable edge, R uniform from
    R_min + 5 mm to the arm's reach) with ``seed``.  Every simulated throw is also predicted by the
    map from the simulated state before it, so a state that ends elsewhere is traced to its first
    throw that disagrees.

    Returns ``success_rate`` (fraction resting on ``edge`` after the n throws), the analytic
    ``predicted_success_rate`` for the same initial states (exact map), ``ended_on`` (edge ->
    count), ``same_edge_fraction`` / ``median_abs_dr1_m`` over every throw, ``disagreements`` (one
    entry per state that did not end on ``edge``) and ``_arrays`` (edges and radii ``(n+1, N)``).
    """
    from feedsim.throw.design import random_states, run_schedule
    from feedsim.throw.throwmap import ThrowSettings, throw_map

    rates = np.asarray(rates, dtype=float)
    n = len(rates)
    e0, r0 = random_states(part, h, mu, n_states, seed)
    plant = ThrowPlant.for_part(part, h=h)
    edges, radii, flips, _ = plant.chain(e0, r0, rates, n, threads=threads)
    pred_end = run_schedule(part, e0, r0, h, rates, g=g, mu=mu)[0][-1]
    # every throw predicted from the simulated state before it
    same = np.zeros((n, n_states), dtype=bool)
    dr = np.full((n, n_states), np.nan)
    pe = np.full((n, n_states), -1)
    pr = np.full((n, n_states), np.nan)
    for t in range(n):
        ok = edges[t] >= 0
        if not ok.any():
            break
        res = throw_map(part, edges[t, ok], radii[t, ok], ThrowSettings(h=h, theta_dot=float(rates[t]), g=g, mu=mu))
        pe[t, ok], pr[t, ok] = res.edge1, res.r1_m
        done = ok & (edges[t + 1] >= 0)
        same[t] = done & (pe[t] == edges[t + 1])
        dr[t, same[t]] = np.abs(pr[t, same[t]] - radii[t + 1, same[t]])
    thrown = edges[:-1] >= 0
    end = edges[-1]
    disagreements = []
    for k in np.flatnonzero(end != edge):
        bad = np.flatnonzero(thrown[:, k] & ~same[:, k])
        first = None
        if bad.size:
            t = int(bad[0])
            first = {
                "throw": t,
                "edge": int(edges[t, k]),
                "r": float(radii[t, k]),
                "theta_dot": float(rates[t]),
                "sim": [int(edges[t + 1, k]), None if edges[t + 1, k] < 0 else float(radii[t + 1, k])],
                "pred": [int(pe[t, k]), None if pe[t, k] < 0 else float(pr[t, k])],
            }
        disagreements.append(
            {
                "state": int(k),
                "edge0": int(e0[k]),
                "r0": float(r0[k]),
                "sim_final_edge": int(end[k]),
                "pred_final_edge": int(pred_end[k]),
                "first_disagreeing_throw": first,
            }
        )
    ended = {str(int(x)): int(np.sum(end == x)) for x in np.unique(end)}
    return {
        "states": int(n_states),
        "throws": int(n),
        "seed": int(seed),
        "success_rate": float(np.mean(end == edge)),
        "predicted_success_rate": float(np.mean(pred_end == edge)),
        "ended_on": ended,
        "same_edge_fraction": float(same.sum() / max(1, thrown.sum())),
        "median_abs_dr1_m": _nanmedian(dr),
        "disagreements": disagreements,
        "_arrays": {"edges": edges, "radii": radii, "rates": rates, "edge0": e0, "r0": r0},
    }


def part_quat_wxyz(psi: float) -> np.ndarray:
    """``(4,)`` the part body's quaternion (wxyz) for orientation ``psi`` (rad, CCW about -y)."""
    return np.array([math.cos(psi / 2), 0.0, -math.sin(psi / 2), 0.0])


def recorded_chain(
    plant: ThrowPlant,
    predict_pose,
    edge0: int,
    r0: float,
    s,
    n_throws: int,
    *,
    rates: np.ndarray | None = None,
    throw_metrics: bool = False,
) -> dict:
    """``n_throws`` throws through :meth:`Plant.rollout` (recorded), each predicted by the analytic map.

    ``rates``: optional ``(n_throws,)`` release rate per throw (rad/s; a design's schedule), else
    ``s.theta_dot`` for every throw.

    ``predict_pose(name, t_s, pos_m, quat_wxyz, label)``: the scenario context's prediction writer;
    every throw's predicted landing pose is written at the simulated settling time.

    ``throw_metrics``: also log one ``/feedsim/metrics`` sample per predicted throw (a throw the map
    cannot predict gets none), at the end of the throw's rollout once it settled (the simulated time
    its landing prediction is issued), before the next throw; nothing without a recorder:
    ``r1_m`` the simulated landing R (m: the checks' R1, where the settle test starts; nan: not
    settled), ``r1_pred_m`` the map's R1 from the state before the throw (m), ``abs_dr1_mm``
    |R1 - R1_pred| (mm; nan where the landing edges differ), ``edge1`` and ``edge1_pred`` the
    simulated (-1: not settled) and predicted landing edges, ``same_edge_fraction`` the share of
    the predicted throws so far that landed on the predicted edge.

    Returns per-throw arrays (JSON-ready lists): simulated and predicted edges and radii, jog flags,
    slip and bounce of the first impact.
    """
    from feedsim.throw.throwmap import throw_map

    dt = float(plant.model.opt.timestep)
    chunk = int(round(0.25 / dt))  # 0.25 s rollouts: short jogs settle within one or two
    e, r = int(edge0), float(r0)
    out: dict[str, list] = {
        k: []
        for k in ("edge", "r", "theta_dot", "edge1", "r1", "jog", "edge1_pred", "r1_pred", "jog_pred", "slip", "bounce")
    }
    n_pred = n_same = 0  # predicted throws so far, and those on the predicted edge (throw_metrics)
    for q in range(n_throws):
        if rates is not None:
            s = replace(s, theta_dot=float(rates[q]))
        pred = throw_map(plant.part, np.array([e]), np.array([r]), s)
        plant.place(e, r, rates=plant.release_rates(e, r, s.theta_dot))
        s0 = plant.state()[None]
        sts = []
        res = None
        for _ in range(int(4 * LONG_SETTLE_S)):
            _, st = plant.rollout(np.zeros((chunk, plant.model.nu)), return_states=True)
            sts.append(st)
            res = plant.analyse(s0, np.concatenate(sts)[None], np.array([e]))
            if res.settled[0]:
                break
        if pred.valid[0]:
            t_pred = float(s0[0, 0] + (res.t_settle_s[0] if np.isfinite(res.t_settle_s[0]) else 0.0))
            j = int(pred.edge1[0])
            pos = np.array([float(pred.r1_m[0]), 0.0, plant.h + float(plant.part.d[j])])
            psi = float(plant.part.psi_rest[e] + pred.rotation_rad[0])
            predict_pose("part", t_pred, pos, part_quat_wxyz(psi), label="landing")
            if throw_metrics:
                e1, r1 = int(res.edge1[0]), float(res.r1_m[0])
                n_pred += 1
                n_same += e1 == j
                plant.sim.metrics(
                    r1_m=r1,
                    r1_pred_m=float(pred.r1_m[0]),
                    abs_dr1_mm=abs(r1 - float(pred.r1_m[0])) * 1e3 if e1 == j else math.nan,
                    edge1=e1,
                    edge1_pred=j,
                    same_edge_fraction=n_same / n_pred,
                )
        for k, v in (
            ("edge", e),
            ("r", r),
            ("theta_dot", float(s.theta_dot)),
            ("edge1", int(res.edge1[0])),
            ("r1", float(res.r1_m[0])),
            ("jog", bool(res.jog[0])),
            ("edge1_pred", int(pred.edge1[0])),
            ("r1_pred", float(pred.r1_m[0])),
            ("jog_pred", bool(pred.jog[0])),
            ("slip", float(res.slip_m[0])),
            ("bounce", float(res.bounce_m[0])),
        ):
            out[k].append(v)
        if not res.settled[0] or not plant.part.stable[res.edge1[0]]:
            break
        e, r = int(res.edge1[0]), float(res.r1_m[0])
    return out


def make_scenario(*, name: str, part: str, n_throws: int, description: str, basin: bool = False):
    """A 1JAG scenario: the seed picks an initial (edge, R); the arm throws ``n_throws`` times.

    Used by ``scenarios/1jag_*.py`` (the scenario's physics and checks live here, beside the plant,
    because :mod:`feedsim.throw`'s pure modules may not import the plant).
    """
    from feedsim.scenario import Check, Param, Scenario, ScenarioResult
    from feedsim.throw.part import load_throw_part
    from feedsim.throw.throwmap import ThrowSettings, initial_grid, limit_set

    def run(ctx) -> ScenarioResult:
        p = ctx.params
        tp = load_throw_part(p["part"])
        s = ThrowSettings(h=p["h_m"], theta_dot=p["theta_dot"]).check()
        e_all, r_all = initial_grid(tp, s, 50)
        if basin:  # seeds 0..N-1 throw N distinct grid states in a fixed shuffled order (no repeats)
            k = int(np.random.default_rng(0).permutation(len(r_all))[ctx.seed % len(r_all)])
        else:
            k = int(ctx.rng.integers(len(r_all)))
        e0, r0 = int(e_all[k]), float(r_all[k])
        root = build_scene(tp, h=s.h, start=(r0, s.h + float(tp.d[e0]), float(tp.psi_rest[e0])))
        sim = ctx.simulate(root)
        plant = ThrowPlant(sim, part=tp, h=s.h)
        ls = limit_set(tp, s, edge0=np.array([e0]), r0=np.array([r0]))
        n_throws = int(p["throws"])
        first = 0
        if n_throws == 0:  # auto: the analytic transient (up to its first flip) plus eight cycles
            fl = np.flatnonzero(ls.trajectory.flip[:, 0])
            first = int(fl[0]) + 1 if fl.size else int(ls.throws[0])
            tpc = ls.throws_per_cycle if np.isfinite(ls.throws_per_cycle) else 30.0
            n_throws = int(min(AUTO_THROWS_MAX, first + math.ceil(8 * tpc) + 10))
        ctx.event("initial_state", f"edge {e0}, R {r0:.4f} m, {n_throws} throws", edge=e0, r_m=r0, throws=n_throws)
        out = recorded_chain(plant, ctx.predict_pose, e0, r0, s, n_throws, throw_metrics=True)
        n = len(out["edge1"])
        e1, ep = np.array(out["edge1"]), np.array(out["edge1_pred"])
        dr = np.abs(np.array(out["r1"]) - np.array(out["r1_pred"]))
        same = e1 == ep
        frac = float(np.mean(same)) if n else 0.0
        med = float(np.nanmedian(np.where(same, dr, np.nan))) if same.any() else float("nan")
        checks = [
            Check("landing_edge_agreement", 1.0, frac, ">= 0.95 of the throws", frac >= 0.95),
            Check.close("median_abs_dr1_m", 0.0, med, 0.003),
        ]
        notes = []
        metrics = {
            "throws": n,
            "same_edge_fraction": frac,
            "median_abs_dr1_m": med,
            "max_abs_dr1_m": float(np.nanmax(np.where(same, dr, np.nan))) if same.any() else float("nan"),
            "slip_max_m": float(np.nanmax(out["slip"])) if n else float("nan"),
            "bounce_max_m": float(np.nanmax(out["bounce"])) if n else float("nan"),
            "initial_edge": e0,
            "initial_r_m": r0,
        }
        for q in np.flatnonzero(~same | (dr > 0.003)):
            notes.append(
                f"throw {q}: from ({out['edge'][q]}, {out['r'][q]:.4f} m) MuJoCo landed on "
                f"({out['edge1'][q]}, {out['r1'][q]:.4f} m), the map predicted "
                f"({out['edge1_pred'][q]}, {out['r1_pred'][q]:.4f} m)"
            )
        if basin or n >= 60:
            from feedsim.throw.throwmap import find_cycle

            edges = np.array([e0] + out["edge1"])
            radii = np.array([r0] + out["r1"])
            flips = ~np.array(out["jog"])
            # the cycle from the simulated throws after the analytic transient (or the last half)
            tail = n - first if first and n - first >= 2 else max(2, n // 2)
            cyc = find_cycle(edges, radii, flips, tail=tail)
            metrics["sim_throws_per_cycle"] = cyc.throws_per_cycle
            metrics["analytic_throws_per_cycle"] = ls.throws_per_cycle
            checks.append(
                Check("cycle_edge_sequence", list(ls.cycle), list(cyc.edges), "same sequence", cyc.edges == ls.cycle)
            )
            if cyc.edges == ls.cycle:
                checks.append(Check.close("throws_per_cycle", ls.throws_per_cycle, cyc.throws_per_cycle, 1.0))
            else:
                notes.append(
                    f"no simulated cycle equal to the analytic {list(ls.cycle)} within {n} throws "
                    f"(found {list(cyc.edges)}): the transient from this initial state may be longer"
                )
        return ScenarioResult(metrics=metrics, checks=checks, notes=notes)

    from feedsim.throw.throwmap import PAPER_H_M, PAPER_THETA_DOT

    return Scenario(
        name=name,
        device="1jag",
        description=description,
        run=run,
        params=(
            Param("part", str, part, help="built-in planar part or JSON part file"),
            Param(
                "throws",
                int,
                n_throws,
                help="throws on the arm (0: the analytic transient plus 8 cycles)",
                minimum=0,
                maximum=2000,
            ),
            Param("h_m", float, PAPER_H_M, unit="m", help="arm surface offset", minimum=-0.02, maximum=0.02),
            Param("theta_dot", float, PAPER_THETA_DOT, unit="rad/s", help="release rate", minimum=0.1, maximum=5.0),
        ),
    )


def make_design_scenario():
    """``1jag-design``: the §6 throw design for (part, edge), run on the MuJoCo arm.

    The pure search (:func:`feedsim.throw.design.design_throw`, then
    :func:`~feedsim.throw.design.design_schedule` where no fixed setting works) gives the design:
    offset h and a release rate per throw.  The arm throws the seed's random initial state (a uniform
    stable edge, R uniform from R_min + 5 mm to the arm's reach) through all n throws; every throw's
    predicted landing pose (the map from the simulated state before it) is recorded beside the part.
    Checks: the part ends on the edge, >= 95 % of the throws land on the predicted edge, median
    |dR1| <= 3 mm.  Where no design exists in the bounds, the arm runs the closest fixed setting and
    the predicted share of throws ending on the edge (same initial state) is compared with the
    simulated share.
    """
    from feedsim.scenario import Check, Param, Scenario, ScenarioResult
    from feedsim.throw.design import design_schedule, design_throw, random_states
    from feedsim.throw.part import load_throw_part
    from feedsim.throw.throwmap import ThrowSettings, iterate

    def run(ctx) -> ScenarioResult:
        p = ctx.params
        tp = load_throw_part(p["part"])
        edge = tp.check_edge(int(p["edge"]))
        d = design_throw(tp, edge, n_theta_dot=int(p["search_rates"]), n_h=int(p["search_offsets"]))
        kind, rates = "fixed", None
        if d.theta_dot is not None:
            h, rates = d.h, np.full(int(d.throws), d.theta_dot)
        else:
            sch = design_schedule(tp, edge)
            if sch is not None:
                kind, h, rates = "rate_schedule", sch.schedule.h, sch.schedule.rates()
            else:
                kind, h = "none", d.closest["h"]
        seed = int(ctx.rng.integers(2**31))
        e_s, r_s = random_states(tp, h, 1.0, 1, seed)
        e0, r0 = int(e_s[0]), float(r_s[0])
        s = ThrowSettings(h=h, theta_dot=float(rates[0]) if rates is not None else d.closest["theta_dot"])
        n_throws = len(rates) if rates is not None else int(p["throws"])
        sim = ctx.simulate(build_scene(tp, h=s.h, start=(r0, s.h + float(tp.d[e0]), float(tp.psi_rest[e0]))))
        plant = ThrowPlant(sim, part=tp, h=s.h)
        ctx.event(
            "design",
            kind if kind != "none" else d.reason,
            design_kind=kind,
            h=h,
            throws=n_throws,
            theta_dot_per_throw=[] if rates is None else [float(x) for x in rates],
        )
        ctx.event("initial_state", f"edge {e0}, R {r0:.4f} m", edge=e0, r_m=r0)
        out = recorded_chain(plant, ctx.predict_pose, e0, r0, s, n_throws, rates=rates, throw_metrics=True)
        sim_edges = np.array(out["edge1"])
        e1, ep = sim_edges, np.array(out["edge1_pred"])
        dr = np.abs(np.array(out["r1"]) - np.array(out["r1_pred"]))
        same = e1 == ep
        frac = float(np.mean(same)) if len(same) else 0.0
        med = float(np.nanmedian(np.where(same, dr, np.nan))) if same.any() else float("nan")
        metrics = {
            "design_kind": kind,
            "h_m": h,
            "throws": len(sim_edges),
            "initial_edge": e0,
            "initial_r_m": r0,
            "final_edge": int(sim_edges[-1]) if len(sim_edges) else -1,
            "same_edge_fraction": frac,
            "median_abs_dr1_m": med,
        }
        notes = []
        for q in np.flatnonzero(~same | (dr > 0.003)):
            notes.append(
                f"throw {q} at {out['theta_dot'][q]:.4f} rad/s: from ({out['edge'][q]}, {out['r'][q]:.4f} m) "
                f"MuJoCo landed on ({out['edge1'][q]}, {out['r1'][q]:.4f} m), the map predicted "
                f"({out['edge1_pred'][q]}, {out['r1_pred'][q]:.4f} m)"
            )
        if kind != "none":
            final = int(sim_edges[-1]) if len(sim_edges) == n_throws else -1
            checks = [
                Check("ends_on_edge", edge, final, "equal", final == edge),
                Check("landing_edge_agreement", 1.0, frac, ">= 0.95 of the throws", frac >= 0.95),
                Check.close("median_abs_dr1_m", 0.0, med, 0.003),
            ]
        else:
            notes.insert(0, f"no design: {d.reason}; ran the closest fixed setting")
            an = iterate(tp, np.array([e0]), np.array([r0]), s, n_throws).edges[1:, 0]
            tail = max(1, n_throws // 2)
            pred_share = float(np.mean(an[-tail:] == edge))
            sim_share = float(np.mean(sim_edges[-tail:] == edge)) if len(sim_edges) >= tail else float("nan")
            metrics.update(predicted_edge_share=pred_share, simulated_edge_share=sim_share)
            checks = [Check.close("edge_share_last_half", pred_share, sim_share, 0.1)]
        return ScenarioResult(metrics=metrics, checks=checks, notes=notes)

    return Scenario(
        name="1jag-design",
        device="1jag",
        run=run,
        description="§6 throw design: a release-rate schedule (or fixed setting) for a wanted final edge, "
        "run on the MuJoCo arm",
        params=(
            Param("part", str, "1jag-triangle", help="built-in planar part or JSON part file"),
            Param("edge", int, 1, help="wanted final (stable) edge", minimum=0, maximum=64),
            Param(
                "throws", int, 60, help="throws at the closest setting when no design exists", minimum=2, maximum=2000
            ),
            Param("search_rates", int, 4, help="fixed release rates searched", minimum=2, maximum=20),
            Param("search_offsets", int, 3, help="fixed offsets searched", minimum=2, maximum=20),
        ),
    )


def sim_r_flip(part: ThrowPart, s, *, half_width_m: float = 0.004, n: int = 17, threads: int = 2) -> dict:
    """MuJoCo's R_flip per stable edge: the first R of a grid around the analytic R_flip that flips.

    Returns ``{edge: {"analytic": R_flip, "sim": R or None, "grid_step_m": step}}`` (m).
    """
    from feedsim.throw.throwmap import edge_ranges

    ranges = edge_ranges(part, s)
    plant = ThrowPlant.for_part(part, h=s.h)
    es, rs = [], []
    for i, er in ranges.items():
        es.append(np.full(n, i))
        rs.append(np.linspace(er.r_flip - half_width_m, er.r_flip + half_width_m, n))
    e, r = np.concatenate(es), np.concatenate(rs)
    res = plant.throw_batch(e, r, s.theta_dot, threads=threads)
    out = {}
    for q, i in enumerate(ranges):
        sl = slice(q * n, (q + 1) * n)
        flips = res.settled[sl] & ~res.jog[sl]
        out[int(i)] = {
            "analytic": ranges[i].r_flip,
            "sim": float(r[sl][np.argmax(flips)]) if flips.any() else None,
            "grid_step_m": 2 * half_width_m / (n - 1),
        }
    return out
