"""MuJoCo force gauge: the mean friction on parts held at rest above a vibrating plate.

The scene (built here, programmatically, with the regime :data:`feedsim.contact.upm.UPM_HELD`
so it shares the contact model of ``models/upm/``):

* ``rotor``: a body on a hinge about the world z axis through the jet centre ``C`` (the world
  origin); ``plate``: its child on two slide joints (x, y of the rotor frame) carrying a
  0.406 m square, 10 mm thick box whose top face is the plane z = 0.  The plate is driven
  kinematically: each joint has a feed-forward + stiff PD actuator whose references are
  precomputed, so the rollout runs inside MuJoCo (``mujoco.rollout``), not step by step in
  Python.  Hinge-at-C then slides makes the *spatial* velocity field exactly
  ``v(x) = R(theta) u_dot + omega (x - C)^perp`` at every world point ``x``; choosing
  ``u_dot = R(-theta) d g(t)`` reproduces eq. 4 (or a pure translation) exactly.
* one part per measurement point: a penny (19.05 mm x 1.52 mm, 2.5 g) or a poker chip
  (39 mm x 3.3 mm, 4.1 g) lying flat, rotation locked, free to move vertically, pressed onto
  the plate with a constant vertical force so that its normal load is ``normal_load_g`` times
  its weight (keeps MuJoCo's sliding contact from lifting the part, see
  :mod:`feedsim.contact.upm`; Coulomb force is per unit load, so results in ``mu N`` are
  unchanged), and held horizontally by a stiff, critically damped spring to the world on a
  1 kg carriage (``hold="spring"``, default; the carriage's inertia saturates the friction
  constraint) or not at all (``hold="rigid"``).  It touches the plate with its flat face
  (``contact="disc"``) or through a 0.5 mm spherical foot under its centre (``"point"``, the
  paper's point part, for the jet map).  Parts collide with the plate only.

Readout: each part's contact force (MuJoCo ``contact`` sensor, net force of all its contact
points with the plate) averaged over ``n_cycles`` whole periods after ``settle_s``, divided by
``mu N``; for the spring hold the spring-and-damper force is a second, independent readout
(:attr:`GaugeResult.spring_force`), equal in the mean by momentum balance.

How this relates to ``models/upm/``: the full model drives the plate with four voice coils
through its flexures; here the plate follows the commanded motion exactly, so the gauge
isolates MuJoCo's friction model (the quantity the theory predicts) from the controller's
tracking error.  Both use the same :mod:`feedsim.contact.upm` settings.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np
from dm_control import mjcf
from mujoco import rollout

from feedsim.contact import upm as contact
from feedsim.upm.discs import CHIP_LIGHT, PENNY
from feedsim.upm.jets import DEFAULT_FREQ_HZ, jet_waveforms
from feedsim.upm.plate import PLATE_HALF_SIZE_M

PLATE_HALF_THICKNESS_M = 0.005
_FOOT_RADIUS_M = 0.0005  # "point" contact: a 0.5 mm sphere under the part's centre
PLATE_MASS_KG = 0.8  # honeycomb tile; only enters the drive gains (the plate is servoed)
# Gauge parts by name: the UPM's own disc specs (a light chip; colour does not enter).
PARTS = {"penny": PENNY, "chip": CHIP_LIGHT}


@dataclass(frozen=True)
class GaugeConfig:
    """Everything that defines one gauge measurement.  SI units.

    ``amplitude_m_s`` scales the normalised velocity (the ``cos(n1 t)`` term of the
    two-sinusoid motion, or ``|d|`` of eq. 4).  ``freq_hz`` is the fundamental: normalised
    time ``tau = 2 pi freq_hz t``.  ``contact_overrides`` replaces entries of
    :data:`feedsim.contact.upm.UPM_SOLVER`'s option attributes / the contact-pair settings, for sweeps.
    """

    part: str = "penny"
    mu: float = 0.3  # coin on a smooth plate; with the 150 m g load Pi_lift ~ 1 (docs/upm-theory.md)
    hold: str = "spring"
    spring_hz: float = 1000.0  # horizontal hold (spring only): stick displacement mu N / k << plate motion
    contact: str = "disc"  # "disc": the part's flat face; "point": a 0.5 mm spherical foot at its centre
    normal_load_g: float = 150.0  # normal load (weight + press), units of m g; see docs/upm-theory.md
    carriage_mass_kg: float = 1.0  # horizontal inertia of the spring hold (armature): saturates friction
    plate_armature: float = 50.0  # plate-joint inertia (kg; kg m^2 hinge): parts barely disturb the servo
    amplitude_m_s: float = 0.2
    freq_hz: float = DEFAULT_FREQ_HZ
    settle_s: float = 0.06  # discarded start: the part's hold and contact settle
    n_cycles: int = 10  # whole periods averaged
    contact_overrides: dict = field(default_factory=dict)


@dataclass
class GaugeResult:
    """Mean friction per part, units of ``mu m g``: ``force`` (contact sensor), ``spring_force``
    (spring readout, NaN for the rigid hold), ``normal`` (mean normal / m g), ``(P, 2)`` or ``(P,)``,
    plus ``lift_fraction`` (share of steps with no contact), the plate ``tracking_error_m_s`` and the
    parts' mean velocity (the drift of a ``hold="free"`` part)."""

    force: np.ndarray
    spring_force: np.ndarray
    normal: np.ndarray
    lift_fraction: np.ndarray
    tracking_error_m_s: float
    n_steps: int
    part_velocity_m_s: np.ndarray  # (P, 2) mean part velocity (world); ~0 when held, NaN for rigid


# --------------------------------------------------------------------------- scene
def _contact_values(overrides: dict) -> dict:
    vals = {
        "solref": contact.SOLREF,
        "solimp": contact.SOLIMP,
        "solreffriction": contact.SOLREFFRICTION,
    }
    vals.update({k: v for k, v in overrides.items() if k in vals})
    return vals


def build_gauge_mjcf(points_xy: np.ndarray, config: GaugeConfig) -> mjcf.RootElement:
    """The gauge scene as an MJCF tree: one part per row of ``points_xy`` ``(P, 2)`` (m, world)."""
    if config.part not in PARTS:
        raise ValueError(f"unknown gauge part {config.part!r}; known: {sorted(PARTS)}")
    if not (config.mu > 0 and config.normal_load_g >= 1.0 and config.n_cycles >= 1 and config.spring_hz > 0):
        raise ValueError("gauge needs mu > 0, normal_load_g >= 1, n_cycles >= 1 and spring_hz > 0")
    if config.contact not in ("disc", "point"):
        raise ValueError(f"contact must be 'disc' or 'point', got {config.contact!r}")
    if config.hold not in ("spring", "rigid", "free"):
        raise ValueError(f"hold must be 'spring', 'rigid' or 'free', got {config.hold!r}")
    spec = PARTS[config.part]
    pts = np.atleast_2d(np.asarray(points_xy, dtype=float))
    root = mjcf.RootElement(model="upm_force_gauge")
    contact.UPM_HELD.apply(root)
    opt_over = {k: v for k, v in config.contact_overrides.items() if k in contact.UPM_SOLVER.option_attributes()}
    for key, value in opt_over.items():
        setattr(root.option, key, value)
    root.compiler.angle = "radian"

    rotor = root.worldbody.add("body", name="rotor")
    rotor.add("joint", name="plate_rz", type="hinge", axis=[0, 0, 1], armature=config.plate_armature)
    rotor.add("inertial", pos=[0, 0, 0], mass=1e-3, diaginertia=[1e-6, 1e-6, 1e-6])
    plate = rotor.add("body", name="plate")
    plate.add("joint", name="plate_x", type="slide", axis=[1, 0, 0], armature=config.plate_armature)
    plate.add("joint", name="plate_y", type="slide", axis=[0, 1, 0], armature=config.plate_armature)
    plate.add(
        "geom",
        name="plate",
        type="box",
        size=[PLATE_HALF_SIZE_M, PLATE_HALF_SIZE_M, PLATE_HALF_THICKNESS_M],
        pos=[0, 0, -PLATE_HALF_THICKNESS_M],
        mass=PLATE_MASS_KG,
        friction=[config.mu, 0.005, 0.0001],
        contype=1,
        conaffinity=0,
    )
    m_h = spec.mass_kg + config.carriage_mass_kg  # horizontal inertia of the held part
    k_spring = m_h * (2 * math.pi * config.spring_hz) ** 2
    c_spring = 2.0 * math.sqrt(k_spring * m_h)  # critical damping
    cv = _contact_values(config.contact_overrides)
    for i, (x, y) in enumerate(pts):
        body = root.worldbody.add("body", name=f"part{i}", pos=[x, y, spec.half_height_m])
        body.add("joint", name=f"part{i}_z", type="slide", axis=[0, 0, 1])
        if config.hold in ("spring", "free"):
            held = config.hold == "spring"
            for ax, vec in (("x", [1, 0, 0]), ("y", [0, 1, 0])):
                body.add(
                    "joint",
                    name=f"part{i}_{ax}",
                    type="slide",
                    axis=vec,
                    stiffness=k_spring if held else 0.0,
                    damping=c_spring if held else 0.0,
                    armature=config.carriage_mass_kg if held else 0.0,
                )
        if config.contact == "disc":
            body.add(
                "geom",
                name=f"part{i}",
                type="cylinder",
                size=[spec.radius_m, spec.half_height_m],
                mass=spec.mass_kg,
                friction=[config.mu, 0.005, 0.0001],
                contype=0,
                conaffinity=1,
            )
        else:  # the disc for inertia only, touching the plate through a point-like foot
            body.add(
                "geom",
                name=f"part{i}_body",
                type="cylinder",
                size=[spec.radius_m, spec.half_height_m],
                pos=[0, 0, _FOOT_RADIUS_M],
                mass=spec.mass_kg,
                contype=0,
                conaffinity=0,
            )
            body.add(
                "geom",
                name=f"part{i}",
                type="sphere",
                size=[_FOOT_RADIUS_M],
                pos=[0, 0, _FOOT_RADIUS_M - spec.half_height_m],
                mass=0.0,
                friction=[config.mu, 0.005, 0.0001],
                contype=0,
                conaffinity=1,
            )
        pair = root.contact.add(
            "pair",
            geom1=f"part{i}",
            geom2="plate",
            condim=contact.CONDIM,
            friction=[config.mu, config.mu, 0.005, 0.0001, 0.0001],
            solref=list(cv["solref"]),
            solimp=list(cv["solimp"]),
        )
        if cv["solreffriction"] is not None:
            pair.solreffriction = list(cv["solreffriction"])
        root.sensor.add(
            "contact", name=f"part{i}_contact", geom1=f"part{i}", geom2="plate", data="found force", reduce="netforce"
        )
        if config.hold in ("spring", "free"):
            for ax in ("x", "y"):
                root.sensor.add("jointpos", name=f"part{i}_{ax}_pos", joint=f"part{i}_{ax}")
                root.sensor.add("jointvel", name=f"part{i}_{ax}_vel", joint=f"part{i}_{ax}")
    for i in range(len(pts)):  # constant downward press (extra normal load) on each part
        root.actuator.add("motor", name=f"press{i}", joint=f"part{i}_z", gear=[1.0])
    for jname in ("plate_rz", "plate_x", "plate_y"):
        root.actuator.add(
            "general", name=f"drive_{jname}", joint=jname, gainprm=[1.0], biastype="affine", biasprm=[0.0, 0.0, 0.0]
        )
        root.sensor.add("jointvel", name=f"{jname}_vel", joint=jname)
    return root


def _compile(root: mjcf.RootElement) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(root.to_xml_string())


# --------------------------------------------------------------------------- references
@dataclass
class _Reference:
    """Joint references (plate_rz, plate_x, plate_y): positions, velocities ``(N+1, 3)``."""

    q: np.ndarray
    v: np.ndarray


def _reference_from_field(t_s: np.ndarray, g_xy: np.ndarray, omega: np.ndarray) -> _Reference:
    """Joint references for translation velocity ``g_xy(t)`` ``(N+1, 2)`` (world frame, of the
    material point at ``C``) and angular velocity ``omega(t)`` ``(N+1,)`` about ``C``."""
    h = np.diff(t_s)
    # positions integrate as MuJoCo's semi-implicit Euler does (q_{k+1} = q_k + h v_{k+1}), so a
    # plate on its velocity reference is also exactly on its position reference
    theta = np.concatenate([[0.0], np.cumsum(omega[1:] * h)])
    c, s = np.cos(theta), np.sin(theta)
    # slide velocities in the rotor frame: u_dot = R(-theta) g
    u_dot = np.stack([c * g_xy[:, 0] + s * g_xy[:, 1], -s * g_xy[:, 0] + c * g_xy[:, 1]], axis=1)
    u = np.concatenate([np.zeros((1, 2)), np.cumsum(u_dot[1:] * h[:, None], axis=0)])
    q = np.column_stack([theta, u])
    v = np.column_stack([omega, u_dot])
    return _Reference(q=q, v=v)


def two_sinusoid_field(
    t_s: np.ndarray,
    n1: int,
    n2: int,
    psi: float,
    b: float,
    *,
    amplitude_m_s: float,
    freq_hz: float,
    direction_xy: Sequence[float] = (1.0, 0.0),
) -> tuple[np.ndarray, np.ndarray]:
    """Translation ``A [cos(n1 tau) - b cos(n2 (tau - psi))] d`` (m/s, ``(N, 2)``) and zero rotation."""
    tau = 2.0 * math.pi * freq_hz * np.asarray(t_s)
    v = amplitude_m_s * (np.cos(n1 * tau) - b * np.cos(n2 * (tau - psi)))
    d = np.asarray(direction_xy, dtype=float)
    return v[:, None] * d[None, :], np.zeros_like(v)


def jet_field(
    t_s: np.ndarray, *, direction_xy: Sequence[float], amplitude_m_s: float, rho_m: float, freq_hz: float
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 4 about ``C`` = world origin: translation of the point ``C`` ``(N, 2)`` and ``omega`` ``(N,)``."""
    tau = 2.0 * math.pi * freq_hz * np.asarray(t_s)
    g, s = jet_waveforms(tau)
    d = np.asarray(direction_xy, dtype=float)
    return amplitude_m_s * g[:, None] * d[None, :], (2.0 * amplitude_m_s / rho_m) * s


# --------------------------------------------------------------------------- run
def _drive_gains(model: mujoco.MjModel, timestep_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal joint inertias and PD gains (bandwidth 1/(20 h), critically damped).

    Also writes the PD part into the drive actuators' bias (``-kp q - kv qdot``), so that
    ``ctrl = m a_ref + kp q_ref + kv v_ref`` makes each actuator a feed-forward + PD servo.
    """
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    dense = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, dense)
    names = ("plate_rz", "plate_x", "plate_y")
    idx = [model.joint(n).dofadr[0] for n in names]
    m_diag = dense[idx, idx]
    wc = 1.0 / (20.0 * timestep_s)
    kp, kv = m_diag * wc**2, 2.0 * m_diag * wc
    for j, n in enumerate(names):
        a = model.actuator(f"drive_{n}").id
        model.actuator_biasprm[a, :3] = [0.0, -kp[j], -kv[j]]
    return m_diag, kp, kv


def _controls(
    model: mujoco.MjModel, ref: _Reference, m_diag: np.ndarray, kp: np.ndarray, kv: np.ndarray, press_n: float
) -> np.ndarray:
    """``(N, 3)`` controls: discrete feed-forward (exact velocity increments) plus PD references.

    The implicit integrators treat the actuator's ``-kv qdot`` implicitly, i.e. the step solves
    with ``M + h kv``; the feed-forward is scaled accordingly so that a perfectly tracking plate
    stays on its reference.
    """
    h = model.opt.timestep
    acc = np.diff(ref.v, axis=0) / h
    implicit = model.opt.integrator in (mujoco.mjtIntegrator.mjINT_IMPLICIT, mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    ff = _plate_inverse_dynamics(model, ref.q[:-1], ref.v[:-1], acc)
    if implicit:
        ff = ff + h * kv * acc
    ctrl = np.zeros((len(acc), model.nu))
    drive = [model.actuator(f"drive_{n}").id for n in ("plate_rz", "plate_x", "plate_y")]
    ctrl[:, drive] = ff + kp * ref.q[:-1] + kv * ref.v[:-1]
    ctrl[:, _press_ids(model)] = -press_n
    return ctrl


def _plate_inverse_dynamics(model: mujoco.MjModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Generalised forces ``(N, 3)`` (hinge, slide x, slide y) giving the plate joints the
    acceleration ``a`` at ``(q, v)``: closed-form Lagrange equations of the hinge-then-slides chain.

    With ``u`` the slide displacement (rotor frame), ``theta`` the hinge angle, ``m`` the plate
    mass, ``I`` the z inertia of rotor + plate (+ hinge armature), ``A`` the slide armature and
    ``J`` the quarter turn ``(x, y) -> (-y, x)``::

        F_u = (m + A) u'' + m theta'' J u + 2 m theta' J u' - m theta'^2 u
        tau = m (u x u'') + 2 m (u . u') theta' + (m |u|^2 + I) theta''

    Vectorised over time; checked against MuJoCo's ``mj_rne`` in the tests
    (:func:`_plate_inverse_dynamics_rne`).  The parts' friction on the plate is left to the PD
    loop (< 1e-3 of the drive forces with the default plate armature).
    """
    plate = model.body("plate").id
    rotor = model.body("rotor").id
    m = float(model.body_mass[plate])
    dof = [model.joint(n).dofadr[0] for n in ("plate_rz", "plate_x", "plate_y")]
    inertia = float(model.body_inertia[plate][2] + model.body_inertia[rotor][2] + model.dof_armature[dof[0]])
    arm = model.dof_armature[dof[1:]]
    u, ud, udd = q[:, 1:], v[:, 1:], a[:, 1:]
    w, wd = v[:, 0], a[:, 0]

    def perp(x: np.ndarray) -> np.ndarray:
        return np.stack([-x[:, 1], x[:, 0]], axis=1)

    f_u = (m + arm) * udd + m * wd[:, None] * perp(u) + 2.0 * m * w[:, None] * perp(ud) - m * (w**2)[:, None] * u
    cross = u[:, 0] * udd[:, 1] - u[:, 1] * udd[:, 0]
    tau = m * cross + 2.0 * m * np.sum(u * ud, axis=1) * w + (m * np.sum(u * u, axis=1) + inertia) * wd
    return np.column_stack([tau, f_u])


def _plate_inverse_dynamics_rne(model: mujoco.MjModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Slow reference for :func:`_plate_inverse_dynamics`: MuJoCo's ``mj_rne`` step by step."""
    d = mujoco.MjData(model)
    names = ("plate_rz", "plate_x", "plate_y")
    qadr = [model.joint(n).qposadr[0] for n in names]
    dof = [model.joint(n).dofadr[0] for n in names]
    out = np.empty((len(q), 3))
    res = np.zeros(model.nv)
    for k in range(len(q)):
        d.qpos[qadr] = q[k]
        d.qvel[:] = 0.0
        d.qvel[dof] = v[k]
        d.qacc[:] = 0.0
        d.qacc[dof] = a[k]
        mujoco.mj_kinematics(model, d)
        mujoco.mj_comPos(model, d)
        mujoco.mj_comVel(model, d)
        mujoco.mj_rne(model, d, 1, res)
        out[k] = res[dof] + model.dof_armature[dof] * a[k]  # mj_rne leaves armature out
    return out


def _gravity(model: mujoco.MjModel) -> float:
    """``|g|`` of the model (``opt.gravity``), m/s^2."""
    return float(np.linalg.norm(model.opt.gravity))


def _press_ids(model: mujoco.MjModel) -> list[int]:
    return [a for a in range(model.nu) if model.actuator(a).name.startswith("press")]


def _initial_state(model: mujoco.MjModel, ref0_q: np.ndarray, ref0_v: np.ndarray, config: GaugeConfig) -> np.ndarray:
    """Parts settled on a still plate, then the plate given its reference velocity at t = 0."""
    d = mujoco.MjData(model)
    spec = PARTS[config.part]
    m_diag, kp, kv = _drive_gains(model, model.opt.timestep)
    dof = [model.joint(n).dofadr[0] for n in ("plate_rz", "plate_x", "plate_y")]
    qadr = [model.joint(n).qposadr[0] for n in ("plate_rz", "plate_x", "plate_y")]
    d.qpos[qadr] = ref0_q
    # static penetration of the soft contact under the part's weight, then settle
    for j in range(model.njnt):
        if model.joint(j).name.endswith("_z"):
            d.qpos[model.jnt_qposadr[j]] = -1e-7
    drive = [model.actuator(f"drive_{n}").id for n in ("plate_rz", "plate_x", "plate_y")]
    d.ctrl[drive] = kp * ref0_q
    d.ctrl[_press_ids(model)] = -(config.normal_load_g - 1.0) * spec.mass_kg * _gravity(model)
    settle_steps = int(round(0.02 / model.opt.timestep))
    mujoco.mj_step(model, d, nstep=settle_steps)
    d.time = 0.0
    d.qpos[qadr] = ref0_q
    d.qvel[dof] = ref0_v
    state = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return state


def _measure(
    model: mujoco.MjModel,
    fields: Sequence[tuple[np.ndarray, np.ndarray]],
    t_s: np.ndarray,
    config: GaugeConfig,
    period_s: float,
    n_parts: int,
) -> list[GaugeResult]:
    """Roll out one plate motion per entry of ``fields`` (in one batched ``mujoco.rollout``)."""
    h = model.opt.timestep
    m_diag, kp, kv = _drive_gains(model, h)
    refs = [_reference_from_field(t_s, g, w) for g, w in fields]
    states = np.stack([_initial_state(model, r.q[0], r.v[0], config) for r in refs])
    spec = PARTS[config.part]
    g = _gravity(model)
    press_n = (config.normal_load_g - 1.0) * spec.mass_kg * g
    ctrl = np.stack([_controls(model, r, m_diag, kp, kv, press_n) for r in refs])
    nthread = max(1, min(len(refs), os.cpu_count() or 1))
    datas = [mujoco.MjData(model) for _ in range(nthread)]
    _, sens = rollout.rollout(model, datas, states, ctrl)
    mg = config.normal_load_g * spec.mass_kg * g  # nominal normal load
    mug = config.mu * mg
    k0 = int(round(config.settle_s / h))
    n_meas = int(round(config.n_cycles * period_s / h))
    if k0 + n_meas > ctrl.shape[1]:
        raise ValueError("rollout too short for settle_s + n_cycles periods")
    win = slice(k0, k0 + n_meas)
    out = []
    m_h = spec.mass_kg + config.carriage_mass_kg
    k_spring = m_h * (2 * math.pi * config.spring_hz) ** 2
    c_spring = 2.0 * math.sqrt(k_spring * m_h)
    for b, ref in enumerate(refs):
        s = sens[b]
        force = np.empty((n_parts, 2))
        spring = np.full((n_parts, 2), np.nan)
        part_v = np.full((n_parts, 2), np.nan)
        normal = np.empty(n_parts)
        lift = np.empty(n_parts)
        for i in range(n_parts):
            adr = model.sensor(f"part{i}_contact").adr[0]
            found = s[win, adr]
            f_plate = s[win, adr + 1 : adr + 4]  # force on geom2 (the plate) from the part
            force[i] = -f_plate[:, :2].mean(axis=0) / mug
            normal[i] = -f_plate[:, 2].mean() / mg
            lift[i] = float(np.mean(found == 0))
            if config.hold in ("spring", "free"):
                for j, ax in enumerate(("x", "y")):
                    x = s[win, model.sensor(f"part{i}_{ax}_pos").adr[0]]
                    v = s[win, model.sensor(f"part{i}_{ax}_vel").adr[0]]
                    part_v[i, j] = v.mean()
                    if config.hold == "spring":
                        spring[i, j] = (k_spring * x + c_spring * v).mean() / mug
        vel = np.column_stack([s[win, model.sensor(f"{j}_vel").adr[0]] for j in ("plate_rz", "plate_x", "plate_y")])
        err = np.abs(vel[:, 1:] - ref.v[:-1][win, 1:]).max()
        out.append(GaugeResult(force, spring, normal, lift, float(err), n_meas, part_v))
    return out


def _time_grid(config: GaugeConfig, period_s: float, timestep_s: float) -> np.ndarray:
    n = int(math.ceil((config.settle_s + (config.n_cycles + 0.5) * period_s) / timestep_s))
    return np.arange(n + 1) * timestep_s


def _timestep(config: GaugeConfig) -> float:
    return float(config.contact_overrides.get("timestep", contact.TIMESTEP_S))


def measure_two_sinusoid(
    cases: Sequence[tuple[int, int, float, float]], config: GaugeConfig | None = None
) -> np.ndarray:
    """Gauge mean force (units of ``mu m g``, along the motion) for each ``(n1, n2, psi, b)``.

    One part at the plate centre, plate velocity ``A [cos(n1 tau) - b cos(n2 (tau - psi))]``
    along x.  All cases run in one batched rollout.  Returns ``(len(cases),)``.
    """
    return np.array([r.force[0, 0] for r in measure_two_sinusoid_full(cases, config)])


def measure_two_sinusoid_full(
    cases: Sequence[tuple[int, int, float, float]], config: GaugeConfig | None = None
) -> list[GaugeResult]:
    """As :func:`measure_two_sinusoid`, with every readout (:class:`GaugeResult`) per case."""
    config = config or GaugeConfig()
    period_s = 1.0 / config.freq_hz  # 2 pi in normalised time
    h = _timestep(config)
    t_s = _time_grid(config, period_s, h)
    model = _compile(build_gauge_mjcf(np.zeros((1, 2)), config))
    fields = [
        two_sinusoid_field(t_s, n1, n2, psi, b, amplitude_m_s=config.amplitude_m_s, freq_hz=config.freq_hz)
        for (n1, n2, psi, b) in cases
    ]
    return _measure(model, fields, t_s, config, period_s, 1)


def measure_jet_map(
    points_xy: np.ndarray,
    *,
    direction_xy: Sequence[float] = (0.0, 1.0),
    rho_m: float = 0.02,
    config: GaugeConfig | None = None,
) -> GaugeResult:
    """Gauge mean force ``(P, 2)`` (units of ``mu m g``) at points relative to the jet centre.

    All parts sit on one plate executing eq. 4 about ``C`` = world origin for ``n_cycles``
    closed periods (``3 / f`` s each).  Points must be at least one part diameter apart.
    """
    config = config or GaugeConfig()
    pts = np.atleast_2d(np.asarray(points_xy, dtype=float))
    spec = PARTS[config.part]
    if len(pts) > 1:
        dist = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + np.eye(len(pts))
        if dist.min() < 2.0 * spec.radius_m * 1.05:
            raise ValueError("jet-map points closer than one part diameter (the parts would touch)")
    period_s = 3.0 / config.freq_hz
    h = _timestep(config)
    cfg = replace(config, n_cycles=max(1, config.n_cycles))
    t_s = _time_grid(cfg, period_s, h)
    model = _compile(build_gauge_mjcf(pts, cfg))
    g, w = jet_field(t_s, direction_xy=direction_xy, amplitude_m_s=cfg.amplitude_m_s, rho_m=rho_m, freq_hz=cfg.freq_hz)
    return _measure(model, [(g, w)], t_s, cfg, period_s, len(pts))[0]


def free_part_config(**overrides) -> GaugeConfig:
    """Gauge settings for a *free* part under its own weight (no hold, no press), with the
    free-part contact regime :data:`feedsim.contact.upm.FREE_PART_SOLREF` and a 1 s settle."""
    base = GaugeConfig(
        hold="free",
        normal_load_g=1.0,
        settle_s=1.0,
        contact_overrides={"solref": contact.FREE_PART_SOLREF},
    )
    return replace(base, **overrides)


def measure_free_drift(cases: Sequence[tuple[int, int, float, float]], config: GaugeConfig | None = None) -> np.ndarray:
    """Mean velocity (m/s, along the motion) of a free part on the plate, per ``(n1, n2, psi, b)``.

    Compare with :func:`feedsim.upm.theory.coulomb_drift_velocity` (the same 1-D Coulomb
    physics integrated exactly) and :func:`feedsim.upm.theory.equilibrium_velocity`
    (footnote 2's constant-velocity approximation).  ``config`` defaults to
    :func:`free_part_config`; its ``hold`` must be ``"free"``.
    """
    config = config or free_part_config()
    if config.hold != "free":
        raise ValueError("measure_free_drift needs hold='free'")
    return np.array([r.part_velocity_m_s[0, 0] for r in measure_two_sinusoid_full(cases, config)])
