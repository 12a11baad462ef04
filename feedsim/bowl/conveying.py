"""Vibratory conveying of a point part on a track vibrating along an inclined line.

The classic analysis (Boothroyd, *Automatic Assembly*, ch. 3; Boothroyd, Poli & Murch 1982; the
motion forms and their transitions as in Gaberson, ASME 1972): the track, inclined at ``slope``
theta to the horizontal, moves along a straight line at ``angle`` psi above the track surface
with displacement s(t) = -(A / omega^2) sin(omega t), i.e. acceleration A sin(omega t) along the
line.  In the track frame (u up the track, n normal) the track's acceleration is
(A cos psi, A sin psi) sin(omega t) and gravity (-g sin theta, -g cos theta).  A point part of
Coulomb friction mu (static = kinetic) on it:

* stays in contact while the normal load per unit mass  N = g cos theta + A sin psi sin(omega t) >= 0;
* sticks while |g sin theta + A cos psi sin(omega t)| <= mu N, else slides;
* flies when N < 0, and lands with a perfectly plastic normal impact; the tangential impulse is
  Coulomb-bounded (mu times the normal impulse, ``impact="coulomb"``, the default) or zero
  (``impact="smooth"``, Boothroyd's assumption that the part keeps its tangential velocity).

Regime boundaries (closed forms, in units of g):
    forward sliding   A_f = (sin theta + mu cos theta) / (cos psi + mu sin psi)
    backward sliding  A_b = (mu cos theta - sin theta) / (cos psi - mu sin psi)   (if cos psi > mu sin psi)
    hopping           A_n = cos theta / sin psi
Below min(A_f, A_b, A_n) the part sticks to the track.

The periodic steady state (mean conveying speed, jump and slide distances) is the reference
numerical integration :func:`steady_state`: semi-implicit Euler at ``steps_per_cycle`` steps per
period, vectorised over any number of drive settings, run until the per-cycle speed repeats.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

G = 9.81  # m/s^2; the contract's unit of accel-g


def thresholds_g(angle_rad, slope_rad, mu) -> dict[str, np.ndarray]:
    """Regime boundaries in units of g (arrays broadcast from the inputs; inf where never reached).

    Returns:
        ``forward_slide``, ``backward_slide``, ``hop``: the track acceleration amplitudes at which
        forward sliding, backward sliding and hopping begin.
    """
    psi, th, mu = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (angle_rad, slope_rad, mu)))
    with np.errstate(divide="ignore", invalid="ignore"):
        den_f = np.cos(psi) + mu * np.sin(psi)
        # clamped at 0: downhill steeper than atan(mu) the part slides forward with no drive at all
        fwd = np.where(den_f > 0, np.maximum((np.sin(th) + mu * np.cos(th)) / den_f, 0.0), np.inf)
        den_b = np.cos(psi) - mu * np.sin(psi)
        num_b = mu * np.cos(th) - np.sin(th)
        bwd = np.where(den_b > 0, np.where(num_b > 0, num_b / den_b, 0.0), np.inf)
        hop = np.where(np.sin(psi) > 0, np.cos(th) / np.sin(psi), np.inf)
    return {"forward_slide": fwd, "backward_slide": bwd, "hop": hop}


@dataclass(frozen=True)
class ConveyResult:
    """Steady state of the point-mass model, arrays of the broadcast input shape.

    Attributes:
        motion: ``stick``, ``slide``, ``hop``, ``runaway`` (no steady state: the slope is steeper
            than the friction angle, |tan theta| > mu, and the part slides away down it whatever the
            drive) or ``free`` (mu = 0 on a level track: no tangential force, the drive does not convey
            the part) (object array of str).
        form: finer motion form (Gaberson's classes): ``stick``, ``forward-slide``,
            ``backward-slide``, ``forward-backward-slide``, ``hop`` (flight, then no sliding),
            ``hop-slide`` (flight and sliding in contact); ``runaway-downhill`` or ``frictionless``.
        speed_m_s: mean conveying speed relative to the track, up the track positive, m/s (NaN for
            ``runaway`` and ``free``: no steady speed exists).
        jump_m: d_j, the part's displacement relative to the track during one flight, m (0 if no flight;
            NaN for ``runaway`` and ``free``).
        slide_m: d_s, the forward slide relative to the track while in contact per cycle, m (NaN likewise).
        back_slide_m: backward slide in contact per cycle, m (>= 0; NaN likewise).
        flight_fraction: fraction of the time in flight (NaN for ``runaway`` and ``free``: not integrated).
        converged: the last two measurement windows' speeds agree to 1e-3 relative (or 1e-6 m/s);
            False for ``runaway`` and ``free``.
        window_cycles: the measurement window, periods: long enough to hold a whole flight (a flight
            can last several periods at high frequency), so every statistic is a mean over whole flights.
        cycles_run: periods integrated from rest (relative to the track, drive phase 0) until the stop
            (two windows agreeing, or ``max_cycles`` windows): how long the transient lasts.
        disp_min_m, disp_max_m, disp_end_m: the part's displacement relative to the track from its
            start over those ``cycles_run`` periods: lowest, highest, last, m (0 for ``runaway`` and
            ``free``).  The start-up transient can run backwards before the steady advance (at 50 g,
            30 Hz, psi 20 degrees 0.57 m; 4.3 m with frictionless landings): a finite track is sized from these.
    """

    motion: np.ndarray
    form: np.ndarray
    speed_m_s: np.ndarray
    jump_m: np.ndarray
    slide_m: np.ndarray
    back_slide_m: np.ndarray
    flight_fraction: np.ndarray
    converged: np.ndarray
    window_cycles: int = 1
    cycles_run: int = 0
    disp_min_m: np.ndarray | float = 0.0
    disp_max_m: np.ndarray | float = 0.0
    disp_end_m: np.ndarray | float = 0.0


def runaway(slope_rad, mu) -> np.ndarray:
    """True where no periodic steady state exists: |tan theta| > mu.

    Over one period the friction impulse is at most mu times the normal impulse (continuous contact
    and landings alike), and in a periodic normal motion the normal impulse per period is
    g cos(theta) T (the track's acceleration averages to zero); gravity's impulse along the track is
    g sin(theta) T.  If |sin theta| > mu cos theta the part's velocity relative to the track
    therefore changes by at least (g |sin theta| - mu g cos theta) T every period, down the slope,
    whatever the drive: it slides away.  mu = 0 on a slope is the limit of this.
    """
    th, mu_ = np.broadcast_arrays(np.asarray(slope_rad, dtype=float), np.asarray(mu, dtype=float))
    return np.abs(np.tan(th)) > mu_


def frictionless(slope_rad, mu) -> np.ndarray:
    """True for mu = 0 on a level track: no tangential force at all, so the drive cannot convey the
    part (it keeps whatever speed it had; there is no steady conveying speed)."""
    th, mu_ = np.broadcast_arrays(np.asarray(slope_rad, dtype=float), np.asarray(mu, dtype=float))
    return (mu_ == 0.0) & (th == 0.0)


def flight_window_cycles(accel_g, freq_hz, angle_rad, slope_rad) -> np.ndarray:
    """Periods that one flight can last at most (1 where the part never leaves the track), plus one.

    Relative to the track the part in flight has h'' = -g cos theta - A sin psi sin(omega t) from
    h = h' = 0 at take-off, so h(tau) <= -g cos theta tau^2 / 2 + V tau + 2 D with V = A sin psi / omega,
    D = A sin psi / omega^2: it has landed by tau = (V + sqrt(V^2 + 4 g cos theta D)) / (g cos theta).
    """
    a, f, psi, th = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (accel_g, freq_hz, angle_rad, slope_rad)))
    omega = 2 * np.pi * f
    an = a * G * np.sin(psi)
    gn = G * np.cos(th)
    v, d = an / omega, an / omega**2
    tau = (v + np.sqrt(v * v + 4 * gn * d)) / gn
    return np.where(an > gn, 1 + np.ceil(tau * f), 1).astype(int)


def steady_state(
    accel_g,
    freq_hz,
    angle_rad,
    slope_rad,
    mu,
    *,
    steps_per_cycle: int = 2000,
    max_cycles: int = 80,
    impact: str = "coulomb",
) -> ConveyResult:
    """Periodic steady state of a point part for every drive setting (inputs broadcast together).

    Statistics are measured over a window of whole periods that holds the longest possible flight
    (:func:`flight_window_cycles`; one period unless the part hops for longer than a period), and the
    run stops once two consecutive windows agree.  Settings with no steady state (:func:`runaway`,
    :func:`frictionless`) are not integrated: their motion says why, their speeds are NaN.

    Args:
        accel_g: amplitude of the track's acceleration along its vibration line, units of g.
        freq_hz: vibration frequency, Hz.
        angle_rad: vibration line's angle above the track surface, radians.
        slope_rad: track incline, radians (positive: the part climbs).
        mu: Coulomb friction coefficient (static = kinetic).
        steps_per_cycle: integration steps per period.
        max_cycles: at most this many measurement windows (stops earlier once two consecutive agree).
        impact: ``coulomb`` or ``smooth`` landing (see the module docstring).
    """
    if impact not in ("coulomb", "smooth"):
        raise ValueError(f"impact must be 'coulomb' or 'smooth', got {impact!r}")
    arrs = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (accel_g, freq_hz, angle_rad, slope_rad, mu)))
    shape = arrs[0].shape
    a_g, f, psi, th, mu_ = (a.ravel() for a in arrs)
    n = a_g.size
    run_away = runaway(th, mu_)
    free = frictionless(th, mu_)
    no_steady = run_away | free
    win = int(np.max(flight_window_cycles(a_g, f, psi, th), initial=1))
    A = a_g * G
    omega = 2 * np.pi * f
    dt = 1.0 / (f * steps_per_cycle)
    au_amp, an_amp = A * np.cos(psi), A * np.sin(psi)
    gu, gn = G * np.sin(th), G * np.cos(th)
    v = np.zeros(n)  # tangential velocity relative to the track
    h = np.zeros(n)  # normal gap
    hv = np.zeros(n)  # normal relative velocity
    fly = np.zeros(n, dtype=bool)
    keys = ("disp", "jump", "slide", "back", "flight", "flights", "slid")
    hist: list[dict[str, np.ndarray]] = []
    converged = np.zeros(n, dtype=bool)
    c_impact = 1.0 if impact == "coulomb" else 0.0
    jump_now = np.zeros(n)
    disp_tot, disp_lo, disp_hi = np.zeros(n), np.zeros(n), np.zeros(n)
    cycles_run = 0
    for cycle in range(0 if np.all(no_steady) else max_cycles * win):
        acc = {k: np.zeros(n) for k in keys}
        for k in range(steps_per_cycle):
            s = np.sin(omega * (k + 0.5) * dt)
            a_u = au_amp * s
            N = gn + an_amp * s
            drive = -(gu + a_u)  # relative tangential acceleration without friction
            # flight
            take_off = ~fly & (N < 0)
            fly = fly | take_off
            hv = np.where(take_off, 0.0, hv)
            h = np.where(take_off, 0.0, h)
            a_n = -N  # relative normal acceleration in flight
            hv = np.where(fly, hv + a_n * dt, 0.0)
            h = np.where(fly, h + hv * dt, 0.0)
            # tangential
            Nc = np.where(fly, 0.0, np.maximum(N, 0.0))
            stuck = ~fly & (v == 0.0) & (np.abs(drive) <= mu_ * Nc)
            fdir = np.where(v != 0.0, np.sign(v), np.sign(drive))
            accel = np.where(fly, drive, drive - mu_ * Nc * fdir)
            v_new = np.where(stuck, 0.0, v + accel * dt)
            # kinetic friction cannot reverse the slip within a step: stick at zero
            crossed = ~fly & (v != 0.0) & (np.sign(v_new) != np.sign(v))
            v_new = np.where(crossed, 0.0, v_new)
            v_new = np.where(no_steady, 0.0, v_new)  # not integrated (no steady state)
            dx = 0.5 * (v + v_new) * dt
            acc["disp"] += dx
            disp_tot += dx
            disp_lo = np.minimum(disp_lo, disp_tot)
            disp_hi = np.maximum(disp_hi, disp_tot)
            acc["flight"] += fly
            jump_now = np.where(fly, jump_now + dx, jump_now)
            acc["slide"] += np.where(~fly & (dx > 0), dx, 0.0)
            acc["back"] += np.where(~fly & (dx < 0), -dx, 0.0)
            acc["slid"] += ~fly & (v_new != 0.0)
            v = v_new
            # landing
            land = fly & (h < 0.0)
            if np.any(land):
                dv = c_impact * mu_ * np.abs(hv)
                v = np.where(land, np.sign(v) * np.maximum(np.abs(v) - dv, 0.0), v)
                acc["jump"] += np.where(land, jump_now, 0.0)
                acc["flights"] += land
                jump_now = np.where(land, 0.0, jump_now)
                fly = fly & ~land
                h = np.where(land, 0.0, h)
                hv = np.where(land, 0.0, hv)
        hist.append(acc)
        cycles_run = cycle + 1
        hist = hist[-2 * win :]
        if len(hist) < 2 * win:
            continue
        speed = sum(c["disp"] for c in hist[win:]) * f / win
        before = sum(c["disp"] for c in hist[:win]) * f / win
        converged = np.abs(speed - before) <= np.maximum(1e-3 * np.abs(speed), 1e-6)
        if cycle >= max(4, 2 * win) and np.all(converged | no_steady):
            break
    rows = {k: sum((c[k] for c in hist[-win:]), np.zeros(n)) for k in keys}
    flights = rows["flights"]
    jump = np.where(flights > 0, rows["jump"] / np.maximum(flights, 1), 0.0)
    flight_frac = rows["flight"] / (steps_per_cycle * win)
    hop = flight_frac > 0
    slid = rows["slid"] > 0
    fwd = rows["slide"] > 1e-12
    back = rows["back"] > 1e-12
    motion = np.where(hop, "hop", np.where(slid, "slide", "stick")).astype(object)
    motion = np.where(run_away, "runaway", np.where(free, "free", motion)).astype(object)
    form = np.where(
        hop,
        np.where(slid, "hop-slide", "hop"),
        np.where(
            fwd & back,
            "forward-backward-slide",
            np.where(fwd, "forward-slide", np.where(back, "backward-slide", "stick")),
        ),
    ).astype(object)
    form = np.where(run_away, "runaway-downhill", np.where(free, "frictionless", form)).astype(object)
    nan = np.where(no_steady, np.nan, 1.0)
    return ConveyResult(
        motion.reshape(shape),
        form.reshape(shape),
        (rows["disp"] * f / win * nan).reshape(shape),
        (jump * nan).reshape(shape),
        (rows["slide"] / win * hop * nan).reshape(shape),
        (rows["back"] / win * nan).reshape(shape),
        (flight_frac * nan).reshape(shape),
        (converged & ~no_steady).reshape(shape),
        win,
        cycles_run,
        disp_lo.reshape(shape),
        disp_hi.reshape(shape),
        disp_tot.reshape(shape),
    )
