"""Averaged-field gauge: a small part hopping on a rigid patch that carries the plate's local motion.

Checks the source paper's Appendix A law, f ∝ -grad(W^2), in full contact.  At a point p of the plate
the forced response (:mod:`feedsim.chladni.modal_field`) has the complex amplitude W(p) and slope
grad W(p); near p the plate surface is the plane

    z(x, y, t) = Re(W e^{i omega t}) + Re(W_x e^{i omega t}) (x - p_x) + Re(W_y e^{i omega t}) (y - p_y).

The gauge model is a rigid square patch (120 mm) on three joints - a vertical slide ``patch_z`` and
two small rotations about the surface point (``patch_rx`` about x: slope dz/dy = theta_x;
``patch_ry`` about y: slope dz/dx = -theta_y) - that follows that plane, and a small part resting on
it under gravity with resolved contact (friction 0.3): where the plate's acceleration exceeds g the
part hops.  The part is Appendix A's particle: a 6 mm steel ball on three slide joints (it slides
and hops but does not roll).  A 12 x 12 x 2 mm square plate was tried first: its corner impacts made
the drift anisotropic (a diagonal slope drove it within 8 degrees of its own x axis) and 50 times
larger than the ball's - a rocking effect of the part's shape, not the field law.  Over many cycles it drifts; the gauge
measures its mean velocity (least-squares slope of its position after a settling time) and
compares the direction and relative magnitude with -grad|W|^2 = -2 Re(conj(W) grad W) at p.

Drive: each joint has a stiff position servo (``position`` actuator, kp and kv) on the desired
trajectory and a feed-forward ``motor`` carrying M q''_d + kv q'_d (M the patch's joint-space inertia
at rest), so the patch follows the plate to within micrometres although the part's impacts load it.
Controls are precomputed and run inside ``mujoco.rollout`` (all points batched, no per-step Python).

Contact regime (:data:`GAUGE_HOPPING`, recorded with any measurement): 0.1 ms steps (167 per cycle
at 60 Hz), elliptic cone, Newton solver, Coulomb friction 0.3; solref (0.5 ms, 1.0) - a stiff,
critically damped normal contact.  The local slope (a few 1e-3) is far inside the friction cone, so the
ball sticks whenever it touches: it gains horizontal speed only from the small normal rebound the soft
contact still gives at a landing, directed along the tilted normal, i.e. down the slope the surface has
at the landing instant.  Which way that is depends on where in the cycle the ball lands, a property
of the bouncing ball's dynamics at the peak acceleration ratio Gamma (:mod:`feedsim.chladni.gauge_survey`,
docs/chladni-modes.md): landings above the rest position (bouncing, Gamma ~ 2.4-3.8) drift towards the
node as Appendix A says, landings below it (locking, Gamma ~ 1.4-2.2) drift away.  The touch sensor
gives the landing phases (:class:`GaugePoint` diagnostics).  Measured while choosing the part and the
contact: a square plate's corner impacts made the drift anisotropic; with an under-damped contact
(damping ratio 0.3) the drift at a point changed sign erratically with Gamma; with the ball and this
contact, friction 0.05 or 1.0, impratio 10 or half the ball's radius leave the drift unchanged.  This is
the gauge's own regime, not the averaged plate's (:mod:`feedsim.contact.chladni`), which replaces
hopping by its average.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from feedsim.chladni.modal_field import ForcedResponse
from feedsim.contact.regime import ContactClass, Regime, SolverRegime
from feedsim.sim.plant import STATE_SPEC, Plant

GAUGE_HOPPING = Regime(
    name="chladni-gauge-hopping",
    solver=SolverRegime(
        timestep_s=1e-4, integrator="implicitfast", cone="elliptic", solver="Newton", iterations=50, tolerance=1e-10
    ),
    contacts=(
        ContactClass(
            dclass=None,
            solref=(5e-4, 1.0),
            solimp=(0.95, 0.99, 1e-4, 0.5, 2.0),
            condim=3,
            friction=(0.3, 0.005, 0.0001),
        ),
    ),
    description="averaged-field gauge: resolved hopping contact of a small part on a rigid patch "
    "(stiff critically damped normal contact, Coulomb friction 0.3)",
)

PATCH_HALF_M = 0.06
PART_RADIUS_M = 0.003  # the "particle": a 6 mm steel ball that slides but cannot turn (Appendix A)
PART_DENSITY_KG_M3 = 7800.0
PATCH_MASS_KG = 20.0
SERVO_HZ = 400.0  # position-servo bandwidth of the patch joints (> 6 x the drive frequency)

_XML = """
<mujoco model="chladni_gauge">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <geom rgba="0.7 0.7 0.75 1"/>
  </default>
  <worldbody>
    <light name="key" pos="0 0 1" dir="0 0 -1"/>
    <body name="patch" gravcomp="1">
      <joint name="patch_z" type="slide" axis="0 0 1"/>
      <joint name="patch_rx" type="hinge" axis="1 0 0"/>
      <joint name="patch_ry" type="hinge" axis="0 1 0"/>
      <geom name="patch_geom" type="box" size="{ph} {ph} 0.005" pos="0 0 -0.005" mass="{pm}"/>
    </body>
    <body name="part" pos="0 0 {pz}">
      <joint name="part_x" type="slide" axis="1 0 0"/>
      <joint name="part_y" type="slide" axis="0 1 0"/>
      <joint name="part_z" type="slide" axis="0 0 1"/>
      <geom name="part_geom" type="sphere" size="{r}" density="{rho}" rgba="0.85 0.35 0.2 1"/>
      <site name="part_touch" type="sphere" size="{rs}" rgba="0 0 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <position name="servo_z" joint="patch_z" kp="{kpz}" kv="{kvz}"/>
    <position name="servo_rx" joint="patch_rx" kp="{kpr}" kv="{kvr}"/>
    <position name="servo_ry" joint="patch_ry" kp="{kpr}" kv="{kvr}"/>
    <motor name="ff_z" joint="patch_z"/>
    <motor name="ff_rx" joint="patch_rx"/>
    <motor name="ff_ry" joint="patch_ry"/>
  </actuator>
  <sensor>
    <framepos name="part_pos" objtype="body" objname="part"/>
    <jointpos name="patch_z_pos" joint="patch_z"/>
    <touch name="part_normal" site="part_touch"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0 0 0  0 0 {pz}"/>
  </keyframe>
</mujoco>
"""


def gauge_xml(part_radius_m: float = PART_RADIUS_M) -> str:
    """The gauge's MJCF (servo gains from the patch inertia and :data:`SERVO_HZ`)."""
    ws = 2 * math.pi * SERVO_HZ
    ph = PATCH_HALF_M
    i_rot = PATCH_MASS_KG * ((2 * ph) ** 2 + 0.01**2) / 12 + PATCH_MASS_KG * 0.005**2
    return _XML.format(
        ph=ph,
        pm=PATCH_MASS_KG,
        pz=part_radius_m + 1e-6,
        r=part_radius_m,
        rs=1.2 * part_radius_m,
        rho=PART_DENSITY_KG_M3,
        kpz=PATCH_MASS_KG * ws**2,
        kvz=2 * PATCH_MASS_KG * ws,
        kpr=i_rot * ws**2,
        kvr=2 * i_rot * ws,
    )


class GaugePlant(Plant):
    """The gauge model as a :class:`Plant` with named accessors; build with :meth:`build`."""

    @classmethod
    def build(cls, regime: Regime | None = None, part_radius_m: float = PART_RADIUS_M) -> GaugePlant:
        from dm_control import mjcf

        root = mjcf.from_xml_string(gauge_xml(part_radius_m))
        (regime or GAUGE_HOPPING).apply(root)
        plant = cls.from_root(root)
        plant.part_radius_m = part_radius_m
        return plant

    def part_xy(self) -> np.ndarray:
        """Planar position (2,) m of the part's centre."""
        return self.body("part").xpos[:2].copy()

    def patch_height(self) -> float:
        """Patch surface height at its centre (m)."""
        return float(self.joint("patch_z").qpos[0])


@dataclass(frozen=True)
class GaugePoint:
    """One gauge measurement at plate point ``point`` (m).

    ``predicted`` (2,) is -grad|W|^2 (m) there, ``measured`` (2,) the part's mean velocity (m/s);
    ``angle_error_rad`` the angle between them; ``gamma`` the peak acceleration over g at the point;
    ``tracking_error_m`` the largest deviation of the patch height from the prescribed one.

    Hop diagnostics (over the fitted window): ``flight_fraction`` the fraction of steps without
    contact force; ``landings_per_cycle`` the landings (first contact after >= 1 ms of flight) per
    drive cycle; ``landing_height`` the mean surface height at the landings over the local
    amplitude, <cos psi> with z = |W| cos psi (> 0: the part lands while the surface is above its
    rest position, Appendix A's assumption); ``landing_rise`` the mean of -sin psi at the landings
    (> 0: the surface is rising); ``landing_spread_rad`` the circular standard deviation of the
    landing phases (small: a periodic hop, one landing per cycle at a fixed phase);
    ``phase_law`` (2,) the direction -(Re(u grad W) <cos psi> - Im(u grad W) <sin psi>), u = conj(W)/|W|:
    the slope -grad w at the measured landing phases, along which the landing impulse's normal
    rebound pushes the part (NaN without landings).
    """

    point: tuple[float, float]
    amplitude_m: float
    slope: float
    gamma: float
    predicted: np.ndarray
    measured: np.ndarray
    angle_error_rad: float
    hops: bool
    tracking_error_m: float
    flight_fraction: float = 0.0
    landings_per_cycle: float = 0.0
    landing_height: float = float("nan")
    landing_rise: float = float("nan")
    landing_spread_rad: float = float("nan")
    phase_law: np.ndarray | None = None

    @property
    def speed_ratio(self) -> float:
        """|measured| / |predicted|: drift speed (m/s) per unit |grad|W|^2| (m), i.e. 1/s."""
        return float(np.linalg.norm(self.measured) / np.linalg.norm(self.predicted))

    @property
    def phase_law_error_rad(self) -> float:
        """Angle between the measured drift and :attr:`phase_law` (NaN without landings)."""
        return _angle(self.measured, self.phase_law) if self.phase_law is not None else float("nan")


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if not (na > 0 and nb > 0) or not np.isfinite(na * nb):
        return float("nan")
    return float(math.acos(max(-1.0, min(1.0, float(np.dot(a, b)) / (na * nb)))))


def _signals(w: complex, wx: complex, wy: complex, omega: float, t: np.ndarray):
    e = np.exp(1j * omega * t)
    q = np.stack([np.real(w * e), np.real(wy * e), -np.real(wx * e)], axis=-1)  # z, theta_x, theta_y
    qd = np.stack([np.real(1j * omega * w * e), np.real(1j * omega * wy * e), -np.real(1j * omega * wx * e)], -1)
    qdd = -(omega**2) * q
    return q, qd, qdd


def measure(
    response: ForcedResponse,
    points: np.ndarray,
    *,
    scale: float = 1.0,
    duration_s: float = 3.0,
    settle_s: float = 0.5,
    plant: GaugePlant | None = None,
    standing: bool = False,
) -> list[GaugePoint]:
    """Run the gauge at ``points`` ``(n, 2)`` (m) of ``response`` (amplitudes times ``scale``), batched.

    ``standing``: drive the patch with the response's standing-wave part only, Re(W e^{-i phi}) and
    its slope at the principal phase phi (the real mode-like shape that Appendix A's string model
    assumes); otherwise with the full complex W and grad W, whose quadrature part (a travelling-wave
    component from damping) also transports the part (docs/chladni-modes.md).

    Returns one :class:`GaugePoint` per point.  ``duration_s`` of simulated vibration per point; the
    mean velocity is fitted over ``[settle_s, duration_s]``.
    """
    pts = np.asarray(points, float).reshape(-1, 2)
    w, wx, wy = response.amplitude_and_gradient(pts)
    if standing:
        rot = np.exp(-1j * response.principal_phase())
        w, wx, wy = (np.real(a * rot) + 0j for a in (w, wx, wy))
    return measure_local(
        w * scale,
        wx * scale,
        wy * scale,
        response.freq_hz,
        points=pts,
        duration_s=duration_s,
        settle_s=settle_s,
        plant=plant,
    )


MIN_FLIGHT_S = 1e-3  # a landing counts after at least this long without contact (the stiff contact
# chatters for a few steps at the bottom of the cycle without leaving the surface)


def _hop_diagnostics(normal: np.ndarray, t: np.ndarray, w: complex, omega: float, weight: float, dt: float):
    """(flight fraction, landings per cycle, <cos psi>, <-sin psi>, circular sd) from the normal force."""
    contact = normal > 1e-3 * weight
    flight = 1.0 - float(contact.mean())
    starts = np.flatnonzero(contact[1:] & ~contact[:-1]) + 1
    ends_before = np.flatnonzero(~contact[1:] & contact[:-1]) + 1  # first step of each flight
    min_steps = int(round(MIN_FLIGHT_S / dt))
    landings = []
    for k in starts:
        prior = ends_before[ends_before < k]
        if len(prior) and k - prior[-1] >= min_steps:
            landings.append(k)
    ncyc = (t[-1] - t[0]) * omega / (2 * math.pi)
    if not landings:
        return flight, 0.0, float("nan"), float("nan"), float("nan")
    psi = omega * t[np.array(landings)] + np.angle(w)  # z = Re(W e^{i omega t}) = |W| cos(psi)
    e = np.exp(1j * psi)
    r = float(np.abs(e.mean()))
    spread = float(math.sqrt(-2.0 * math.log(max(r, 1e-12))))
    return flight, len(landings) / ncyc, float(np.cos(psi).mean()), float(-np.sin(psi).mean()), spread


def measure_local(
    w: np.ndarray,
    wx: np.ndarray,
    wy: np.ndarray,
    freq_hz: float,
    *,
    points: np.ndarray | None = None,
    duration_s: float = 3.0,
    settle_s: float = 0.5,
    plant: GaugePlant | None = None,
) -> list[GaugePoint]:
    """The gauge driven with given complex amplitudes ``w`` (m) and slopes ``wx``, ``wy`` ``(n,)`` at
    ``freq_hz``, batched in one ``mujoco.rollout`` call (``points`` only labels the results)."""
    plant = plant or GaugePlant.build()
    m = plant.model
    w, wx, wy = (np.atleast_1d(np.asarray(a, complex)) for a in (w, wx, wy))
    pts = np.zeros((len(w), 2)) if points is None else np.asarray(points, float).reshape(-1, 2)
    omega = 2 * math.pi * freq_hz
    dt = m.opt.timestep
    nstep = int(round(duration_s / dt))
    t = np.arange(1, nstep + 1) * dt  # control of step k acts over (t_k - dt, t_k]; use its end point
    mujoco.mj_resetDataKeyframe(m, plant.data, 0)
    mujoco.mj_forward(m, plant.data)
    mfull = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, plant.data, mfull)
    mpp = mfull[:3, :3]
    kv = np.array([m.actuator(n).biasprm[2] for n in ("servo_z", "servo_rx", "servo_ry")]) * -1.0
    states, ctrls, z_des = [], [], []
    radius = getattr(plant, "part_radius_m", PART_RADIUS_M)
    part_z0 = radius + 1e-6
    weight = float(m.body("part").mass[0]) * 9.81
    for i in range(len(pts)):
        q, qd, qdd = _signals(w[i], wx[i], wy[i], omega, t)
        q0, qd0, _ = _signals(w[i], wx[i], wy[i], omega, np.zeros(1))
        ff = qdd @ mpp.T + kv * qd
        ctrls.append(np.hstack([q, ff]))
        z_des.append(q[:, 0])
        d = plant.data
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qpos[:3] = q0[0]
        d.qvel[:3] = qd0[0]
        d.qpos[3:6] = [0.0, 0.0, q0[0, 0] + part_z0]
        d.qvel[3:6] = [0.0, 0.0, qd0[0, 0]]
        s = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
        mujoco.mj_getState(m, d, s, STATE_SPEC)
        states.append(s)
    sens = plant.rollout(np.stack(ctrls), initial_states=np.stack(states))
    sl = plant.sensor_slice("part_pos")
    sl_z = plant.sensor_slice("patch_z_pos")
    sl_n = plant.sensor_slice("part_normal")
    keep = t >= settle_s
    tt = t[keep]
    a = np.vstack([tt - tt.mean(), np.ones_like(tt)]).T
    out = []
    for i in range(len(pts)):
        xy = sens[i, keep, sl][:, :2]
        vel = np.linalg.lstsq(a, xy - xy.mean(axis=0), rcond=None)[0][0]
        pred = -2.0 * np.array([np.real(np.conj(w[i]) * wx[i]), np.real(np.conj(w[i]) * wy[i])])
        gamma = float(np.abs(w[i]) * omega**2 / 9.81)
        z_part = sens[i, keep, sl][:, 2]
        z_patch = sens[i, keep, sl_z][:, 0]
        hops = bool(np.max(z_part - z_patch - radius) > 1e-5)
        flight, lpc, height, rise, spread = _hop_diagnostics(sens[i, keep, sl_n][:, 0], tt, w[i], omega, weight, dt)
        u = np.conj(w[i]) / max(abs(w[i]), 1e-300)
        g_in = np.array([np.real(u * wx[i]), np.real(u * wy[i])])
        g_quad = np.array([np.imag(u * wx[i]), np.imag(u * wy[i])])
        phase_law = -(g_in * height + g_quad * rise) if np.isfinite(height) else None  # -Re(grad W e^{i psi})
        out.append(
            GaugePoint(
                point=(float(pts[i, 0]), float(pts[i, 1])),
                amplitude_m=float(np.abs(w[i])),
                slope=float(np.hypot(np.abs(wx[i]), np.abs(wy[i]))),
                gamma=gamma,
                predicted=pred,
                measured=vel,
                angle_error_rad=_angle(vel, pred),
                hops=hops,
                tracking_error_m=float(np.max(np.abs(sens[i, :, sl_z][:, 0] - z_des[i]))),
                flight_fraction=flight,
                landings_per_cycle=lpc,
                landing_height=height,
                landing_rise=rise,
                landing_spread_rad=spread,
                phase_law=phase_law,
            )
        )
    return out
