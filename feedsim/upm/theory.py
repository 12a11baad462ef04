"""Mean Coulomb feeding force of a horizontally vibrating plate (Reznik & Canny, §5).

A part at rest on a plate sliding with velocity ``v(t)`` along one axis feels
``mu m g sgn(v)`` (Coulomb, sliding); its mean over one period is eq. 7.  Every force here is
returned in units of ``mu m g`` (so it lies in [-1, 1]); time and phase are in radians of the
normalised time whose period is ``2 pi`` (the fundamental has angular frequency 1).

The two-sinusoid velocity of eq. 12 (the CLI contract's convention) is::

    v(t) = cos(n1 t) - b cos(n2 (t - psi)),   n1, n2 positive integers, b >= 0.

Results, with ``g = gcd(n1, n2)``, ``m_i = n_i / g`` (substituting ``s = g t`` maps the pair
to the coprime pair ``(m1, m2)`` with phase ``g psi``):

* Lemma 1: ``m1``, ``m2`` both odd => mean force 0 for every ``b``, ``psi``.
* Lemma 2 / Corollary 2: if a root of ``cos(n1 t)`` coincides with a root of
  ``cos(n2 (t - psi))`` then ``v`` is, about that root, a sum of two pure sines (an odd
  function) => mean force 0 for every ``b``.
* Lemma 3: exactly one of ``m1``, ``m2`` even => some ``b``, ``psi`` feed (``b = 1``, ``psi = 0``).
* Theorem 1 (``b = 1``, ``m2 > m1``, coprime, one even):
  ``f = Delta(m1 m2 g psi) / (m2^2 - m1^2)``, a unit triangle wave ``Delta`` of period
  ``2 pi``; swapping the roles of ``n1`` and ``n2`` flips the sign (the same formula with
  ``m2^2 - m1^2 < 0``); ``n1 = n2`` is a single sinusoid (force 0).
* Corollary 1: the largest two-sinusoid force is ``1/3`` at ``(n1, n2, psi) = (1, 2, 0)``.
* Footnote 2: a part sliding at constant velocity ``v_p`` is in equilibrium when the mean of
  ``sgn(v - v_p)`` vanishes (:func:`equilibrium_velocity`).

:func:`mean_force_two_sinusoid` evaluates eq. 7 exactly from the sign-change roots of ``v``
(roots of a degree ``2 max(n1, n2)`` polynomial in ``z = exp(i t)``); the sample-based
integrators below handle any periodic velocity, 1-D (eq. 7) or planar (eq. 2).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from feedsim.contact.coulomb import drift_velocity_1d

TWO_PI = 2.0 * math.pi
MAX_HARMONIC = 500  # polynomial degree 2n: np.roots stays fast and accurate up to here
_MERGE_RAD = 1e-4  # rad: candidates closer than this are one (multiple) root; bisection refines it
_ALIGN_TOL = 1e-9  # rad: phases closer than this to an alignment count as aligned


# --------------------------------------------------------------------------- helpers
def _check_pair(n1: int, n2: int) -> tuple[int, int]:
    for name, n in (("n1", n1), ("n2", n2)):
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"{name} must be a positive integer, got {n!r}")
        if n > MAX_HARMONIC:
            raise ValueError(f"{name} must be <= {MAX_HARMONIC}, got {n!r}")
    return int(n1), int(n2)


def _check_real(name: str, x: float, *, non_negative: bool = False) -> float:
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    if non_negative and x < 0:
        raise ValueError(f"{name} must be >= 0, got {x!r}")
    return x


def reduce_pair(n1: int, n2: int) -> tuple[int, int, int]:
    """``(m1, m2, g)`` with ``g = gcd(n1, n2)`` and ``m_i = n_i / g`` (coprime)."""
    n1, n2 = _check_pair(n1, n2)
    g = math.gcd(n1, n2)
    return n1 // g, n2 // g, g


def two_sinusoid_velocity(t: float | np.ndarray, n1: int, n2: int, psi: float, b: float = 1.0) -> np.ndarray:
    """``v(t) = cos(n1 t) - b cos(n2 (t - psi))`` (eq. 12 with amplitude ratio ``b``)."""
    t = np.asarray(t, dtype=float)
    return np.cos(n1 * t) - b * np.cos(n2 * (t - psi))


def triangle_wave(x: float | np.ndarray) -> np.ndarray:
    """Theorem 1's unit triangle wave ``Delta``: period ``2 pi``, ``Delta(0) = 1``, ``Delta(pi) = -1``."""
    x = np.abs(np.asarray(x, dtype=float))
    r = np.mod(x + math.pi, TWO_PI) - math.pi  # in [-pi, pi)
    return 1.0 - 2.0 * np.abs(r) / math.pi


# --------------------------------------------------------------------------- exact eq. 7
def sign_change_roots(n1: int, n2: int, psi: float, b: float = 1.0, offset: float = 0.0) -> np.ndarray:
    """Sorted times in ``[0, 2 pi)`` where ``v(t) - offset`` changes sign (eq. 12 velocity).

    ``v - offset`` times ``2 z^N`` (``z = e^{it}``, ``N = max(n1, n2)``) is a polynomial of
    degree ``2N``; its unit-modulus roots are the real roots of ``v - offset``.  Candidates
    are polished by Newton steps and kept only where the sign actually changes (tangential,
    even-multiplicity roots are dropped: they do not affect eq. 7).
    """
    n1, n2 = _check_pair(n1, n2)
    b = _check_real("b", b, non_negative=True)
    psi = _check_real("psi", psi)
    offset = _check_real("offset", offset)
    big_n = max(n1, n2)
    coeffs = np.zeros(2 * big_n + 1, dtype=complex)  # coeffs[k] multiplies z^k
    coeffs[big_n + n1] += 1.0
    coeffs[big_n - n1] += 1.0
    coeffs[big_n + n2] -= b * np.exp(-1j * n2 * psi)
    coeffs[big_n - n2] -= b * np.exp(1j * n2 * psi)
    coeffs[big_n] -= 2.0 * offset
    # drop coefficients below 1e-14 of the largest: they move no root by more than ~1e-14 rad,
    # but a near-zero leading coefficient would send np.roots' companion matrix astray
    nz = np.nonzero(np.abs(coeffs) > 1e-14 * np.abs(coeffs).max())[0]
    if len(nz) == 0:  # v - offset is identically zero (b = 1, n1 = n2, psi = 0, offset = 0)
        return np.empty(0)
    trimmed = coeffs[nz[0] : nz[-1] + 1]  # factor out z^nz[0] (no unit-modulus roots there)
    roots = np.roots(trimmed[::-1]) if len(trimmed) > 1 else np.empty(0, dtype=complex)
    cand = np.mod(np.angle(roots[np.abs(np.abs(roots) - 1.0) < 1e-5]), TWO_PI)

    def f(t: np.ndarray) -> np.ndarray:
        return np.cos(n1 * t) - b * np.cos(n2 * (t - psi)) - offset

    def df(t: np.ndarray) -> np.ndarray:
        return -n1 * np.sin(n1 * t) + b * n2 * np.sin(n2 * (t - psi))

    for _ in range(3):  # Newton polish of simple roots; multiple roots stay put
        d = df(cand)
        step = np.divide(f(cand), d, out=np.zeros_like(cand), where=np.abs(d) > 1e-6)
        cand = cand - np.clip(step, -1e-3, 1e-3)
    cand = np.unique(np.mod(cand, TWO_PI))
    if len(cand) == 0:
        return cand
    # a multiple root comes out of np.roots as a cluster ~eps^(1/k) wide: merge clusters (two
    # genuine simple roots closer than _MERGE_RAD bound an interval weighing < 2e-5 of the period)
    keep = np.concatenate([[True], np.diff(cand) > _MERGE_RAD])
    groups = np.cumsum(keep) - 1
    cand = np.bincount(groups, weights=cand) / np.bincount(groups)
    if len(cand) > 1 and cand[0] + TWO_PI - cand[-1] < _MERGE_RAD:  # cluster across t = 0
        cand = cand[1:]
    # keep a candidate only if v changes sign across it (probe between its neighbours), then
    # bisect on that bracket: exact to machine precision whatever the root's multiplicity
    ext = np.concatenate([cand[-1:] - TWO_PI, cand, cand[:1] + TWO_PI])
    left = 0.5 * (ext[:-2] + ext[1:-1])
    right = 0.5 * (ext[1:-1] + ext[2:])
    f_left = f(left)
    changes = (f_left > 0) != (f(right) > 0)
    lo, hi, f_lo = left[changes], right[changes], f_left[changes]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        same = (f(mid) > 0) == (f_lo > 0)
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    return np.sort(np.mod(0.5 * (lo + hi), TWO_PI))


def mean_force_two_sinusoid(n1: int, n2: int, psi: float, b: float = 1.0, part_velocity: float = 0.0) -> float:
    """Exact eq. 7 for ``v = cos(n1 t) - b cos(n2 (t - psi))``, in units of ``mu m g``.

    ``part_velocity`` (normalised, same units as ``v``) gives the mean of ``sgn(v - v_p)``
    for a part sliding at that constant velocity (footnote 2); 0 is a part at rest.
    """
    roots = sign_change_roots(n1, n2, psi, b, part_velocity)
    if len(roots) == 0:
        v0 = float(two_sinusoid_velocity(0.0, n1, n2, psi, b)) - part_velocity
        return 1.0 if v0 > 0 else -1.0  # no sign change: sgn is constant (0 counts as -1, eq. 7)
    edges = np.concatenate([roots, roots[:1] + TWO_PI])
    # sign of each root-free interval, from the largest |v| of three interior probes (one
    # probe could sit on a tangential root, where v = 0)
    probes = edges[:-1, None] + np.array([0.25, 0.5, 0.75])[None, :] * np.diff(edges)[:, None]
    vals = two_sinusoid_velocity(probes, n1, n2, psi, b) - part_velocity
    best = vals[np.arange(len(vals)), np.argmax(np.abs(vals), axis=1)]
    signs = np.where(best > 0, 1.0, -1.0)
    return float(np.sum(signs * np.diff(edges)) / TWO_PI)


# --------------------------------------------------------------------------- generic integrators
def mean_coulomb_force_samples(v_samples: np.ndarray) -> float | np.ndarray:
    """Mean Coulomb force (units of ``mu m g``) from uniform samples of one period of ``v``.

    Args:
      v_samples: ``(K,)`` scalar velocities (eq. 7) or ``(K, 2)`` planar velocities (eq. 2),
        sampled at ``t_k = k T / K``, ``k = 0 .. K-1`` (the period's end point excluded; the
        signal is treated as periodic).

    Returns:
      A float for ``(K,)`` input: the mean of ``sgn(v)`` with each sign change located by
      linear interpolation (second-order accurate).  A ``(2,)`` array for ``(K, 2)`` input: the
      mean of ``v / |v|`` (zero where ``v = 0``).
    """
    v = np.asarray(v_samples, dtype=float)
    if v.ndim == 1:
        if len(v) < 2:
            raise ValueError("need at least 2 samples")
        v0, v1 = v, np.roll(v, -1)
        s0 = np.where(v0 > 0, 1.0, -1.0)
        s1 = np.where(v1 > 0, 1.0, -1.0)
        cross = s0 != s1
        frac = np.ones_like(v0)
        with np.errstate(divide="ignore", invalid="ignore"):
            frac[cross] = v0[cross] / (v0[cross] - v1[cross])  # where the chord crosses zero
        contrib = np.where(cross, s0 * frac + s1 * (1.0 - frac), s0)
        return float(contrib.mean())
    if v.ndim == 2 and v.shape[1] == 2:
        speed = np.linalg.norm(v, axis=1, keepdims=True)
        unit = np.divide(v, speed, out=np.zeros_like(v), where=speed > 0)
        return unit.mean(axis=0)
    raise ValueError(f"v_samples must have shape (K,) or (K, 2), got {v.shape}")


def mean_coulomb_force(
    velocity_fn: Callable[[np.ndarray], np.ndarray], period: float, n_samples: int = 20_000
) -> float | np.ndarray:
    """Eq. 7 / eq. 2 for any periodic velocity: ``velocity_fn(t)`` on ``n_samples`` times of one period.

    ``velocity_fn`` maps a ``(K,)`` array of times (any unit, matching ``period``) to ``(K,)``
    or ``(K, 2)`` velocities; see :func:`mean_coulomb_force_samples` for the quadrature.
    """
    period = _check_real("period", period)
    if period <= 0 or n_samples < 2:
        raise ValueError("period must be > 0 and n_samples >= 2")
    t = np.arange(n_samples) * (period / n_samples)
    return mean_coulomb_force_samples(velocity_fn(t))


# --------------------------------------------------------------------------- lemmas and theorem
def lemma1_applies(n1: int, n2: int) -> bool:
    """Lemma 1: both reduced harmonics odd => ``v(t) = -v(t - pi')`` and the mean force is 0."""
    m1, m2, _ = reduce_pair(n1, n2)
    return m1 % 2 == 1 and m2 % 2 == 1


def lemma3_feeding_possible(n1: int, n2: int) -> bool:
    """Lemma 3: exactly one reduced harmonic even => some ``b``, ``psi`` give a non-zero force."""
    m1, m2, _ = reduce_pair(n1, n2)
    return (m1 % 2) != (m2 % 2)


def _near_multiple(x: float, period: float) -> bool:
    r = math.remainder(x, period)
    return abs(r) < _ALIGN_TOL * max(1.0, abs(x))


def roots_aligned(n1: int, n2: int, psi: float) -> bool:
    """Corollary 2 / Lemma 2: does a root of ``cos(n1 t)`` coincide with one of ``cos(n2 (t - psi))``?

    Roots of the first: ``t = (pi/2 + j pi) / n1``; the second vanishes there iff
    ``n2 (t - psi) - pi/2`` is a multiple of ``pi``.
    """
    n1, n2 = _check_pair(n1, n2)
    psi = _check_real("psi", psi)
    for j in range(2 * n1):
        t = (0.5 * math.pi + j * math.pi) / n1
        if _near_multiple(n2 * (t - psi) - 0.5 * math.pi, math.pi):
            return True
    return False


def lemma2_zero_phase(n1: int, n2: int) -> float:
    """A phase ``psi`` (eq. 12 form) with a common root, hence zero force for every ``b`` (Lemma 2).

    ``t0 = pi / (2 n1)`` is a root of ``cos(n1 t)``; ``psi = t0 - pi / (2 n2)`` puts a root of
    ``cos(n2 (t - psi))`` there too.  (Lemma 2's ``phi = 0`` in the sine form of eq. 6.)
    """
    n1, n2 = _check_pair(n1, n2)
    return math.pi / (2 * n1) - math.pi / (2 * n2)


def theorem1_force(n1: int, n2: int, psi: float) -> float:
    """Theorem 1 for ``b = 1``: ``Delta(m1 m2 g psi) / (m2^2 - m1^2)`` in units of ``mu m g``.

    Valid for any positive ``n1 != n2`` whose reduced pair has exactly one even member (the
    gcd reduction and the ``n1 > n2`` sign flip are exact substitutions, see the module
    docstring).  Raises ``ValueError`` where the theorem does not apply.
    """
    m1, m2, g = reduce_pair(n1, n2)
    psi = _check_real("psi", psi)
    if not lemma3_feeding_possible(n1, n2) or m1 == m2:
        raise ValueError(f"Theorem 1 needs exactly one even harmonic after reduction, got ({n1}, {n2})")
    return float(triangle_wave(m1 * m2 * g * psi)) / (m2 * m2 - m1 * m1)


def theory_force(n1: int, n2: int, psi: float, b: float = 1.0) -> float | None:
    """The closed-form mean force where §5 gives one, else ``None`` (units of ``mu m g``).

    In order: ``b = 0`` or ``n1 = n2`` with ``b = 1`` (a single sinusoid: 0); Lemma 1 (0);
    Corollary 2 / Lemma 2 root alignment (0 for any ``b``); Theorem 1 (``b = 1``).  Other
    ``b`` have no closed form in the paper (use :func:`mean_force_two_sinusoid`).
    """
    m1, m2, _ = reduce_pair(n1, n2)
    b = _check_real("b", b, non_negative=True)
    psi = _check_real("psi", psi)
    if b == 0.0 or (m1 == m2 and b == 1.0):
        return 0.0
    if m1 == m2:
        return None  # cos(t) - b cos(t - psi) is one sinusoid unless it vanishes: +-1 or 0 ...
    if lemma1_applies(n1, n2):
        return 0.0
    if roots_aligned(n1, n2, psi):
        return 0.0
    if b == 1.0:
        return theorem1_force(n1, n2, psi)
    return None


def corollary1_best() -> tuple[int, int, float, float]:
    """Corollary 1: ``(n1, n2, psi, force) = (1, 2, 0, 1/3)``, the largest two-sinusoid force."""
    return 1, 2, 0.0, 1.0 / 3.0


# --------------------------------------------------------------------------- footnote 2
def equilibrium_velocity(n1: int, n2: int, psi: float, b: float = 1.0, *, tol: float = 1e-12) -> float:
    """Footnote 2: the constant part velocity ``v_p`` at which ``sgn(v - v_p)`` averages to zero.

    In the normalised units of ``v`` (multiply by the plate's velocity amplitude for m/s).
    The mean of ``sgn(v - v_p)`` falls monotonically from +1 to -1 as ``v_p`` rises from
    ``min v`` to ``max v``; the root is found by bisection on the exact eq. 7.  Where the mean
    is zero on an interval (a plateau), its midpoint is returned.
    """
    t = np.linspace(0.0, TWO_PI, 4096, endpoint=False)
    v = two_sinusoid_velocity(t, n1, n2, psi, b)
    lo, hi = float(v.min()) - 1e-9, float(v.max()) + 1e-9

    def h(c: float) -> float:
        return mean_force_two_sinusoid(n1, n2, psi, b, part_velocity=c)

    def bisect(lo: float, hi: float, pred: Callable[[float], bool]) -> float:
        # smallest c in [lo, hi] with pred(c) true, pred monotone false -> true
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if pred(mid):
                hi = mid
            else:
                lo = mid
        return 0.5 * (lo + hi)

    left = bisect(lo, hi, lambda c: h(c) <= 0.0)
    right = bisect(lo, hi, lambda c: h(c) < 0.0)
    return 0.5 * (left + right)


# --------------------------------------------------------------------------- free part
def coulomb_drift_velocity(
    n1: int,
    n2: int,
    psi: float,
    b: float = 1.0,
    *,
    amplitude_m_s: float,
    mu: float,
    freq_hz: float,
    gravity_m_s2: float,
    n_settle: int = 40,
    n_average: int = 10,
    steps_per_period: int = 20_000,
) -> float:
    """Mean velocity (m/s) of a *free* part on a plate moving at ``A v(2 pi f t)`` (1-D Coulomb).

    Integrates ``dv_p/dt = mu g sgn(v - v_p)`` with sticking (the part follows the plate while
    the plate's acceleration stays below ``mu g``) on a fine fixed step, for ``n_settle``
    periods, then averages ``v_p`` over ``n_average`` periods.  Unlike footnote 2's
    :func:`equilibrium_velocity` (a constant part velocity), this keeps the part's velocity
    ripple; the two agree when ``mu g / (2 pi f) << A``.  The stick-slip integration is
    :func:`feedsim.contact.coulomb.drift_velocity_1d`.
    """
    n1, n2 = _check_pair(n1, n2)
    for name, x in (("amplitude_m_s", amplitude_m_s), ("mu", mu), ("freq_hz", freq_hz), ("gravity_m_s2", gravity_m_s2)):
        if not (math.isfinite(x) and x > 0):
            raise ValueError(f"{name} must be finite and > 0, got {x!r}")
    w = TWO_PI * freq_hz
    h = 1.0 / (freq_hz * steps_per_period)
    n_total = (n_settle + n_average) * steps_per_period
    t = np.arange(n_total) * h
    plate = amplitude_m_s * two_sinusoid_velocity(w * t, n1, n2, psi, b)
    out = drift_velocity_1d(plate, h, mu=mu, gravity_m_s2=gravity_m_s2)
    return float(out[n_settle * steps_per_period :].mean())
