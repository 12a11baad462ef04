"""``feedsim upm`` machine commands: coil calibration and the free-part cross-talk study.

:func:`register` adds, to the ``feedsim upm`` sub-command set of :mod:`feedsim.cli.upm`:

* ``calibrate``: the accelerometer calibration of §3 on seeded unit-to-unit coil variation;
* ``crosstalk``: one jet pulse on free discs at several radii from the jet centre, MuJoCo
  against the flat-disc Coulomb reference, the point-part Coulomb model and eq. 2
  (:func:`pulse_study`; docs/upm.md, "Cross-talk").

Units: metres, seconds, radians; displacements are reported in metres.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from feedsim.cli.output import add_json_flag, emit
from feedsim.errors import InputError
from feedsim.upm import controller as ctl
from feedsim.upm import jets, parts
from feedsim.upm import manipulation as mp
from feedsim.upm import model as um

STUDY_RADII_M = (0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12)  # pennies: from the focus to beyond 2 rho
CHIP_STUDY_RADII_M = (0.0, 0.045, 0.06, 0.08, 0.10, 0.12, 0.14)  # 39 mm chips at these angles do not touch
STUDY_ANGLES_RAD = tuple(math.radians(a) for a in (0, 40, 100, 160, 220, 280, 330))  # spread, no overlap


@dataclass(frozen=True)
class StudyOptions:
    """MuJoCo settings varied by the cross-talk study (defaults: the model's own).

    Attributes:
      load_factor: normal-load scaling of :func:`feedsim.upm.parts.add_normal_load` (1 = none).
      condim: part contact dimensionality (3: sliding; 4: + torsional; 6: + rolling).
      solref: part contact ``(timeconst s, damping ratio)``.
      timestep_s: integration step, s.
      cone: ``elliptic`` or ``pyramidal``.
      multiccd: multi-point convex collision (cylinder-box: 4 rim points per disc instead of 1).
      impratio, noslip_iterations: solver options; None keeps contact.py's.
    """

    load_factor: float = parts.NORMAL_LOAD_FACTOR
    condim: int = 3
    solref: tuple[float, float] = (5e-4, 1.5)
    timestep_s: float = 1e-4
    cone: str = "elliptic"
    multiccd: bool = True
    impratio: float | None = None
    noslip_iterations: int | None = None


def _study_plant(kind: str, points_xy: np.ndarray, opt: StudyOptions) -> um.UpmPlant:
    root = um.load_scene()
    spec = parts.DISCS[kind]
    for i, xy in enumerate(points_xy):
        parts.add_disc(root, spec, name=f"d{i}", xy_m=xy, load_factor=opt.load_factor)
    um.apply_contact(root)
    for i in range(len(points_xy)):
        g = root.find("geom", f"d{i}_collision")
        g.condim = opt.condim
        g.solref = list(opt.solref)
    root.option.timestep = opt.timestep_s
    root.option.cone = opt.cone
    if opt.impratio is not None:
        root.option.impratio = opt.impratio
    if opt.noslip_iterations is not None:
        root.option.noslip_iterations = opt.noslip_iterations
    root.option.flag.multiccd = "enable" if opt.multiccd else "disable"
    return um.UpmPlant.from_root(root)


def pulse_study(
    kind: str = "penny",
    *,
    amplitude_m_s: float = 0.15,
    rho_m: float = 0.05,
    n_periods: int = 2,
    options: StudyOptions | None = None,
    radii_m: tuple[float, ...] = STUDY_RADII_M,
    with_reference: bool = True,
) -> dict[str, Any]:
    """One jet pulse (centre at the plate centre, feeding +y) on free discs at ``radii_m``.

    Discs ``kind`` (``penny``, ``chip_light``, ``chip_dark``) sit at ``radii_m`` from the jet
    centre along :data:`STUDY_ANGLES_RAD`; they interact only through the plate (0.8 kg vs
    grams).  The plate follows the jet by the controller's feed-forward with exactly known
    coils (the tracking error is ~0.1 %, tests/upm/test_controller_tracking.py), then rests
    50 ms while the discs coast to rest.

    Returns a dict with, per disc (lists in the order of ``radii_m``): ``sim_m`` ``(2,)``
    MuJoCo displacement; ``flat_disc_m`` the flat-face Coulomb reference
    (:func:`feedsim.upm.manipulation.predict_flat_disc_displacement`); ``point_m`` the
    point-part Coulomb model; ``map`` ``|f_bar|`` of eq. 2 (units of mu m g) at the start
    point; ``hop_m`` the largest rise of the disc above its rest height; ``spin_peak_rad_s``;
    and ``contacts_per_disc`` (at rest).  Also ``crosstalk_*``: the mean displacement of the
    discs beyond ``2 rho`` over that of the focused disc, for each model.
    """
    if kind not in parts.DISCS:
        raise InputError(f"unknown disc kind {kind!r} (have: {', '.join(parts.DISCS)})")
    opt = options if options is not None else StudyOptions()
    ang = STUDY_ANGLES_RAD
    pts = np.array([[r * math.cos(ang[i % len(ang)]), r * math.sin(ang[i % len(ang)])] for i, r in enumerate(radii_m)])
    gap = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1)) + 1e9 * np.eye(len(pts))
    if gap.min() < 2 * parts.DISCS[kind].radius_m + 5e-4:
        raise InputError(f"study discs would overlap (closest centres {gap.min():.4f} m); use other radii")
    plant = _study_plant(kind, pts, opt)
    h = plant.params.timestep_s
    mujoco.mj_step(plant.model, plant.data, int(round(0.1 / h)))  # settle onto the plate
    calib = ctl.CoilCalibration.nominal(plant.params)
    traj = ctl.jet_trajectory(
        center_xy=np.zeros(2),
        direction_xy=np.array([0.0, 1.0]),
        amplitude_m_s=amplitude_m_s,
        rho_m=rho_m,
        n_periods=n_periods,
        timestep_s=h,
    )
    plan = ctl.plan_feedforward(traj, plant.params, calib, act0=plant.data.act[plant._act].copy())
    ctrl = np.vstack([plan.ctrl, np.zeros((int(round(0.05 / h)), 4))])
    contacts = plant.data.ncon / len(pts)
    xy0 = plant.part_xy()
    z0 = plant.part_positions()[:, 2].copy()
    states, _ = ctl.rollout_open_loop(plant, ctrl)
    nq = plant.model.nq
    qpos = states[:, 1 : 1 + nq]
    qvel = states[:, 1 + nq : 1 + nq + plant.model.nv]
    hop = (qpos[:, plant._part_free_q + 2] - z0[None]).max(axis=0)
    spin = np.abs(qvel[:, plant._part_free_v + 5]).max(axis=0)  # free joint: body-frame z spin
    sim = plant.part_xy() - xy0
    point = mp.predict_free_part_displacement(traj, xy0, mu=parts.MU_PART)
    if with_reference:
        flat, flat_spin = mp.predict_flat_disc_displacement(
            traj, xy0, radius_m=parts.DISCS[kind].radius_m, mu=parts.MU_PART
        )
    else:
        flat, flat_spin = np.full_like(sim, np.nan), np.full(len(sim), np.nan)
    fmap = jets.jet_force_map(xy0, center_xy=(0.0, 0.0), direction_xy=(0.0, 1.0), rho_m=rho_m)
    far = np.asarray(radii_m) > 2 * rho_m - 1e-9

    def ratio(d: np.ndarray) -> float:
        mag = np.hypot(*d.T)
        return float(mag[far].mean() / mag[0]) if far.any() and mag[0] > 0 else math.nan

    return {
        "kind": kind,
        "amplitude_m_s": amplitude_m_s,
        "rho_m": rho_m,
        "n_periods": n_periods,
        "options": opt.__dict__,
        "radii_m": list(radii_m),
        "sim_m": sim.tolist(),
        "flat_disc_m": flat.tolist(),
        "point_m": point.tolist(),
        "map": np.hypot(*fmap.T).tolist(),
        "hop_m": hop.tolist(),
        "spin_peak_rad_s": spin.tolist(),
        "flat_disc_spin_peak_rad_s": flat_spin.tolist(),
        "contacts_per_disc": contacts,
        "saturation": plan.saturation,
        "crosstalk_sim": ratio(sim),
        "crosstalk_flat_disc": ratio(flat),
        "crosstalk_point": ratio(point),
    }


def _study_text(r: dict[str, Any]) -> str:
    lines = [
        f"{r['kind']}, |d| = {r['amplitude_m_s']} m/s, rho = {r['rho_m']} m, {r['n_periods']} periods, "
        f"{r['contacts_per_disc']:.0f} contacts per disc; options {r['options']}",
        "  r (m)   sim (mm)  flat disc (mm)  point (mm)  |f_bar|   hop (mm)  spin (rad/s)",
    ]
    for i, rad in enumerate(r["radii_m"]):
        lines.append(
            f"  {rad:5.2f}  {1e3 * np.hypot(*r['sim_m'][i]):8.2f}  {1e3 * np.hypot(*r['flat_disc_m'][i]):14.2f}"
            f"  {1e3 * np.hypot(*r['point_m'][i]):10.2f}  {r['map'][i]:7.3f}  {1e3 * r['hop_m'][i]:8.3f}"
            f"  {r['spin_peak_rad_s'][i]:11.2f}"
        )
    lines.append(
        f"cross-talk (beyond 2 rho / focused): sim {r['crosstalk_sim']:.3f}, flat disc "
        f"{r['crosstalk_flat_disc']:.3f}, point {r['crosstalk_point']:.3f}"
    )
    return "\n".join(lines)


def cmd_crosstalk(args: argparse.Namespace) -> None:
    """``feedsim upm crosstalk``: :func:`pulse_study` with the given options."""
    try:
        amp = float(args.amplitude)
        load = float(args.load_factor)
        condim = int(args.condim)
    except ValueError as exc:
        raise InputError(f"bad number: {exc}") from None
    if condim not in (1, 3, 4, 6):
        raise InputError(f"--condim must be 1, 3, 4 or 6, got {condim}")
    if not (0.0 < amp <= 1.0):
        raise InputError(f"--amplitude must lie in (0, 1] m/s, got {amp}")
    if load < 1.0:
        raise InputError(f"--load-factor must be >= 1, got {load}")
    opt = StudyOptions(load_factor=load, condim=condim, multiccd=not args.no_multiccd)
    emit(pulse_study(args.part, amplitude_m_s=amp, options=opt), as_json=args.json, text=_study_text)


def cmd_calibrate(args: argparse.Namespace) -> None:
    """``feedsim upm calibrate``: fit coil gains and lags from the accelerometers (§3)."""
    try:
        seed = int(args.seed)
        spread = float(args.spread)
    except ValueError as exc:
        raise InputError(f"bad number: {exc}") from None
    if not (0.0 <= spread < 0.5):
        raise InputError(f"--spread must lie in [0, 0.5), got {spread}")
    rng = np.random.default_rng(seed)
    root = um.load_scene()
    um.apply_contact(root)
    plant = um.UpmPlant.from_root(root, part_names=[])
    gain = 1.0 + spread * rng.uniform(-1, 1, 4)
    tau = plant.params.coil_tau_s * (1.0 + spread * rng.uniform(-1, 1, 4))
    ctl.perturb_coils(plant, gain, tau)
    rep = ctl.calibrate(plant, accel_noise_m_s2=float(args.noise), rng=rng)
    emit(
        {
            "coils": list(um.COILS),
            "gain": rep.calib.gain.tolist(),
            "tau_s": rep.calib.tau_s.tolist(),
            "true_gain": gain.tolist(),
            "true_tau_s": tau.tolist(),
            "residual": rep.residual.tolist(),
            "freqs_hz": list(rep.freqs_hz),
        },
        as_json=args.json,
    )


def register(subs: argparse._SubParsersAction) -> None:
    """Add the machine sub-commands to ``feedsim upm``'s sub-parser set ``subs``."""
    p = subs.add_parser(
        "calibrate",
        help="fit the four coils' gains and lags from the corner accelerometers (paper §3)",
        description="Give the simulated coils seeded unit-to-unit variation, drive each alone with sinusoids "
        "inside MuJoCo, and fit its gain and current time constant from the two accelerometers.",
    )
    p.add_argument("--seed", default="0", metavar="S", help="seed of the coil variation and sensor noise")
    p.add_argument("--spread", default="0.15", metavar="X", help="coil gain/lag variation, +-fraction (default 0.15)")
    p.add_argument("--noise", default="0.2", metavar="A", help="accelerometer noise std, m/s^2 (default 0.2)")
    add_json_flag(p)
    p.set_defaults(func=cmd_calibrate)

    p = subs.add_parser(
        "crosstalk",
        help="one jet pulse on free discs: MuJoCo vs flat-disc Coulomb, point Coulomb and eq. 2",
        description="Free discs at 0-12 cm from a jet centre; displacement per pulse in MuJoCo beside the "
        "flat-face Coulomb integration, the point-part model and the at-rest map (docs/upm.md).",
    )
    p.add_argument("--part", default="penny", choices=sorted(parts.DISCS), help="disc kind (default penny)")
    p.add_argument("--amplitude", default="0.15", metavar="D", help="jet |d|, m/s (default 0.15)")
    p.add_argument(
        "--load-factor",
        default=str(parts.NORMAL_LOAD_FACTOR),
        metavar="L",
        help=f"normal-load scaling, 1 = none (default {parts.NORMAL_LOAD_FACTOR:g})",
    )
    p.add_argument("--condim", default="3", metavar="C", help="part contact condim: 3, 4 or 6 (default 3)")
    p.add_argument("--no-multiccd", action="store_true", help="one contact per disc instead of multi-point")
    add_json_flag(p)
    p.set_defaults(func=cmd_crosstalk)
