"""Coulomb predictions of applied jets, and cross-talk measures (pure numpy, no MuJoCo).

:class:`JetRecord` is what the manipulator logs per jet; :func:`prediction_checks` replays each
record's plate motion through the flat-disc (or point-part) Coulomb model of
:mod:`feedsim.contact.coulomb` and compares the focused part's displacement and the cross-talk
with what MuJoCo gave.  Frames and units: world xy, metres, seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feedsim.contact.coulomb import predict_flat_disc_displacement, predict_free_part_displacement
from feedsim.upm import jets
from feedsim.upm import trajectory as tr

# Flat-disc model as used for the scenario checks: 3 rings x 8 sectors = 24 cells on 2e-5 s
# steps, within 0.03 mm of the 96-cell default on a 6-period pulse; the slip band keeps
# mu g step / band = 0.1 (explicit Euler stable).
CHECK_STEP_S = 2e-5
CHECK_SLIP_BAND_M_S = 6e-4
CHECK_RINGS, CHECK_SECTORS = 3, 8


@dataclass
class JetRecord:
    """One applied jet.

    Attributes:
      t_start_s: simulated time at the pulse start.
      part: index of the focused part.
      center_xy: jet centre (the part's tracked position), m.
      direction_xy: unit feeding direction.
      amplitude_m_s: ``|d|`` used.
      n_periods: number of jet periods.
      duration_s: pulse plus settle time, s.
      xy_before, xy_after: ``(N, 2)`` true part positions before the pulse and after the settle.
      v_before: ``(N, 2)`` true part velocities at the pulse start, m/s (non-zero when pulses
        follow each other without a settle gap: the previous focused part is still coasting).
      saturation: peak ``|command| / limit`` of the pulse.
    """

    t_start_s: float
    part: int
    center_xy: np.ndarray
    direction_xy: np.ndarray
    amplitude_m_s: float
    n_periods: int
    duration_s: float
    xy_before: np.ndarray
    xy_after: np.ndarray
    saturation: float
    v_before: np.ndarray | None = None


def at_rest_force(record: JetRecord, rho_m: float) -> np.ndarray:
    """``(N, 2)`` averaged force of eq. 2 (units of mu m g) at every part's pre-jet position."""
    return jets.jet_force_map(
        record.xy_before, center_xy=record.center_xy, direction_xy=record.direction_xy, rho_m=rho_m
    )


def crosstalk_ratio(records: list[JetRecord]) -> float:
    """Mean displacement of the parts *not* focused by each jet over that of the focused part."""
    focused, others = [], []
    for r in records:
        d = np.hypot(*(r.xy_after - r.xy_before).T)
        focused.append(d[r.part])
        others.extend(np.delete(d, r.part).tolist())
    if not focused or not others or np.mean(focused) == 0:
        return math.nan
    return float(np.mean(others) / np.mean(focused))


def prediction_checks(
    records: list[JetRecord],
    rho_m: float,
    mu: float,
    timestep_s: float,
    freq_hz: float,
    *,
    radius_m: float | None = None,
    coast_s: float = 0.05,
    gravity_m_s2: float,
):
    """Coulomb predictions for ``records``: (focused along-displacement, crosstalk ratio) pairs.

    Returns ``(pred_along_m, sim_along_m, pred_crosstalk, sim_crosstalk)``: the mean displacement
    of the focused part along the jet direction, predicted and simulated, and the ratio of the
    other parts' mean displacement to the focused part's, predicted and simulated.  The
    prediction is the flat-disc Coulomb model (:func:`predict_flat_disc_displacement`, 24 cells,
    2e-5 s steps: within 0.03 mm of the 96-cell default on a 6-period pulse) for discs of ``radius_m``, else the
    point-part model.  ``coast_s``: how long the records' parts coasted on the resting plate
    before ``xy_after`` was taken (the manipulator's ``gap_s``).  Part-part collisions are not
    predicted.  The models start from each record's measured part velocities.
    """
    pa, sa, po, so = [], [], [], []
    for r in records:
        traj = tr.jet_trajectory(
            center_xy=r.center_xy,
            direction_xy=r.direction_xy,
            amplitude_m_s=r.amplitude_m_s,
            rho_m=rho_m,
            n_periods=r.n_periods,
            timestep_s=timestep_s,
            freq_hz=freq_hz,
        )
        if radius_m is None:
            pred = predict_free_part_displacement(
                traj, r.xy_before, mu=mu, gravity_m_s2=gravity_m_s2, coast_s=coast_s, v0_xy=r.v_before
            )
        else:
            pred, _ = predict_flat_disc_displacement(
                traj,
                r.xy_before,
                radius_m=radius_m,
                mu=mu,
                gravity_m_s2=gravity_m_s2,
                coast_s=coast_s,
                step_s=CHECK_STEP_S,
                slip_band_m_s=CHECK_SLIP_BAND_M_S,
                n_rings=CHECK_RINGS,
                n_sectors=CHECK_SECTORS,
                v0_xy=r.v_before,
            )
        sim = r.xy_after - r.xy_before
        pa.append(float(pred[r.part] @ r.direction_xy))
        sa.append(float(sim[r.part] @ r.direction_xy))
        others = [j for j in range(len(pred)) if j != r.part]
        if others:
            po.extend(np.hypot(*pred[others].T).tolist())
            so.extend(np.hypot(*sim[others].T).tolist())
    pa_m, sa_m = float(np.mean(pa)), float(np.mean(sa))
    pc = float(np.mean(po) / pa_m) if po and pa_m > 0 else math.nan
    sc = float(np.mean(so) / sa_m) if so and sa_m > 0 else math.nan
    return pa_m, sa_m, pc, sc
