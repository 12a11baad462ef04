"""Coil calibration from the corner accelerometers (Reznik & Canny §3), run inside MuJoCo.

:func:`calibrate` drives each coil with a battery of sinusoids (through the plant's one rollout
path), reads the two corner accelerometers, recovers the wrench each coil produced with the
plate model, and fits each coil's gain and time constant.  :func:`calibrate_seeded_unit` is
``feedsim upm calibrate``: a bare plate with seeded unit-to-unit coil variation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from feedsim.upm.feedforward import CoilCalibration
from feedsim.upm.plant import UpmPlant

CALIBRATION_FREQS_HZ = (10.0, 2 * 35.0 / 3, 35.0, 70.0, 120.0)  # jet's f, 2f, 2f/3 plus brackets


@dataclass(frozen=True)
class CalibrationReport:
    """Result of :func:`calibrate`.

    Attributes:
      calib: the fitted :class:`CoilCalibration`.
      freqs_hz: drive frequencies of the battery.
      response: ``(4, F)`` complex coil force per unit command, measured.
      residual: ``(4,)`` RMS misfit of the fitted coil model to ``response`` (relative).
    """

    calib: CoilCalibration
    freqs_hz: tuple[float, ...]
    response: np.ndarray
    residual: np.ndarray


def plate_acceleration_from_accelerometers(acc_xy: np.ndarray, sites_xy: np.ndarray) -> np.ndarray:
    """Plate-frame (ax, ay, alpha_z) ``(..., 3)`` from two corner accelerometers.

    ``acc_xy``: ``(..., 2, 2)`` x, y readings (m/s^2) of sensors at plate points ``sites_xy``
    ``(2, 2)`` placed symmetrically about the centre (``P2 = -P1``).  For a rigid plate
    ``a_i = a_c + alpha P_i^perp - omega^2 P_i``: the mean gives ``a_c``; the half difference,
    projected on ``P1^perp``, gives ``alpha`` (the centripetal term is along ``P1``).
    """
    p1 = np.asarray(sites_xy, float)[0]
    if not np.allclose(np.asarray(sites_xy)[1], -p1, atol=1e-9):
        raise ValueError("accelerometers must sit symmetrically about the plate centre")
    a = np.asarray(acc_xy, float)
    ac = 0.5 * (a[..., 0, :] + a[..., 1, :])
    half = 0.5 * (a[..., 0, :] - a[..., 1, :])
    perp = np.array([-p1[1], p1[0]])
    alpha = half @ perp / float(p1 @ p1)
    return np.concatenate([ac, alpha[..., None]], axis=-1)


def _lockin(signal: np.ndarray, t_s: np.ndarray, freq_hz: float) -> np.ndarray:
    """Complex amplitude ``A`` of ``Re(A exp(i w t))`` in ``signal`` ``(T, ...)`` (whole cycles)."""
    e = np.exp(-1j * 2 * math.pi * freq_hz * t_s)
    return 2 * np.tensordot(e, signal, axes=(0, 0)) / len(t_s)


def _filter_response(freq_hz: np.ndarray, gain: float, tau_s: float, h: float) -> np.ndarray:
    """Complex force per unit command of ``filterexact`` at ``freq_hz`` (force lags act one step)."""
    k = 1 - math.exp(-h / tau_s)
    z1 = np.exp(-1j * 2 * math.pi * np.asarray(freq_hz) * h)  # one-step delay
    return gain * k * z1 / (1 - (1 - k) * z1)


def calibrate(
    plant: UpmPlant,
    *,
    freqs_hz: tuple[float, ...] = CALIBRATION_FREQS_HZ,
    drive_n: float = 40.0,
    settle_s: float = 0.3,
    measure_cycles: int = 6,
    accel_noise_m_s2: float = 0.0,
    rng: np.random.Generator | None = None,
) -> CalibrationReport:
    """Fit each coil's gain and time constant from accelerometer data (§3 of the paper).

    For every coil and frequency the plate starts at home, the coil alone is driven with
    ``drive_n sin(2 pi f t)`` for ``settle_s`` plus ``measure_cycles`` whole cycles (inside
    MuJoCo; the amplitude ramps up over the first half of ``settle_s`` so the lightly damped
    flexure mode is barely excited and does not leak into the measurement), and the two
    accelerometers give the plate-frame acceleration.  Its complex
    amplitude ``A`` at ``f`` is turned into the wrench the coil produced with the plate model,
    ``W = (K + i w D - w^2 M) A / (-w^2)``, projected on the coil's allocation column, and
    divided by the command amplitude.  ``gain`` and ``tau_s`` are then fitted to those
    responses by least squares.  ``accel_noise_m_s2`` adds white sensor noise (std, m/s^2).

    The plant's state is restored to home afterwards.
    """
    p = plant.params
    h = p.timestep_s
    b = p.allocation
    sites = plant.accelerometer_sites_xy()
    mass = np.diag(p.mass_matrix)
    response = np.zeros((4, len(freqs_hz)), complex)
    for j, f in enumerate(freqs_hz):
        n_settle = int(round(settle_s * f)) / f
        t_end = n_settle + measure_cycles / f
        n = int(round(t_end / h))
        t_ctrl = np.arange(n) * h
        t = t_ctrl  # rollout's sensor row n is computed in step n's mj_forward, at time n h
        mask = t > n_settle + 1e-12
        w = 2 * math.pi * f
        for i in range(4):
            plant.reset()
            ctrl = np.zeros((n, 4))
            ramp = 0.5 - 0.5 * np.cos(np.pi * np.clip(t_ctrl / (0.5 * n_settle), 0.0, 1.0))
            ctrl[:, i] = drive_n * ramp * np.sin(w * t_ctrl)
            acc = plant.accelerometers_xy(plant.run_coils(ctrl))
            if accel_noise_m_s2 > 0:
                g = rng if rng is not None else np.random.default_rng(0)
                acc = acc + g.normal(0.0, accel_noise_m_s2, acc.shape)
            a_plate = plate_acceleration_from_accelerometers(acc[mask], sites)
            amp = _lockin(a_plate, t[mask], f)  # (3,) complex, plate frame ~ world (small yaw)
            wrench = (p.stiffness + 1j * w * p.damping - w**2 * mass) * amp / (-(w**2))
            col = b[:, i]
            # Command drive_n sin(w t) = Re(-i drive_n e^{iwt}) with t counted from the step start.
            response[i, j] = (col @ wrench) / (col @ col) / (-1j * drive_n)
    plant.reset()
    freqs = np.asarray(freqs_hz, float)
    gains, taus, resid = np.zeros(4), np.zeros(4), np.zeros(4)
    for i in range(4):

        def misfit(x: np.ndarray, i: int = i) -> np.ndarray:
            r = _filter_response(freqs, x[0], x[1], h) - response[i]
            return np.concatenate([r.real, r.imag]) / np.abs(response[i]).mean()

        sol = least_squares(misfit, x0=[1.0, float(np.median(p.coil_tau_s))], bounds=([0.05, 1e-5], [20, 0.05]))
        gains[i], taus[i] = sol.x
        resid[i] = float(np.sqrt(np.mean(sol.fun**2)))
    return CalibrationReport(CoilCalibration(gains, taus), tuple(freqs_hz), response, resid)


MAX_COIL_SPREAD = 0.45  # +-45 % unit variation: gains and lags stay well inside the fit's bounds
CALIBRATION_NOISE_M_S2 = 0.2  # accelerometer noise std of a MEMS device at this bandwidth (assumed)


def seeded_coils(rng: np.random.Generator, spread: float, nominal_tau_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Seeded unit-to-unit coil variation: ``(gain (4,), tau_s (4,))``, each ``1 +- spread`` uniform."""
    if not (0.0 <= spread <= MAX_COIL_SPREAD):
        raise ValueError(f"coil spread must lie in [0, {MAX_COIL_SPREAD}], got {spread!r}")
    gain = 1.0 + spread * rng.uniform(-1, 1, 4)
    tau = np.asarray(nominal_tau_s, float) * (1.0 + spread * rng.uniform(-1, 1, 4))
    return gain, tau


def calibrate_seeded_unit(seed: int, spread: float, accel_noise_m_s2: float) -> dict:
    """Calibrate a bare UPM whose coils got :func:`seeded_coils` variation; JSON-ready result.

    Returns ``coils``, the fitted ``gain``/``tau_s``, the ``true_gain``/``true_tau_s`` and the
    fit's ``residual`` per coil, and the battery's ``freqs_hz``.
    """
    from feedsim.upm import parts
    from feedsim.upm.plate import COILS

    rng = np.random.default_rng(seed)
    plant = UpmPlant.from_root(parts.apply_regime(parts.load_scene()), part_names=[])
    gain, tau = seeded_coils(rng, spread, plant.params.coil_tau_s)
    plant.set_true_coils(gain, tau)
    rep = calibrate(plant, accel_noise_m_s2=accel_noise_m_s2, rng=rng)
    return {
        "coils": list(COILS),
        "gain": rep.calib.gain.tolist(),
        "tau_s": rep.calib.tau_s.tolist(),
        "true_gain": gain.tolist(),
        "true_tau_s": tau.tolist(),
        "residual": rep.residual.tolist(),
        "freqs_hz": list(rep.freqs_hz),
    }
