"""The free-disc cross-talk study: one jet pulse on free discs, MuJoCo against Coulomb references.

:func:`pulse_study` puts free discs at several radii from a jet centre, runs one jet pulse
through the voice-coil model (inside MuJoCo) and compares each disc's displacement with the
flat-disc Coulomb reference, the point-part Coulomb model and the at-rest map of eq. 2
(docs/upm.md, "Cross-talk").  :class:`StudyOptions` varies the MuJoCo settings.  ``feedsim upm
crosstalk`` prints it.

Units: metres, seconds, radians; displacements in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from feedsim.contact import coulomb
from feedsim.contact.normal_load import NormalLoadScaling
from feedsim.contact.upm import MU_PART, NORMAL_LOAD, PART_SOLREF, TIMESTEP_S
from feedsim.errors import InputError
from feedsim.upm import feedforward as fwd
from feedsim.upm import jets, parts
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant

STUDY_RADII_M = (0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12)  # pennies: from the focus to beyond 2 rho
CHIP_STUDY_RADII_M = (0.0, 0.045, 0.06, 0.08, 0.10, 0.12, 0.14)  # 39 mm chips at these angles do not touch
SETTLE_S = 0.1  # discs settle onto the plate under their load before the pulse
COAST_S = 0.05  # the plate rests this long after the pulse: the discs coast to rest (mu g: < 10 ms)
MIN_RIM_GAP_M = 5e-4  # study discs at least 0.5 mm apart rim to rim: they never touch
FEED_DIRECTION_XY = (0.0, 1.0)  # the study's jet feeds along +y from the plate centre
STUDY_ANGLES_RAD = tuple(math.radians(a) for a in (0, 40, 100, 160, 220, 280, 330))  # spread, no overlap


@dataclass(frozen=True)
class StudyOptions:
    """MuJoCo settings varied by the cross-talk study (defaults: the model's own).

    Attributes:
      load_factor: the normal-load scaling device's factor (:mod:`feedsim.contact.normal_load`; 1 = none).
      condim: part contact dimensionality (3: sliding; 4: + torsional; 6: + rolling).
      solref: part contact ``(timeconst s, damping ratio)``.
      timestep_s: integration step, s.
      cone: ``elliptic`` or ``pyramidal``.
      multiccd: multi-point convex collision (cylinder-box: 4 rim points per disc instead of 1).
      impratio, noslip_iterations: solver options; None keeps contact.py's.
    """

    load_factor: float = NORMAL_LOAD.factor
    condim: int = 3
    solref: tuple[float, float] = PART_SOLREF
    timestep_s: float = TIMESTEP_S
    cone: str = "elliptic"
    multiccd: bool = True
    impratio: float | None = None
    noslip_iterations: int | None = None


def _study_plant(kind: str, points_xy: np.ndarray, opt: StudyOptions) -> UpmPlant:
    root = parts.load_scene()
    spec = parts.DISCS[kind]
    for i, xy in enumerate(points_xy):
        parts.add_disc(root, spec, name=f"d{i}", xy_m=xy, normal_load=NormalLoadScaling(opt.load_factor))
    parts.apply_regime(root)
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
    return UpmPlant.from_root(root)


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
    (:func:`feedsim.contact.coulomb.predict_flat_disc_displacement`); ``point_m`` the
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
    if gap.min() < 2 * parts.DISCS[kind].radius_m + MIN_RIM_GAP_M:
        raise InputError(f"study discs would overlap (closest centres {gap.min():.4f} m); use other radii")
    plant = _study_plant(kind, pts, opt)
    h = plant.params.timestep_s
    plant.sim.step(int(round(SETTLE_S / h)))  # settle onto the plate
    calib = fwd.CoilCalibration.nominal(plant.params)
    traj = tr.jet_trajectory(
        center_xy=np.zeros(2),
        direction_xy=np.array(FEED_DIRECTION_XY),
        amplitude_m_s=amplitude_m_s,
        rho_m=rho_m,
        n_periods=n_periods,
        timestep_s=h,
    )
    plan = fwd.plan_feedforward(traj, plant.params, calib, act0=plant.coil_states())
    ctrl = np.vstack([plan.ctrl, np.zeros((int(round(COAST_S / h)), 4))])
    contacts = plant.data.ncon / len(pts)
    xy0 = plant.part_xy()
    z0 = plant.part_positions()[:, 2].copy()
    _, states = plant.run_coils(ctrl, return_states=True)
    hop = (plant.part_heights(states) - z0[None]).max(axis=0)
    spin = np.abs(plant.part_spins(states)).max(axis=0)
    sim = plant.part_xy() - xy0
    g = plant.gravity_m_s2()
    point = coulomb.predict_free_part_displacement(traj, xy0, mu=MU_PART, gravity_m_s2=g)
    if with_reference:
        flat, flat_spin = coulomb.predict_flat_disc_displacement(
            traj, xy0, radius_m=parts.DISCS[kind].radius_m, mu=MU_PART, gravity_m_s2=g
        )
    else:
        flat, flat_spin = np.full_like(sim, np.nan), np.full(len(sim), np.nan)
    fmap = jets.jet_force_map(xy0, center_xy=(0.0, 0.0), direction_xy=FEED_DIRECTION_XY, rho_m=rho_m)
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


def study_text(r: dict[str, Any]) -> str:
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
