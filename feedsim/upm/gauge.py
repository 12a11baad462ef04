"""MuJoCo force gauge: the mean friction on parts held at rest above a vibrating plate.

The scene is :mod:`feedsim.upm.gauge_scene` (held discs on a servoed plate, contact regime
:data:`feedsim.contact.upm.UPM_HELD`), the drive :mod:`feedsim.upm.gauge_drive`; every case of a
measurement runs in one batched :meth:`feedsim.sim.plant.Plant.rollout`.

Readout: each part's contact force (MuJoCo ``contact`` sensor, net force of all its contact
points with the plate) averaged over ``n_cycles`` whole periods after ``settle_s``, divided by
``mu N``; for the spring hold the spring-and-damper force is a second, independent readout
(:attr:`GaugeResult.spring_force`), equal in the mean by momentum balance.

How this relates to ``models/upm/``: the full model drives the plate with four voice coils
through its flexures; here the plate follows the commanded motion exactly, so the gauge
isolates MuJoCo's friction model (the quantity the theory predicts) from the controller's
tracking error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from feedsim.contact import upm as contact
from feedsim.sim.plant import Plant
from feedsim.upm import gauge_drive as drive
from feedsim.upm.gauge_drive import jet_field, two_sinusoid_field
from feedsim.upm.gauge_scene import PART_GAP_FACTOR, PARTS, GaugeConfig, build_gauge_mjcf, spring_constants

__all__ = [
    "PARTS",
    "GaugeConfig",
    "GaugeResult",
    "build_gauge_mjcf",
    "free_part_config",
    "jet_field",
    "measure_free_drift",
    "measure_jet_map",
    "measure_two_sinusoid",
    "measure_two_sinusoid_full",
    "two_sinusoid_field",
]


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


def measure(
    plant: Plant,
    fields: Sequence[tuple[np.ndarray, np.ndarray]],
    t_s: np.ndarray,
    config: GaugeConfig,
    period_s: float,
    n_parts: int,
) -> list[GaugeResult]:
    """Roll out one plate motion per entry of ``fields`` (in one batched ``mujoco.rollout``)."""
    model = plant.model
    h = model.opt.timestep
    m_diag, kp, kv = drive.drive_gains(model, h)
    refs = [drive.reference_from_field(t_s, g, w) for g, w in fields]
    states = np.stack([drive.initial_state(model, r.q[0], r.v[0], config) for r in refs])
    spec = PARTS[config.part]
    g = drive.gravity_m_s2(model)
    press_n = (config.normal_load_g - 1.0) * spec.mass_kg * g
    ctrl = np.stack([drive.controls(model, r, m_diag, kp, kv, press_n) for r in refs])
    sens = plant.rollout(ctrl, initial_states=states)
    mg = config.normal_load_g * spec.mass_kg * g  # nominal normal load
    mug = config.mu * mg
    k0 = int(round(config.settle_s / h))
    n_meas = int(round(config.n_cycles * period_s / h))
    if k0 + n_meas > ctrl.shape[1]:
        raise ValueError("rollout too short for settle_s + n_cycles periods")
    win = slice(k0, k0 + n_meas)
    out = []
    k_spring, c_spring = spring_constants(config, spec.mass_kg)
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
        vel = np.column_stack([s[win, model.sensor(f"{j}_vel").adr[0]] for j in drive.GAUGE_JOINTS])
        err = np.abs(vel[:, 1:] - ref.v[:-1][win, 1:]).max()
        out.append(GaugeResult(force, spring, normal, lift, float(err), n_meas, part_v))
    return out


def time_grid(config: GaugeConfig, period_s: float, timestep_s: float) -> np.ndarray:
    n = int(math.ceil((config.settle_s + (config.n_cycles + 0.5) * period_s) / timestep_s))
    return np.arange(n + 1) * timestep_s


def timestep_s(config: GaugeConfig) -> float:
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
    h = timestep_s(config)
    t_s = time_grid(config, period_s, h)
    plant = Plant.from_root(build_gauge_mjcf(np.zeros((1, 2)), config))
    fields = [
        two_sinusoid_field(t_s, n1, n2, psi, b, amplitude_m_s=config.amplitude_m_s, freq_hz=config.freq_hz)
        for (n1, n2, psi, b) in cases
    ]
    return measure(plant, fields, t_s, config, period_s, 1)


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
        if dist.min() < 2.0 * spec.radius_m * PART_GAP_FACTOR:
            raise ValueError("jet-map points closer than one part diameter (the parts would touch)")
    period_s = 3.0 / config.freq_hz
    h = timestep_s(config)
    cfg = replace(config, n_cycles=max(1, config.n_cycles))
    t_s = time_grid(cfg, period_s, h)
    plant = Plant.from_root(build_gauge_mjcf(pts, cfg))
    g, w = jet_field(t_s, direction_xy=direction_xy, amplitude_m_s=cfg.amplitude_m_s, rho_m=rho_m, freq_hz=cfg.freq_hz)
    return measure(plant, [(g, w)], t_s, cfg, period_s, len(pts))[0]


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
