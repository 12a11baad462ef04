"""Plant side of the earlier rotations method: plate rotations run through the voice-coil model.

The method's mathematics (unit tangential fields, the ``2N x M`` matrix, least-squares durations,
condition number) is :mod:`feedsim.upm.rotations`; this module only turns a signed duration
``k_j`` about a centre ``C_j`` into a plate motion, sizes it within the coil limits and runs it.

Rotation ``j``: the plate spins about the world point ``C_j`` with the feeding waveform of
Corollary 1 in angular velocity, ``omega(t) = s omega0 g(tau)``, ``g = cos tau - cos 2 tau``,
``tau = 2 pi f t``, ``s = sgn k_j`` (``f_bar = 1/3`` of ``sgn g``: a part at rest feels
``(s / 3) mu m g`` along the CCW tangent at every radius).  Small-motion reading as for the jet
(:mod:`feedsim.upm.jets`): plate-centre velocity ``v = -omega C^perp``, yaw rate ``omega``.
One period lasts ``1 / f``; periods are chained with the controller's quintic ramps.

Units: metres, seconds, radians; world frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.contact.coulomb import predict_free_part_displacement
from feedsim.upm import feedforward as fwd
from feedsim.upm import jets
from feedsim.upm import manipulator as mp
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant


def rotation_period_s(freq_hz: float = jets.DEFAULT_FREQ_HZ) -> float:
    """Period of the rotation waveform (frequencies f and 2f), s."""
    return 1.0 / freq_hz


def rotation_trajectory(
    *,
    center_xy: np.ndarray,
    omega0_rad_s: float,
    n_periods: int,
    timestep_s: float,
    sense: float = 1.0,
    freq_hz: float = jets.DEFAULT_FREQ_HZ,
    lead_s: float = tr.DEFAULT_LEAD_S,
) -> tr.PlateTrajectory:
    """Plate trajectory of ``n_periods`` feeding rotations about ``center_xy`` (module docstring).

    ``omega0_rad_s`` scales ``g`` (peak angular speed ``2 omega0``); ``sense`` +1 feeds parts
    CCW about the centre, -1 CW.
    """
    if sense not in (1.0, -1.0):
        raise ValueError(f"sense must be +1 or -1, got {sense!r}")
    c = np.asarray(center_xy, float).reshape(2)
    c_perp = np.array([-c[1], c[0]])
    w = 2.0 * math.pi * freq_hz
    w0 = sense * omega0_rad_s

    def period(tp: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tau = w * tp
        th = w0 * (np.sin(tau) - 0.5 * np.sin(2 * tau)) / w  # zero at tau = 0 and 2 pi
        om = w0 * (np.cos(tau) - np.cos(2 * tau))
        al = w0 * w * (-np.sin(tau) + 2 * np.sin(2 * tau))
        q = np.column_stack([-th * c_perp[0], -th * c_perp[1], th])
        qd = np.column_stack([-om * c_perp[0], -om * c_perp[1], om])
        qdd = np.column_stack([-al * c_perp[0], -al * c_perp[1], al])
        return q, qd, qdd

    return tr.chain_periods(period, n_periods, rotation_period_s(freq_hz), timestep_s, lead_s=lead_s)


@dataclass
class RotationRecord:
    """One executed rotation.

    Attributes:
      t_start_s: simulated time at its start, s.
      center_xy: ``(2,)`` rotation centre, m.
      sense: +1 CCW feeding, -1 CW.
      omega0_rad_s: waveform scale used.
      n_periods: periods run.
      duration_s: simulated time it took (ramps included), s.
      xy_before, xy_after: ``(N, 2)`` true part positions before and after.
      saturation: peak ``|command| / limit``.
    """

    t_start_s: float
    center_xy: np.ndarray
    sense: float
    omega0_rad_s: float
    n_periods: int
    duration_s: float
    xy_before: np.ndarray
    xy_after: np.ndarray
    saturation: float


def feasible_omega0(
    plant: UpmPlant, calib: fwd.CoilCalibration, center_xy: np.ndarray, omega0_rad_s: float, coil_margin: float
) -> float:
    """Largest ``omega0 <= omega0_rad_s`` whose rotation about ``center_xy`` keeps the coils within
    ``coil_margin`` of their limits (the plate is linear: commands scale with ``omega0``)."""
    traj = rotation_trajectory(
        center_xy=center_xy, omega0_rad_s=omega0_rad_s, n_periods=2, timestep_s=plant.params.timestep_s
    )
    scale = fwd.max_feasible_scale(traj, plant.params, calib) * coil_margin
    return omega0_rad_s * min(1.0, scale)


def run_rotation(
    man: mp.JetManipulator, center_xy: np.ndarray, omega0_rad_s: float, n_periods: int, sense: float
) -> RotationRecord:
    """Run one rotation through the manipulator's plant and controller (inside MuJoCo), then settle.

    Uses the manipulator's pulse-start feedback (:func:`feedsim.upm.trajectory.blend_initial_error`),
    runner hook and settle time, exactly as its jets do.
    """
    plant = man.plant
    traj = rotation_trajectory(
        center_xy=center_xy,
        omega0_rad_s=omega0_rad_s,
        n_periods=n_periods,
        timestep_s=plant.params.timestep_s,
        sense=sense,
        freq_hz=man.settings.freq_hz,
    )
    t0 = float(plant.data.time)
    before = plant.part_xy()
    plan = man.plan_pulse(traj)
    man.run_controls(plan.ctrl)
    man.settle()
    return RotationRecord(
        t_start_s=t0,
        center_xy=np.asarray(center_xy, float).copy(),
        sense=sense,
        omega0_rad_s=omega0_rad_s,
        n_periods=n_periods,
        duration_s=float(plant.data.time) - t0,
        xy_before=before,
        xy_after=plant.part_xy(),
        saturation=plan.saturation,
    )


def drift_speed_per_period(
    omega0_rad_s: float,
    radius_m: float,
    mu: float,
    *,
    gravity_m_s2: float,
    n_periods: int = 3,
    timestep_s: float = 1e-4,
) -> float:
    """Coulomb (point-part) drift of a part ``radius_m`` from the centre, per rotation period, m.

    The rotations method's "drift under a unit field", measured on the free-part model for a
    short pulse of ``n_periods`` (its displacement grows with the part's own velocity, so it
    depends on the pulse length; ramps excluded from the period count).
    """
    traj = rotation_trajectory(
        center_xy=np.zeros(2), omega0_rad_s=omega0_rad_s, n_periods=n_periods, timestep_s=timestep_s
    )
    d = predict_free_part_displacement(traj, np.array([[radius_m, 0.0]]), mu=mu, gravity_m_s2=gravity_m_s2)
    return float(np.hypot(*d[0])) / n_periods


def rotation_crosstalk_measured(records: list[RotationRecord]) -> float:
    """Mean over rotations of (mean displacement of all parts but the most-moved) / (the most-moved)."""
    ratios = []
    for r in records:
        d = np.hypot(*(r.xy_after - r.xy_before).T)
        if len(d) < 2 or d.max() <= 0:
            continue
        j = int(np.argmax(d))
        ratios.append(float(np.delete(d, j).mean() / d[j]))
    return float(np.mean(ratios)) if ratios else math.nan
