"""The force gauge's plate drive: joint references, closed-form inverse dynamics, servo, start state.

The plate joints (``plate_rz`` hinge about ``C``, then slides ``plate_x``, ``plate_y``) follow
precomputed references: each joint's actuator is feed-forward (the plate's exact inverse
dynamics) plus a stiff PD servo, so the rollout runs inside MuJoCo.  Choosing the slide
velocity ``u_dot = R(-theta) g(t)`` reproduces a translation ``g`` of the material point at
``C`` and a rotation ``omega`` about it exactly (eq. 4 of Reznik & Canny, or a pure
translation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from feedsim.sim.plant import STATE_SPEC
from feedsim.upm.gauge_scene import PARTS, GaugeConfig
from feedsim.upm.jets import jet_waveforms

GAUGE_JOINTS = ("plate_rz", "plate_x", "plate_y")
SERVO_BANDWIDTH_STEPS = 20.0  # PD bandwidth 1 / (20 h): stiff yet well inside the integrator's stability
SETTLE_S = 0.02  # parts settle onto the still plate under their load before the motion starts
INITIAL_SINK_M = 1e-7  # start each part this far into the plate: the soft contact's static penetration


def gravity_m_s2(model: mujoco.MjModel) -> float:
    """``|g|`` of the model (``opt.gravity``), m/s^2."""
    return float(np.linalg.norm(model.opt.gravity))


@dataclass
class Reference:
    """Joint references (plate_rz, plate_x, plate_y): positions, velocities ``(N+1, 3)``."""

    q: np.ndarray
    v: np.ndarray


def reference_from_field(t_s: np.ndarray, g_xy: np.ndarray, omega: np.ndarray) -> Reference:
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
    return Reference(q=q, v=v)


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


def drive_gains(model: mujoco.MjModel, timestep_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal joint inertias and PD gains (bandwidth 1/(20 h), critically damped).

    Also writes the PD part into the drive actuators' bias (``-kp q - kv qdot``), so that
    ``ctrl = m a_ref + kp q_ref + kv v_ref`` makes each actuator a feed-forward + PD servo.
    """
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    dense = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, dense)
    names = GAUGE_JOINTS
    idx = [model.joint(n).dofadr[0] for n in names]
    m_diag = dense[idx, idx]
    wc = 1.0 / (SERVO_BANDWIDTH_STEPS * timestep_s)
    kp, kv = m_diag * wc**2, 2.0 * m_diag * wc
    for j, n in enumerate(names):
        a = model.actuator(f"drive_{n}").id
        model.actuator_biasprm[a, :3] = [0.0, -kp[j], -kv[j]]
    return m_diag, kp, kv


def controls(
    model: mujoco.MjModel, ref: Reference, m_diag: np.ndarray, kp: np.ndarray, kv: np.ndarray, press_n: float
) -> np.ndarray:
    """``(N, 3)`` controls: discrete feed-forward (exact velocity increments) plus PD references.

    The implicit integrators treat the actuator's ``-kv qdot`` implicitly, i.e. the step solves
    with ``M + h kv``; the feed-forward is scaled accordingly so that a perfectly tracking plate
    stays on its reference.
    """
    h = model.opt.timestep
    acc = np.diff(ref.v, axis=0) / h
    implicit = model.opt.integrator in (mujoco.mjtIntegrator.mjINT_IMPLICIT, mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    ff = plate_inverse_dynamics(model, ref.q[:-1], ref.v[:-1], acc)
    if implicit:
        ff = ff + h * kv * acc
    ctrl = np.zeros((len(acc), model.nu))
    drive = [model.actuator(f"drive_{n}").id for n in GAUGE_JOINTS]
    ctrl[:, drive] = ff + kp * ref.q[:-1] + kv * ref.v[:-1]
    ctrl[:, press_ids(model)] = -press_n
    return ctrl


def plate_inverse_dynamics(model: mujoco.MjModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Generalised forces ``(N, 3)`` (hinge, slide x, slide y) giving the plate joints the
    acceleration ``a`` at ``(q, v)``: closed-form Lagrange equations of the hinge-then-slides chain.

    With ``u`` the slide displacement (rotor frame), ``theta`` the hinge angle, ``m`` the plate
    mass, ``I`` the z inertia of rotor + plate (+ hinge armature), ``A`` the slide armature and
    ``J`` the quarter turn ``(x, y) -> (-y, x)``::

        F_u = (m + A) u'' + m theta'' J u + 2 m theta' J u' - m theta'^2 u
        tau = m (u x u'') + 2 m (u . u') theta' + (m |u|^2 + I) theta''

    Vectorised over time; checked against MuJoCo's ``mj_rne`` in the tests
    (:func:`plate_inverse_dynamics_rne`).  The parts' friction on the plate is left to the PD
    loop (< 1e-3 of the drive forces with the default plate armature).
    """
    plate = model.body("plate").id
    rotor = model.body("rotor").id
    m = float(model.body_mass[plate])
    dof = [model.joint(n).dofadr[0] for n in GAUGE_JOINTS]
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


def plate_inverse_dynamics_rne(model: mujoco.MjModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Slow reference for :func:`plate_inverse_dynamics`: MuJoCo's ``mj_rne`` step by step."""
    d = mujoco.MjData(model)
    names = GAUGE_JOINTS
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


def press_ids(model: mujoco.MjModel) -> list[int]:
    return [a for a in range(model.nu) if model.actuator(a).name.startswith("press")]


def initial_state(model: mujoco.MjModel, ref0_q: np.ndarray, ref0_v: np.ndarray, config: GaugeConfig) -> np.ndarray:
    """Parts settled on a still plate, then the plate given its reference velocity at t = 0."""
    d = mujoco.MjData(model)
    spec = PARTS[config.part]
    m_diag, kp, kv = drive_gains(model, model.opt.timestep)
    dof = [model.joint(n).dofadr[0] for n in GAUGE_JOINTS]
    qadr = [model.joint(n).qposadr[0] for n in GAUGE_JOINTS]
    d.qpos[qadr] = ref0_q
    # static penetration of the soft contact under the part's weight, then settle
    for j in range(model.njnt):
        if model.joint(j).name.endswith("_z"):
            d.qpos[model.jnt_qposadr[j]] = -INITIAL_SINK_M
    drive = [model.actuator(f"drive_{n}").id for n in GAUGE_JOINTS]
    d.ctrl[drive] = kp * ref0_q
    d.ctrl[press_ids(model)] = -(config.normal_load_g - 1.0) * spec.mass_kg * gravity_m_s2(model)
    settle_steps = int(round(SETTLE_S / model.opt.timestep))
    mujoco.mj_step(model, d, nstep=settle_steps)
    d.time = 0.0
    d.qpos[qadr] = ref0_q
    d.qvel[dof] = ref0_v
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, d, state, STATE_SPEC)
    return state
