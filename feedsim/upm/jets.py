"""The UPM "jet": a local force field from one closed rigid plate motion (Reznik & Canny, §2).

Frames and units: the world xy plane is the plate's mean plane, metres, seconds, radians.
Eq. 4 of the paper, in *normalised* time ``tau = 2 pi f t`` (``f`` = ``freq_hz``)::

    v(P, tau) = d [cos(tau) - cos(2 tau)] + (2 |d| / rho) sin(2 tau / 3) (P - C)^perp

with ``d = amplitude_m_s * direction_xy`` (the feeding direction; the translational part
peaks at ``2 |d|``), ``C = center_xy`` the jet centre, ``rho = rho_m`` the focus scale and
``(x, y)^perp = (-y, x)`` (a CCW quarter turn, so the second term is a rigid rotation about
``C`` with angular velocity ``omega_z = (2 |d| / rho) sin(2 tau / 3)`` rad/s).  The three
frequencies are f, 2f and 2f/3; the motion is closed with period ``6 pi`` in ``tau``, i.e.
``3 / f`` seconds.

The field is *spatial*: ``P`` is a point fixed in the world and ``v`` is the velocity of the
plate material that is at ``P`` at that instant (the paper's small-motion reading).  A plate
driven on slide joints about its own reference point with ``(v_ref, omega_z)`` from
:func:`plate_rigid_velocity_jet` reproduces it exactly while the plate sits at its mean pose
and up to a relative error of order (plate displacement / rho) otherwise.

The averaged force map (eq. 2) ``f_bar(P) = (mu m g / T) \\int_0^T v / |v| dt`` is returned in
units of ``mu m g``; it does not depend on ``amplitude_m_s`` or ``freq_hz`` (eq. 4 is
homogeneous in ``|d|`` and the average is over a whole period).
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_FREQ_HZ = 35.0  # the paper's f (§3): avoids the prototype's resonances
JET_PERIOD_TAU = 6.0 * math.pi  # closed period of eq. 4 in normalised time
DEFAULT_MAP_SAMPLES = 24_000  # time samples per period for jet_force_map (error ~1e-4 mu m g)


def jet_period_s(freq_hz: float = DEFAULT_FREQ_HZ) -> float:
    """Closed period of the jet motion in seconds: ``6 pi`` normalised, i.e. ``3 / freq_hz``."""
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"freq_hz must be finite and > 0, got {freq_hz!r}")
    return 3.0 / freq_hz


def _unit(direction_xy: np.ndarray | tuple[float, float]) -> np.ndarray:
    d = np.asarray(direction_xy, dtype=float).reshape(2)
    norm = float(np.hypot(d[0], d[1]))
    if not (math.isfinite(norm) and norm > 0):
        raise ValueError(f"direction_xy must be a non-zero finite 2-vector, got {d.tolist()}")
    if abs(norm - 1.0) > 1e-6:
        raise ValueError(f"direction_xy must be a unit vector, got norm {norm:.9g}")
    return d


def _check_params(amplitude_m_s: float, rho_m: float, freq_hz: float) -> None:
    if not (math.isfinite(amplitude_m_s) and amplitude_m_s >= 0):
        raise ValueError(f"amplitude_m_s must be finite and >= 0, got {amplitude_m_s!r}")
    if not (math.isfinite(rho_m) and rho_m > 0):
        raise ValueError(f"rho_m must be finite and > 0, got {rho_m!r}")
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"freq_hz must be finite and > 0, got {freq_hz!r}")


def jet_waveforms(tau: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two normalised waveforms of eq. 4 at normalised time ``tau`` (radians).

    Returns ``(g, s)`` with ``g = cos(tau) - cos(2 tau)`` (translation, along ``d``) and
    ``s = sin(2 tau / 3)`` (rotation); each has the shape of ``tau``.
    """
    tau = np.asarray(tau, dtype=float)
    return np.cos(tau) - np.cos(2.0 * tau), np.sin(2.0 * tau / 3.0)


def jet_velocity(
    points_xy: np.ndarray,
    t_s: float | np.ndarray,
    *,
    center_xy: np.ndarray | tuple[float, float],
    direction_xy: np.ndarray | tuple[float, float],
    amplitude_m_s: float,
    rho_m: float,
    freq_hz: float = DEFAULT_FREQ_HZ,
) -> np.ndarray:
    """Plate velocity of eq. 4 at world points, m/s.

    Args:
      points_xy: ``(N, 2)`` world points, metres (a single ``(2,)`` point is accepted).
      t_s: time in seconds, scalar or ``(T,)`` array.
      center_xy: jet centre ``C``, metres.
      direction_xy: unit feeding direction ``d / |d|``.
      amplitude_m_s: ``|d|``, m/s (the translation ``d [cos - cos 2]`` peaks at ``2 |d|``).
      rho_m: focus scale ``rho``, metres.
      freq_hz: the fundamental ``f``; the components run at f, 2f and 2f/3.

    Returns:
      ``(N, 2)`` for scalar ``t_s``, ``(T, N, 2)`` for an array of times.
    """
    _check_params(amplitude_m_s, rho_m, freq_hz)
    dhat = _unit(direction_xy)
    c = np.asarray(center_xy, dtype=float).reshape(2)
    p = np.atleast_2d(np.asarray(points_xy, dtype=float))
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points_xy must have shape (N, 2), got {np.shape(points_xy)}")
    t = np.asarray(t_s, dtype=float)
    scalar_t = t.ndim == 0
    tau = 2.0 * math.pi * freq_hz * np.atleast_1d(t)
    g, s = jet_waveforms(tau)  # (T,)
    rel = p - c  # (N, 2)
    perp = np.stack([-rel[:, 1], rel[:, 0]], axis=-1)  # (N, 2)
    omega = (2.0 * amplitude_m_s / rho_m) * s  # (T,) rad/s
    v = amplitude_m_s * g[:, None, None] * dhat[None, None, :] + omega[:, None, None] * perp[None, :, :]
    return v[0] if scalar_t else v


def plate_rigid_velocity_jet(
    t_s: float | np.ndarray,
    *,
    center_xy: np.ndarray | tuple[float, float],
    direction_xy: np.ndarray | tuple[float, float],
    amplitude_m_s: float,
    rho_m: float,
    freq_hz: float = DEFAULT_FREQ_HZ,
) -> tuple[np.ndarray, np.ndarray]:
    """Rigid-body decomposition of eq. 4 about the plate reference point (0, 0).

    Every point obeys ``v(P) = v_ref + omega_z (P)^perp`` with

    ``v_ref = d g(tau) - omega_z C^perp`` (the velocity of the point (0, 0)) and
    ``omega_z = (2 |d| / rho) sin(2 tau / 3)``.

    Returns:
      ``(v_ref, omega_z)``: ``(2,)`` m/s and a float rad/s for scalar ``t_s``; ``(T, 2)`` and
      ``(T,)`` for a ``(T,)`` array of times.
    """
    _check_params(amplitude_m_s, rho_m, freq_hz)
    dhat = _unit(direction_xy)
    c = np.asarray(center_xy, dtype=float).reshape(2)
    t = np.asarray(t_s, dtype=float)
    tau = 2.0 * math.pi * freq_hz * np.atleast_1d(t)
    g, s = jet_waveforms(tau)
    omega = (2.0 * amplitude_m_s / rho_m) * s
    c_perp = np.array([-c[1], c[0]])
    v_ref = amplitude_m_s * g[:, None] * dhat[None, :] - omega[:, None] * c_perp[None, :]
    if t.ndim == 0:
        return v_ref[0], float(omega[0])
    return v_ref, omega


def plate_rigid_displacement_jet(
    t_s: float | np.ndarray,
    *,
    center_xy: np.ndarray | tuple[float, float],
    direction_xy: np.ndarray | tuple[float, float],
    amplitude_m_s: float,
    rho_m: float,
    freq_hz: float = DEFAULT_FREQ_HZ,
) -> tuple[np.ndarray, np.ndarray]:
    """Zero-mean plate pose whose time derivative is :func:`plate_rigid_velocity_jet`.

    The closed-form integral of ``(v_ref, omega_z)``: translation of the reference point
    (metres) and rotation angle (radians), each with zero mean over the period ``3 / f``
    (small-motion reading, as in the paper).  Shapes as in :func:`plate_rigid_velocity_jet`.
    """
    _check_params(amplitude_m_s, rho_m, freq_hz)
    dhat = _unit(direction_xy)
    c = np.asarray(center_xy, dtype=float).reshape(2)
    t = np.asarray(t_s, dtype=float)
    w = 2.0 * math.pi * freq_hz
    tau = w * np.atleast_1d(t)
    g_int = (np.sin(tau) - 0.5 * np.sin(2.0 * tau)) / w  # integral of g dt, zero mean
    theta = (2.0 * amplitude_m_s / rho_m) * (-1.5 * np.cos(2.0 * tau / 3.0)) / w  # rad
    c_perp = np.array([-c[1], c[0]])
    x_ref = amplitude_m_s * g_int[:, None] * dhat[None, :] - theta[:, None] * c_perp[None, :]
    if t.ndim == 0:
        return x_ref[0], float(theta[0])
    return x_ref, theta


def jet_force_map(
    points_xy: np.ndarray,
    *,
    center_xy: np.ndarray | tuple[float, float],
    direction_xy: np.ndarray | tuple[float, float],
    rho_m: float,
    n_samples: int = DEFAULT_MAP_SAMPLES,
) -> np.ndarray:
    """Averaged Coulomb force of eq. 2 under the jet, ``(N, 2)`` in units of ``mu m g``.

    A part at rest at each point feels ``mu m g v / |v|``; the average over one closed period
    is taken with the midpoint rule on ``n_samples`` times (error of order ``1 / n_samples``
    where ``v`` changes sign along a line, much smaller elsewhere).  At ``C`` it equals
    ``(1/3) d/|d|`` (Corollary 1).
    """
    if n_samples < 16:
        raise ValueError(f"n_samples must be >= 16, got {n_samples}")
    p = np.atleast_2d(np.asarray(points_xy, dtype=float))
    tau = (np.arange(n_samples) + 0.5) * (JET_PERIOD_TAU / n_samples)
    t_s = tau / (2.0 * math.pi * DEFAULT_FREQ_HZ)
    out = np.empty_like(p)
    chunk = max(1, 2_000_000 // n_samples)  # bound memory to ~ 2e6 (T, N, 2) samples
    for i in range(0, len(p), chunk):
        v = jet_velocity(
            p[i : i + chunk],
            t_s,
            center_xy=center_xy,
            direction_xy=direction_xy,
            amplitude_m_s=1.0,
            rho_m=rho_m,
        )  # (T, n, 2)
        speed = np.linalg.norm(v, axis=-1, keepdims=True)
        unit = np.divide(v, speed, out=np.zeros_like(v), where=speed > 0)
        out[i : i + chunk] = unit.mean(axis=0)
    return out


def jet_focus_radius_m(rho_m: float) -> float:
    """The paper's measure of the jet's focus: the dotted circle of Fig. 2, radius ``2 rho``."""
    if not (math.isfinite(rho_m) and rho_m > 0):
        raise ValueError(f"rho_m must be finite and > 0, got {rho_m!r}")
    return 2.0 * rho_m


def jet_radial_profile(
    radii_m: np.ndarray,
    *,
    rho_m: float,
    n_angles: int = 72,
    n_samples: int = 6_000,
) -> np.ndarray:
    """Mean magnitude of the jet force over circles about ``C``, ``(R,)`` in units of ``mu m g``.

    The map is scale-free (a function of ``(P - C) / rho``) and rotates with ``d``, so this
    profile characterises every jet.
    """
    r = np.atleast_1d(np.asarray(radii_m, dtype=float))
    ang = np.arange(n_angles) * (2.0 * math.pi / n_angles)
    u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    pts = (r[:, None, None] * u[None, :, :]).reshape(-1, 2)
    f = jet_force_map(pts, center_xy=(0.0, 0.0), direction_xy=(0.0, 1.0), rho_m=rho_m, n_samples=n_samples)
    return np.linalg.norm(f, axis=-1).reshape(len(r), n_angles).mean(axis=1)


def jet_half_force_radius_m(rho_m: float, *, fraction: float = 0.5) -> float:
    """Radius (m) where :func:`jet_radial_profile` falls to ``fraction`` of its value at ``C``.

    Found by bisection on ``[0, 20 rho]``; a numerical alternative to the paper's ``2 rho``.
    """
    if not (0.0 < fraction < 1.0):
        raise ValueError(f"fraction must lie in (0, 1), got {fraction!r}")
    target = fraction / 3.0  # the force at C is mu m g / 3
    lo, hi = 0.0, 20.0 * rho_m
    if jet_radial_profile(np.array([hi]), rho_m=rho_m)[0] > target:
        raise ValueError("radial profile does not fall below the target within 20 rho")
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if jet_radial_profile(np.array([mid]), rho_m=rho_m)[0] > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
