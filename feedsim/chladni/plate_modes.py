"""Transverse free-vibration modes of the rectangular plate by the Rayleigh-Ritz method.

Kirchhoff plate, transverse displacement w(x, y) along +z in the plate frame of
:mod:`feedsim.chladni.plate` (x in [0, L], y in [0, b]).  Strain and kinetic energies

    U = D/2 \\int [w_xx^2 + w_yy^2 + 2 nu w_xx w_yy + 2 (1 - nu) w_xy^2] dA,
    T = rho h omega^2 / 2 \\int w^2 dA,

with the trial function w = sum_ij a_ij X_i(x) Y_j(y), a product of one-dimensional beam
eigenfunctions that satisfy the geometric (and natural) conditions of the plate edges.  Both
energies then factor into 1-D integrals of products of X_i, X_i', X_i'' (and likewise Y), computed by
Gauss-Legendre quadrature (exact to rounding for these smooth functions at the orders used), and
stationarity gives the generalised symmetric eigenproblem K a = omega^2 M a (``scipy.linalg.eigh``).
The Ritz frequencies are upper bounds that decrease monotonically with the basis size.

Beam functions (``beam_functions``): phi(s) = A cos(beta s) + B sin(beta s) + C e^{-beta s}
+ E e^{-beta (l - s)} on [0, l] - the exponential form keeps every term O(1) even for beta l ~ 100,
where the textbook cosh/sinh form cancels catastrophically.  The four coefficients are the null
vector of the 4x4 boundary-condition matrix; beta l are the roots of its determinant.  End
conditions: ``"C"`` clamped (phi = phi' = 0), ``"S"`` simply supported (phi = phi'' = 0), ``"F"``
free (phi'' = phi''' = 0).  A free-free beam also gets its two rigid-body functions 1 and (s - l/2).
Every function is normalised to mean square 1 on its interval.

Set-ups (``setup_basis``):

- set-up 1, clamped at x = 0 and free elsewhere: X = clamped-free beam functions on [0, L],
  Y = free-free beam functions (rigid ones included) on [0, b] (Leissa's classical choice).
- set-up 2, hinged along the whole line y = b/2 (w = 0 there, rotation free) and free on all four
  edges: X = free-free beam functions on [0, L]; Y = the functions on [0, b] that vanish on the
  hinge: the rigid rotation (y - b/2), the antisymmetric free-free beam functions (they vanish at
  the middle), and the symmetric extensions phi(|y - b/2|) of clamped-free beam functions of length
  b/2 (a symmetric deflection with w = 0 on the axis has zero slope there).  The rigid rotation about
  the hinge is a mode at 0 Hz; the shaker's rod, modelled as a point force in
  :mod:`feedsim.chladni.modal_field`, drives it.

A mode is returned mass-normalised: \\int rho h W^2 dA = 1 (kg^-1/2 m^-0 ... i.e. W in kg^-1/2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from feedsim.chladni.plate import DEFAULT_PLATE, Plate, check_setup

END_CONDITIONS = ("C", "S", "F")

#: Basis size (functions per direction) used unless a caller asks for another one; chosen by the
#: convergence study in docs/chladni-modes.md (the first 10 frequencies change < 0.1 % from 10 to 14).
DEFAULT_BASIS = 12

_QUAD_ORDER = 96  # Gauss-Legendre points per interval (per half for set-up 2's y functions)

#: Nodes of the cubic-Hermite tables used by the fast field evaluator (spacing 0.12 mm on 0.5 m):
#: relative interpolation error of values ~ (beta h)^4 / 384 and of slopes ~ (beta h)^3 / 72, below
#: 1e-7 for every function of a 16-function basis (beta l < 50, so beta h < 0.013).
TABLE_NODES = 4097


# ---------------------------------------------------------------------------------------------
# one-dimensional beam functions
# ---------------------------------------------------------------------------------------------


def _rows(end: str, at_zero: bool, beta_l: float) -> np.ndarray:
    """Two rows of the BC matrix for coefficients (A, B, C, E) at s = 0 (``at_zero``) or s = l.

    Derivatives with respect to the dimensionless coordinate u = beta s (factors beta^k dropped).
    """
    if at_zero:
        c, s, e0, e1 = 1.0, 0.0, 1.0, math.exp(-beta_l)
    else:
        c, s, e0, e1 = math.cos(beta_l), math.sin(beta_l), math.exp(-beta_l), 1.0
    # derivative k of (cos u, sin u, e^{-u}, e^{-(beta l - u)})
    d = [
        np.array([c, s, e0, e1]),
        np.array([-s, c, -e0, e1]),
        np.array([-c, -s, e0, e1]),
        np.array([s, -c, -e0, e1]),
    ]
    k = {"C": (0, 1), "S": (0, 2), "F": (2, 3)}[end]
    return np.stack([d[k[0]], d[k[1]]])


def _bc_matrix(left: str, right: str, beta_l: float) -> np.ndarray:
    return np.vstack([_rows(left, True, beta_l), _rows(right, False, beta_l)])


def _det(left: str, right: str, beta_l: float) -> float:
    return float(np.linalg.det(_bc_matrix(left, right, beta_l)))


def _det_batch(left: str, right: str, z: np.ndarray) -> np.ndarray:
    """The BC determinant at many beta*l at once (vectorised scan)."""
    z = np.asarray(z, dtype=float)
    one, zero = np.ones_like(z), np.zeros_like(z)
    c, s, e = np.cos(z), np.sin(z), np.exp(-z)

    def rows(end: str, at_zero: bool):
        if at_zero:
            cc, ss, e0, e1 = one, zero, one, e
        else:
            cc, ss, e0, e1 = c, s, e, one
        d = [
            np.stack([cc, ss, e0, e1], -1),
            np.stack([-ss, cc, -e0, e1], -1),
            np.stack([-cc, -ss, e0, e1], -1),
            np.stack([ss, -cc, -e0, e1], -1),
        ]
        k = {"C": (0, 1), "S": (0, 2), "F": (2, 3)}[end]
        return [d[k[0]], d[k[1]]]

    m = np.stack(rows(left, True) + rows(right, False), axis=-2)
    return np.linalg.det(m)


_MAX_ROOTS = 48


@lru_cache(maxsize=16)
def _roots(left: str, right: str) -> tuple[float, ...]:
    det = lambda z: _det(left, right, z)  # noqa: E731
    grid = np.arange(0.05, 12.0, 0.01)
    vals = _det_batch(left, right, grid)
    roots = [brentq(det, grid[i], grid[i + 1], xtol=1e-13, rtol=1e-14) for i in np.nonzero(vals[:-1] * vals[1:] < 0)[0]]
    while len(roots) < _MAX_ROOTS:
        lo, hi = roots[-1] + math.pi - 0.5, roots[-1] + math.pi + 0.5
        if det(lo) * det(hi) >= 0.0:  # pragma: no cover - asymptotics guarantee a bracket
            raise RuntimeError(f"beam_roots({left}, {right}): no root bracketed near {roots[-1] + math.pi}")
        roots.append(brentq(det, lo, hi, xtol=1e-13, rtol=1e-14))
    return tuple(roots)


def beam_roots(left: str, right: str, count: int) -> tuple[float, ...]:
    """The first ``count`` (<= 48) positive roots beta*l of the beam's frequency equation (elastic modes).

    Below beta*l = 12 the roots are bracketed by a sign-change scan of the (well-scaled) BC
    determinant at steps of 0.01; above it consecutive roots are pi apart to within e^{-12}, so each
    next root is bracketed in (last + pi - 0.5, last + pi + 0.5).  Brent's method refines to 1e-13.
    """
    if left not in END_CONDITIONS or right not in END_CONDITIONS:
        raise ValueError(f"end conditions must be among {END_CONDITIONS}, got {left!r}, {right!r}")
    if not 0 <= count <= _MAX_ROOTS:
        raise ValueError(f"count must be in 0..{_MAX_ROOTS}, got {count}")
    return _roots(left, right)[:count]


@dataclass(frozen=True)
class BeamFunction:
    """One beam function on [0, length] with derivatives; ``rigid`` 0/1 for the rigid-body functions.

    ``beta`` is in 1/m; ``coef`` are (A, B, C, E) of the exponential form; ``scale`` normalises the
    mean square to 1.
    """

    length: float
    beta: float
    coef: tuple[float, float, float, float]
    scale: float
    rigid: int = -1  # -1 elastic, 0 constant, 1 linear

    def __call__(self, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """phi^(derivative)(s) for s (any shape) in metres; derivative 0..3."""
        s = np.asarray(s, dtype=float)
        if self.rigid == 0:
            return np.full_like(s, self.scale) if derivative == 0 else np.zeros_like(s)
        if self.rigid == 1:
            if derivative == 0:
                return self.scale * (s - 0.5 * self.length)
            return np.full_like(s, self.scale) if derivative == 1 else np.zeros_like(s)
        b = self.beta
        u = b * s
        a_, b_, c_, e_ = self.coef
        cu, su = np.cos(u), np.sin(u)
        em = np.exp(-u)
        ep = np.exp(-(b * self.length - u))
        k = derivative % 4
        trig = [a_ * cu + b_ * su, -a_ * su + b_ * cu, -a_ * cu - b_ * su, a_ * su - b_ * cu][k]
        sign = -1.0 if derivative % 2 else 1.0
        return self.scale * b**derivative * (trig + sign * c_ * em + e_ * ep)


@lru_cache(maxsize=8)
def _leggauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def _gauss(a: float, b: float, n: int = _QUAD_ORDER) -> tuple[np.ndarray, np.ndarray]:
    x, w = _leggauss(n)
    return 0.5 * (b - a) * x + 0.5 * (a + b), 0.5 * (b - a) * w


def beam_functions(left: str, right: str, length: float, count: int) -> list[BeamFunction]:
    """The first ``count`` beam functions of a beam with the given end conditions (rigid ones first).

    A free-free beam's list starts with the constant and the linear rigid-body functions.
    """
    out: list[BeamFunction] = []
    if left == "F" and right == "F":
        out.append(BeamFunction(length, 0.0, (0.0, 0.0, 0.0, 0.0), 1.0, rigid=0))
        out.append(BeamFunction(length, 0.0, (0.0, 0.0, 0.0, 0.0), math.sqrt(12.0) / length, rigid=1))
    n_elastic = max(count - len(out), 0)
    xs, ws = _gauss(0.0, length, 2 * _QUAD_ORDER)
    for bl in beam_roots(left, right, n_elastic) if n_elastic else ():
        m = _bc_matrix(left, right, bl)
        _, _, vt = np.linalg.svd(m)
        coef = vt[-1]
        f = BeamFunction(length, bl / length, tuple(float(c) for c in coef), 1.0)
        ms = float(np.sum(ws * f(xs) ** 2)) / length
        out.append(BeamFunction(length, bl / length, f.coef, 1.0 / math.sqrt(ms)))
    return out[:count]


# ---------------------------------------------------------------------------------------------
# plate bases
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Basis1D:
    """Functions of one coordinate on [0, length]: values on quadrature nodes and an evaluator.

    ``evaluate(s, derivative) -> (n_functions, *s.shape)``.
    """

    length: float
    functions: tuple
    nodes: np.ndarray
    weights: np.ndarray

    def __post_init__(self) -> None:
        # flat parameter arrays for the vectorised value-and-slope evaluator (evaluate_pair)
        n = len(self.functions)
        kind = np.zeros(n, dtype=int)  # 0 elastic, 1 constant, 2 linear
        centre = np.full(n, np.nan)
        beta = np.zeros(n)
        coef = np.zeros((n, 4))
        scale = np.zeros(n)
        blen = np.zeros(n)
        for i, f in enumerate(self.functions):
            if isinstance(f, _Mirror):
                centre[i] = f.centre
                f = f.inner
            kind[i] = {-1: 0, 0: 1, 1: 2}[f.rigid]
            beta[i], coef[i], scale[i], blen[i] = f.beta, f.coef, f.scale, f.length
        object.__setattr__(self, "_vec", (kind, centre, beta, coef, scale, blen))

    @property
    def size(self) -> int:
        return len(self.functions)

    def evaluate(self, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Derivative ``derivative`` (0..3) of every function at s: ``(n_functions, *s.shape)``."""
        return np.stack([f(s, derivative) for f in self.functions])

    def table(self, nodes: int = TABLE_NODES) -> tuple[float, np.ndarray, np.ndarray]:
        """``(h, V0, V1)``: values and slopes of every function on ``nodes`` equally spaced points of
        [0, length], node-major ``(nodes, n_functions)``, for cubic Hermite interpolation (cached)."""
        cache = self.__dict__.setdefault("_tables", {})
        if nodes not in cache:
            s = np.linspace(0.0, self.length, nodes)
            v, d = self.evaluate_pair(s)
            cache[nodes] = (self.length / (nodes - 1), np.ascontiguousarray(v.T), np.ascontiguousarray(d.T))
        return cache[nodes]

    def evaluate_pair(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values and first derivatives of every function at s ``(N,)``: two ``(n_functions, N)`` arrays.

        Vectorised over functions and points (one cos, sin and two exp per function and point);
        equal to :meth:`evaluate` with derivative 0 and 1 to rounding (tested).
        """
        kind, centre, beta, coef, scale, blen = self._vec
        s = np.asarray(s, dtype=float).ravel()
        n = len(kind)
        val = np.empty((n, s.size))
        der = np.empty((n, s.size))
        el = kind == 0
        if el.any():
            c = centre[el][:, None]
            mirrored = np.isfinite(c)
            d = s[None, :] - np.where(mirrored, c, 0.0)
            se = np.where(mirrored, np.abs(d), d)
            sg = np.where(mirrored, np.sign(d), 1.0)
            b = beta[el][:, None]
            u = b * se
            cu, su = np.cos(u), np.sin(u)
            em = np.exp(-u)
            ep = np.exp(u - b * blen[el][:, None])
            a_, b_, c_, e_ = (coef[el, j][:, None] for j in range(4))
            sc = scale[el][:, None]
            val[el] = sc * (a_ * cu + b_ * su + c_ * em + e_ * ep)
            der[el] = sc * b * (-a_ * su + b_ * cu - c_ * em + e_ * ep) * sg
        for i in np.nonzero(~el)[0]:
            if kind[i] == 1:
                val[i], der[i] = scale[i], 0.0
            else:
                val[i], der[i] = scale[i] * (s - 0.5 * blen[i]), scale[i]
        return val, der

    def integrals(self) -> dict[str, np.ndarray]:
        """Gram matrices I_pq = \\int f^(p) g^(q) ds for (p, q) in 00, 11, 22, 02 (each (n, n))."""
        v = [self.evaluate(self.nodes, d) for d in (0, 1, 2)]
        w = self.weights
        return {
            "00": (v[0] * w) @ v[0].T,
            "11": (v[1] * w) @ v[1].T,
            "22": (v[2] * w) @ v[2].T,
            "02": (v[0] * w) @ v[2].T,
        }


@dataclass(frozen=True)
class _Mirror:
    """phi(|s - c|) for a clamped-free beam function phi of length c (symmetric about s = c)."""

    inner: BeamFunction
    centre: float

    def __call__(self, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        d = s - self.centre
        v = self.inner(np.abs(d), derivative)
        if derivative % 2:
            v = v * np.sign(d)
        return v  # mean square over [0, 2c] equals that over [0, c]: still 1


def _basis(length: float, functions: list, split: float | None = None) -> Basis1D:
    if split is None:
        x, w = _gauss(0.0, length)
    else:
        x0, w0 = _gauss(0.0, split)
        x1, w1 = _gauss(split, length)
        x, w = np.r_[x0, x1], np.r_[w0, w1]
    return Basis1D(length, tuple(functions), x, w)


def _hinge_functions(width: float, count: int) -> list:
    """Functions of y on [0, width] vanishing on y = width/2, ordered by their own beam frequency."""
    half = 0.5 * width
    ff = beam_functions("F", "F", width, 2 * count + 2)
    cands: list[tuple[float, object]] = [(0.0, ff[1])]  # rigid rotation (y - b/2)
    # antisymmetric free-free elastic functions: the 2nd, 4th, ... elastic modes (indices 3, 5, ...)
    for f in ff[3::2]:
        cands.append((f.beta, f))
    for f in beam_functions("C", "F", half, count):
        cands.append((f.beta, _Mirror(f, half)))
    cands.sort(key=lambda t: t[0])
    return [f for _, f in cands[:count]]


def setup_basis(setup: int, plate: Plate, size: int) -> tuple[Basis1D, Basis1D]:
    """The (X, Y) bases of ``size`` functions each for a set-up (see the module docstring)."""
    setup = check_setup(setup)
    if size < 2:
        raise ValueError(f"basis size must be >= 2, got {size}")
    L, b = plate.length_m, plate.width_m
    if setup == 1:
        bx = _basis(L, beam_functions("C", "F", L, size))
        by = _basis(b, beam_functions("F", "F", b, size))
    else:
        bx = _basis(L, beam_functions("F", "F", L, size))
        by = _basis(b, _hinge_functions(b, size), split=0.5 * b)
    return bx, by


def edge_basis(plate: Plate, x_ends: tuple[str, str], y_ends: tuple[str, str], size: int) -> tuple[Basis1D, Basis1D]:
    """(X, Y) bases for any classical edge conditions, e.g. ``("S", "S"), ("S", "S")`` (used by tests)."""
    bx = _basis(plate.length_m, beam_functions(*x_ends, plate.length_m, size))
    by = _basis(plate.width_m, beam_functions(*y_ends, plate.width_m, size))
    return bx, by


# ---------------------------------------------------------------------------------------------
# Rayleigh-Ritz
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PlateModes:
    """Mass-normalised modes of a plate: ``omega`` (n,) rad/s ascending, ``coef`` (n, nx*ny).

    Mode k is W_k(x, y) = sum_ij coef[k, i*ny + j] X_i(x) Y_j(y), normalised so that
    \\int rho h W_k^2 dA = 1 (W_k in kg^-1/2).  ``setup`` is 1, 2 or 0 for an ``edge_basis`` plate.
    """

    plate: Plate
    setup: int
    bx: Basis1D
    by: Basis1D
    omega: np.ndarray
    coef: np.ndarray

    @property
    def freq_hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)

    @property
    def count(self) -> int:
        return int(self.omega.shape[0])

    def coef_grid(self, k: int | np.ndarray | slice = slice(None)) -> np.ndarray:
        """Coefficients reshaped to (..., nx, ny)."""
        c = self.coef[k]
        return c.reshape(*c.shape[:-1], self.bx.size, self.by.size)

    def shape(self, k: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """W_k at points (x, y) of equal shape (m) -> same shape (kg^-1/2)."""
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        fx = self.bx.evaluate(x.ravel())  # (nx, N)
        fy = self.by.evaluate(y.ravel())
        c = self.coef_grid(k)
        return np.einsum("ij,in,jn->n", c, fx, fy).reshape(x.shape)

    def participation(self) -> np.ndarray:
        """Gamma_k = \\int rho h W_k dA (kg^1/2), the modal force of a unit uniform inertial load."""
        ix = (self.bx.evaluate(self.bx.nodes) * self.bx.weights).sum(axis=1)
        iy = (self.by.evaluate(self.by.nodes) * self.by.weights).sum(axis=1)
        return self.plate.mass_per_area * np.einsum("kij,i,j->k", self.coef_grid(), ix, iy)


def rayleigh_ritz(bx: Basis1D, by: Basis1D, plate: Plate, *, setup: int = 0) -> PlateModes:
    """Solve K a = omega^2 M a on the tensor basis bx x by; return every Ritz mode, ascending."""
    gx, gy = bx.integrals(), by.integrals()
    d, nu = plate.flexural_rigidity, plate.poisson_ratio
    kron = np.kron
    k = d * (
        kron(gx["22"], gy["00"])
        + kron(gx["00"], gy["22"])
        + nu * (kron(gx["02"], gy["02"].T) + kron(gx["02"].T, gy["02"]))
        + 2.0 * (1.0 - nu) * kron(gx["11"], gy["11"])
    )
    m = plate.mass_per_area * kron(gx["00"], gy["00"])
    k = 0.5 * (k + k.T)
    m = 0.5 * (m + m.T)
    lam, vec = scipy.linalg.eigh(k, m, driver="gvd")
    lam = np.clip(lam, 0.0, None)  # rigid-body modes: round-off may give -1e-9
    omega = np.sqrt(lam)
    # deterministic sign: the largest-magnitude coefficient of every mode is positive
    idx = np.argmax(np.abs(vec), axis=0)
    vec = vec * np.sign(vec[idx, np.arange(vec.shape[1])])
    return PlateModes(plate, setup, bx, by, omega, vec.T.copy())


@lru_cache(maxsize=32)
def plate_modes(setup: int, plate: Plate = DEFAULT_PLATE, basis: int = DEFAULT_BASIS) -> PlateModes:
    """All Ritz modes of set-up 1 or 2 with ``basis`` beam functions per direction (cached)."""
    bx, by = setup_basis(setup, plate, basis)
    return rayleigh_ritz(bx, by, plate, setup=check_setup(setup))


def convergence_table(setup: int, plate: Plate = DEFAULT_PLATE, sizes: tuple[int, ...] = (8, 12), count: int = 10):
    """First ``count`` frequencies (Hz) at each basis size: dict size -> (count,) array."""
    return {n: plate_modes(setup, plate, n).freq_hz[:count].copy() for n in sizes}
