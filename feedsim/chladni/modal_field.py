"""Forced transverse response of the plate, its averaged force field f = -kappa nu grad(W^2), node lines.

Plate frame of :mod:`feedsim.chladni.plate`; displacement w(x, y, t) = Re(W(x, y) e^{i omega t})
along +z, W complex (m), omega = 2 pi nu the drive frequency.

Forced response as a damped modal sum over the Ritz modes of :mod:`feedsim.chladni.plate_modes`
(mass-normalised, W_k in kg^-1/2, modal damping ratio zeta = ``plate.damping_ratio``):

    q_k = F_k / (omega_k^2 - omega^2 + 2 i zeta omega_k omega),    W = W_base + sum_k q_k W_k.

Drives (``Drive``):

- set-up 1 (``"base"``): the clamped edge x = 0 moves transversely with the shaker, acceleration
  amplitude ``amplitude`` (m/s^2).  In the edge's frame every mass element feels the inertial load
  -rho h a, so F_k = -a Gamma_k with Gamma_k = \\int rho h W_k dA; the absolute displacement adds the
  edge's own rigid motion W_base = -a / omega^2.  (The paper drives the plate along its length and
  the transverse motion arises from the coupling at the armature; a transverse base motion is the
  simplest forcing with the same boundary conditions - an assumption stated in docs/chladni-modes.md.
  It excites only modes symmetric about y = b/2.)
- set-up 2 (``"point"``): the shaker's rod pushes at ``point`` (m, plate frame) with force amplitude
  ``amplitude`` (N): F_k = amplitude * W_k(point).  The rigid rotation about the hinge (omega_0 = 0)
  responds as -F_0 / omega^2.

Averaged force (source paper, Appendix A): a particle bouncing on a string w = A sin x sin(2 pi nu t)
feels on average F ∝ -nu e A^2 sin 2x = -nu e d/dx (A sin x)^2.  On the plate, with |W| the local
amplitude, the force per unit area on a part is taken as

    f(x, y) = -kappa nu grad(|W|^2)        (N/m^2),

``kappa`` (N s/m^3) being the unmodelled factor (restitution, impact statistics) that the MuJoCo
gauge (:mod:`feedsim.chladni.gauge_plant`) measures.  The field points away from antinodes, towards
the node lines, and vanishes on them.

Node lines: W is complex under damping.  With phi the phase that maximises \\int Re(W e^{-i phi})^2
dA (the principal phase), the node lines are the zero contour of Re(W e^{-i phi}) (for an undamped
or single-mode response, exactly the zero set of W).  They are extracted with contourpy on a grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from threadpoolctl import threadpool_limits

from feedsim.chladni.plate import DEFAULT_PLATE, Plate, check_setup
from feedsim.chladni.plate_modes import DEFAULT_BASIS, PlateModes, plate_modes
from feedsim.errors import InputError

#: Default drive of each set-up: set-up 1 base acceleration (m/s^2), set-up 2 rod force (N) and point.
DEFAULT_BASE_ACCEL_M_S2 = 2.0
DEFAULT_ROD_FORCE_N = 10.0


def default_rod_point(plate: Plate) -> tuple[float, float]:
    """Set-up 2's rod: at mid-length, half-way between the hinge and the edge y = 0 (an assumption)."""
    return (0.5 * plate.length_m, 0.25 * plate.width_m)


@dataclass(frozen=True)
class Drive:
    """How the shaker drives the plate: ``kind`` "base" (m/s^2) or "point" (N at ``point`` m)."""

    kind: str
    amplitude: float
    point: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("base", "point"):
            raise InputError(f"drive kind: expected 'base' or 'point', got {self.kind!r}")
        if not math.isfinite(self.amplitude) or self.amplitude <= 0:
            raise InputError(f"drive amplitude: must be finite and positive, got {self.amplitude!r}")
        if self.kind == "point" and self.point is None:
            raise InputError("a point drive needs its point")


def default_drive(setup: int, plate: Plate = DEFAULT_PLATE) -> Drive:
    """Set-up 1: transverse base acceleration of the clamped edge; set-up 2: force of the rod."""
    if check_setup(setup) == 1:
        return Drive("base", DEFAULT_BASE_ACCEL_M_S2)
    return Drive("point", DEFAULT_ROD_FORCE_N, default_rod_point(plate))


def check_freq(freq_hz: float) -> float:
    """Validate a drive frequency (Hz): finite, > 0 and <= 2000 Hz (the Ritz basis' useful range)."""
    if not isinstance(freq_hz, (int, float)) or not math.isfinite(freq_hz) or not 0.0 < freq_hz <= 2000.0:
        raise InputError(f"frequency: expected a finite number in (0, 2000] Hz, got {freq_hz!r}")
    return float(freq_hz)


@dataclass(frozen=True)
class ForcedResponse:
    """Steady harmonic response at ``freq_hz``: W(x, y) = base + X(x)^T C Y(y), complex, metres.

    ``grid`` is the (nx, ny) complex coefficient matrix C = sum_k q_k coef_k; ``q`` (n,) the modal
    amplitudes (kg^1/2 m); ``base`` the rigid displacement of the drive frame (m, complex).
    """

    modes: PlateModes
    freq_hz: float
    drive: Drive
    q: np.ndarray
    base: complex
    grid: np.ndarray = field(repr=False)

    @property
    def plate(self) -> Plate:
        return self.modes.plate

    def amplitude(self, points: np.ndarray) -> np.ndarray:
        """Complex amplitude W at points ``(N, 2)`` (m) -> ``(N,)`` m."""
        w, _, _ = self.amplitude_and_gradient(points, gradient=False)
        return w

    def amplitude_and_gradient(self, points: np.ndarray, *, gradient: bool = True, exact: bool = False):
        """``(W, dW/dx, dW/dy)`` complex ``(N,)`` at points ``(N, 2)`` m (gradients None if not asked).

        Default: the fast path - cubic Hermite interpolation, from tables on ``TABLE_NODES`` nodes, of
        the x functions X_i and of the y functions Z_i(y) = sum_j C_ij Y_j(y) (the response's
        coefficients folded in), so W = sum_i X_i(x) Z_i(y) costs one table look-up per coordinate
        (relative error < 1e-7); ``exact=True`` evaluates the beam functions in closed form (the reference).
        Points should lie on the plate; outside it the edge cell's cubic is extrapolated.
        """
        p = np.asarray(points, dtype=float)
        x, y = p[..., 0].ravel(), p[..., 1].ravel()
        bx, by = self.modes.bx, self.modes.by
        if exact:
            fx, dfx = (a.T for a in bx.evaluate_pair(x))
            fy, dfy = (a.T for a in by.evaluate_pair(y))
            nx = bx.size
            c2 = np.hstack([self.grid.real.T, self.grid.imag.T])  # (ny, 2 nx): [Re C^T | Im C^T]
            zy, dzy = fy @ c2, dfy @ c2  # Z_i(y) = sum_j C_ij Y_j(y), real and imaginary halves
        else:
            px, pz = self._tables
            fx, dfx = _cubic(px, bx.length, x)
            zy, dzy = _cubic(pz, by.length, y)
            nx = bx.size
        w = (fx * zy[:, :nx]).sum(axis=1) + 1j * (fx * zy[:, nx:]).sum(axis=1) + self.base
        if not gradient:
            return w, None, None
        wx = (dfx * zy[:, :nx]).sum(axis=1) + 1j * (dfx * zy[:, nx:]).sum(axis=1)
        wy = (fx * dzy[:, :nx]).sum(axis=1) + 1j * (fx * dzy[:, nx:]).sum(axis=1)
        return w, wx, wy

    @property
    def _tables(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell polynomials of X_i(x) and of Z_i(y) = sum_j C_ij Y_j(y) (real | imaginary), built once."""
        t = self.__dict__.get("_tables_cache")
        if t is None:
            hx, vx, dx = self.modes.bx.table()
            hy, vy, dy = self.modes.by.table()
            c2 = np.hstack([self.grid.real.T, self.grid.imag.T])
            t = (_cell_polys(vx, dx, hx), _cell_polys(vy @ c2, dy @ c2, hy))
            object.__setattr__(self, "_tables_cache", t)
        return t

    def on_grid(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(W, dW/dx, dW/dy)`` complex ``(ny, nx)`` on the tensor grid xs (nx,) x ys (ny,) (m), exact:
        three matrix products of the 1-D beam-function values with the coefficient matrix."""
        xs = np.asarray(xs, float)
        ys = np.asarray(ys, float)
        cache = self.modes.__dict__.setdefault("_grid_values", {})
        key = (xs.tobytes(), ys.tobytes())
        if key not in cache:  # the same grid for every response of these modes (note libraries)
            cache.clear()
            cache[key] = (*self.modes.bx.evaluate_pair(xs), *self.modes.by.evaluate_pair(ys))
        fx, dfx, fy, dfy = cache[key]  # (nbx, nx), (nby, ny)
        c = self.grid
        # einsum, not BLAS: these small products are slower through BLAS threads on a loaded machine
        cx = np.einsum("ij,ix->jx", c, fx)
        w = np.einsum("jy,jx->yx", fy, cx) + self.base
        wx = np.einsum("jy,jx->yx", fy, np.einsum("ij,ix->jx", c, dfx))
        wy = np.einsum("jy,jx->yx", dfy, cx)
        return w, wx, wy

    def squared_amplitude(self, points: np.ndarray) -> np.ndarray:
        """|W|^2 (m^2) at points ``(N, 2)``; twice the time mean of w^2."""
        w = self.amplitude(points)
        return w.real**2 + w.imag**2

    def grad_squared_amplitude(self, points: np.ndarray, *, exact: bool = False) -> np.ndarray:
        """grad |W|^2 = 2 Re(conj(W) grad W), ``(N, 2)`` (m), at points ``(N, 2)`` m (``exact``: the
        beam functions in closed form, else the Hermite tables; see :meth:`amplitude_and_gradient`)."""
        w, wx, wy = self.amplitude_and_gradient(points, exact=exact)
        gx = 2.0 * (w.real * wx.real + w.imag * wx.imag)
        gy = 2.0 * (w.real * wy.real + w.imag * wy.imag)
        return np.stack([gx, gy], axis=-1)

    def principal_phase(self, n: int = 61) -> float:
        """The phase phi (rad) maximising the plate integral of Re(W e^{-i phi})^2 (n x n midpoint grid)."""
        pts = plate_grid(self.plate, n, n)[2]
        w = self.amplitude(pts)
        # \\int Re(W e^{-i phi})^2 = (|W|^2 + Re(W^2 e^{-2 i phi})) / 2 summed: maximised at phi = arg(sum W^2)/2
        return 0.5 * float(np.angle(np.sum(w * w)))

    def real_shape(self, points: np.ndarray) -> np.ndarray:
        """Re(W e^{-i phi}) at points (principal phase), m: the deflection whose zeros are the nodes."""
        return np.real(self.amplitude(points) * np.exp(-1j * self.principal_phase()))


def _cell_polys(v: np.ndarray, d: np.ndarray, h: float) -> np.ndarray:
    """Cubic Hermite cell polynomials ``(cells, 4, n)``: f(t) = p0 + p1 t + p2 t^2 + p3 t^3, t in [0, 1],
    from node values ``v`` and slopes ``d`` ``(nodes, n)`` at spacing ``h``."""
    f0, f1 = v[:-1], v[1:]
    d0, d1 = d[:-1] * h, d[1:] * h
    return np.ascontiguousarray(np.stack([f0, d0, 3 * (f1 - f0) - 2 * d0 - d1, 2 * (f0 - f1) + d0 + d1], axis=1))


def _cubic(polys: np.ndarray, length: float, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values and derivatives ``(N, n)`` of the tabulated functions at s ``(N,)`` (m)."""
    cells = polys.shape[0]
    h = length / cells
    u = s / h
    i = np.clip(u.astype(np.intp), 0, cells - 1)  # truncation = floor for s >= 0; clipped outside
    t = (u - i)[:, None]
    p = polys[i]  # (N, 4, n)
    val = ((p[:, 3] * t + p[:, 2]) * t + p[:, 1]) * t + p[:, 0]
    der = ((3.0 * p[:, 3] * t + 2.0 * p[:, 2]) * t + p[:, 1]) / h
    return val, der


def plate_grid(plate: Plate, nx: int, ny: int, *, margin: float = 0.0):
    """``(xs (nx,), ys (ny,), points (ny*nx, 2))`` a regular grid over the plate (cell centres if margin < 0)."""
    xs = np.linspace(margin, plate.length_m - margin, nx)
    ys = np.linspace(margin, plate.width_m - margin, ny)
    gx, gy = np.meshgrid(xs, ys)
    return xs, ys, np.column_stack([gx.ravel(), gy.ravel()])


def forced_response(
    setup: int,
    freq_hz: float,
    plate: Plate = DEFAULT_PLATE,
    *,
    drive: Drive | None = None,
    basis: int = DEFAULT_BASIS,
) -> ForcedResponse:
    """The steady response of set-up 1 or 2 at ``freq_hz`` as a damped sum over every Ritz mode."""
    setup = check_setup(setup)
    freq_hz = check_freq(freq_hz)
    drive = drive or default_drive(setup, plate)
    modes = plate_modes(setup, plate, basis)
    om = 2.0 * math.pi * freq_hz
    if drive.kind == "base":
        fk = -drive.amplitude * modes.participation()
        base = complex(-drive.amplitude / om**2)
    else:
        px, py = drive.point
        fx = modes.bx.evaluate(np.array([px]))[:, 0]
        fy = modes.by.evaluate(np.array([py]))[:, 0]
        fk = drive.amplitude * np.einsum("kij,i,j->k", modes.coef_grid(), fx, fy)  # W_k(point) for every k
        base = 0j
    zeta = plate.damping_ratio
    ok = modes.omega
    q = fk / (ok**2 - om**2 + 2j * zeta * ok * om)
    grid = np.einsum("k,kij->ij", q, modes.coef_grid())
    return ForcedResponse(modes, freq_hz, drive, q, base, grid)


def forced_responses(
    setup: int,
    freqs_hz: np.ndarray,
    plate: Plate = DEFAULT_PLATE,
    *,
    drive: Drive | None = None,
    basis: int = DEFAULT_BASIS,
) -> list[ForcedResponse]:
    """:func:`forced_response` at every frequency of ``freqs_hz`` (Hz) at once (one set of modes, the
    modal forces F_k computed once; the same formulas, vectorised over the frequencies)."""
    setup = check_setup(setup)
    freqs = [check_freq(float(f)) for f in np.asarray(freqs_hz, dtype=float).ravel()]
    drive = drive or default_drive(setup, plate)
    modes = plate_modes(setup, plate, basis)
    om = 2.0 * math.pi * np.asarray(freqs)
    if drive.kind == "base":
        fk = -drive.amplitude * modes.participation()
        bases = (-drive.amplitude / om**2).astype(complex)
    else:
        px, py = drive.point
        fx = modes.bx.evaluate(np.array([px]))[:, 0]
        fy = modes.by.evaluate(np.array([py]))[:, 0]
        fk = drive.amplitude * np.einsum("kij,i,j->k", modes.coef_grid(), fx, fy)
        bases = np.zeros(len(om), dtype=complex)
    zeta = plate.damping_ratio
    ok = modes.omega[None, :]
    q = fk[None, :] / (ok**2 - om[:, None] ** 2 + 2j * zeta * ok * om[:, None])  # (F, n)
    grids = (q @ modes.coef).reshape(len(om), modes.bx.size, modes.by.size)
    return [ForcedResponse(modes, f, drive, q[i], complex(bases[i]), grids[i]) for i, f in enumerate(freqs)]


# ---------------------------------------------------------------------------------------------
# the averaged field
# ---------------------------------------------------------------------------------------------


#: Spacing (m) of the field table behind :meth:`ModalField.force_density` (bilinear interpolation):
#: relative error ~ (k h)^2 / 8 for a field of wavenumber k; below 1e-3 of the peak for the drive
#: frequencies up to 400 Hz on the default plate (tests/chladni/test_modes_field.py measures it).
TABLE_SPACING_M = 1.0e-3


@dataclass(frozen=True)
class ModalField:
    """The averaged force field f = -kappa nu grad|W|^2 (N/m^2) of a forced response.

    ``kappa`` in N s/m^3.  :meth:`force_density` interpolates (bilinearly) a table of f on a grid of
    spacing ``table_spacing_m`` over the plate, built once from the exact tensor-product evaluation;
    :meth:`force_density_exact` evaluates the modal sum at the points themselves.  Implements the
    planar-field protocol of ``feedsim.sim.force_fields`` (:meth:`wrench`) by adaptive quadrature
    (:mod:`feedsim.chladni.quadrature`) to relative tolerance ``rtol``.

    ``origin_m``: plate-frame coordinates (m) of the frame the field is queried in; (0, 0) is the
    plate frame itself, :meth:`centred` gives the frame of ``models/chladni`` (origin at the plate's
    centre, as :class:`feedsim.chladni.plant.ChladniPlant` uses).  ``name`` labels runs.
    """

    response: ForcedResponse
    kappa: float = 1.0
    rtol: float = 1e-4  # the table is accurate to ~1e-5 of the peak: tighter buys nothing
    table_spacing_m: float = TABLE_SPACING_M
    origin_m: tuple[float, float] = (0.0, 0.0)
    name: str = ""

    @property
    def freq_hz(self) -> float:
        return self.response.freq_hz

    @property
    def plate(self) -> Plate:
        return self.response.plate

    def force_density_exact(self, points: np.ndarray) -> np.ndarray:
        """f at points ``(N, 2)`` m (plate frame) -> ``(N, 2)`` N/m^2, from the modal sum at each point with
        the beam functions in closed form (the reference the table is measured against)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2) + np.asarray(self.origin_m)
        return -self.kappa * self.response.freq_hz * self.response.grad_squared_amplitude(p, exact=True)

    def _table(self):
        """-nu grad|W|^2 on the grid (kappa = 1), cached on the response so that scaled and
        re-framed copies of a field share it."""
        cache = self.response.__dict__.setdefault("_field_tables", {})
        t = cache.get(self.table_spacing_m)
        if t is None:
            p = self.plate
            nx = int(round(p.length_m / self.table_spacing_m)) + 1
            ny = int(round(p.width_m / self.table_spacing_m)) + 1
            xs, ys = np.linspace(0.0, p.length_m, nx), np.linspace(0.0, p.width_m, ny)
            w, wx, wy = self.response.on_grid(xs, ys)
            s = -2.0 * self.response.freq_hz
            fx = s * (w.real * wx.real + w.imag * wx.imag)
            fy = s * (w.real * wy.real + w.imag * wy.imag)
            t = (nx, ny, (nx - 1) / p.length_m, (ny - 1) / p.width_m, fx.ravel(), fy.ravel())
            cache[self.table_spacing_m] = t
        return t

    def force_density(self, points: np.ndarray) -> np.ndarray:
        """f at points ``(..., 2)`` m (plate frame) -> ``(..., 2)`` N/m^2 (table, bilinear).

        Points off the plate get the value of the nearest edge cell's bilinear extrapolation.
        """
        p = np.asarray(points, dtype=float)
        shape = p.shape
        p = p.reshape(-1, 2) + np.asarray(self.origin_m)
        nx, ny, sx, sy, fx, fy = self._table()
        u = p[:, 0] * sx
        v = p[:, 1] * sy
        i = np.clip(np.floor(u).astype(np.intp), 0, nx - 2)
        j = np.clip(np.floor(v).astype(np.intp), 0, ny - 2)
        tx = u - i
        ty = v - j
        k = j * nx + i
        out = np.empty((p.shape[0], 2))
        for c, g in enumerate((fx, fy)):
            f00 = g[k]
            f01 = g[k + 1]
            f10 = g[k + nx]
            f11 = g[k + nx + 1]
            a = f00 + tx * (f01 - f00)
            b = f10 + tx * (f11 - f10)
            out[:, c] = a + ty * (b - a)
        if self.kappa != 1.0:
            out *= self.kappa
        return out.reshape(shape)

    def scaled(self, factor: float) -> ModalField:
        """The same field with kappa multiplied by ``factor``."""
        return replace(self, kappa=self.kappa * factor)

    def centred(self) -> ModalField:
        """The field in the ``models/chladni`` frame: origin at the plate's centre, axes as the plate's."""
        return replace(self, origin_m=(0.5 * self.plate.length_m, 0.5 * self.plate.width_m))

    def peak_density(self) -> float:
        """max |f| (N/m^2) over the table's grid."""
        _, _, _, _, fx, fy = self._table()
        return abs(self.kappa) * float(np.sqrt(np.max(fx * fx + fy * fy)))

    def wrench(self, p0: np.ndarray, p1: np.ndarray, owner: np.ndarray, centres: np.ndarray):
        """Net force ``(n, 2)`` N and moment about ``centres`` ``(n,)`` N m over footprints given by edges
        (the ``feedsim.sim.force_fields.PlanarField`` protocol; world frame = plate frame)."""
        from feedsim.chladni.quadrature import integrate_wrench

        res = integrate_wrench(self.force_density, p0, p1, owner, centres, rtol=self.rtol)
        return res.force, res.moment


def prime_field_tables(
    responses: list[ForcedResponse], table_spacing_m: float = TABLE_SPACING_M
) -> tuple[np.ndarray, np.ndarray]:
    """Build the field tables of ``responses`` (all of one set of modes) and cache them on each
    response, as :class:`ModalField` would one by one (same grid, same formulas), but with real matrix
    products (BLAS) instead of complex einsum chains: ~1 ms a response against ~25 ms.

    Returns the stacked tables ``(fx, fy)``, each ``(len(responses), ny * nx)`` N/m^2 at kappa = 1;
    every response's cached table rows are views of them (no copy).
    """
    if not responses:
        raise ValueError("no responses")
    modes = responses[0].modes
    if any(r.modes is not modes for r in responses):
        raise ValueError("the responses must share one set of modes")
    p = modes.plate
    nx = int(round(p.length_m / table_spacing_m)) + 1
    ny = int(round(p.width_m / table_spacing_m)) + 1
    xs, ys = np.linspace(0.0, p.length_m, nx), np.linspace(0.0, p.width_m, ny)
    fxv, dfxv = modes.bx.evaluate_pair(xs)  # (nbx, nx)
    fyv, dfyv = modes.by.evaluate_pair(ys)  # (nby, ny)
    fyt, dfyt = np.ascontiguousarray(fyv.T), np.ascontiguousarray(dfyv.T)  # (ny, nby)
    xpair = np.hstack([fxv, dfxv])  # (nbx, 2 nx): X_i(x) | X_i'(x)
    out_x = np.empty((len(responses), ny * nx))
    out_y = np.empty((len(responses), ny * nx))
    sx, sy = (nx - 1) / p.length_m, (ny - 1) / p.width_m
    with threadpool_limits(1, user_api="blas"):  # small products: BLAS threads only contend (60x slower, loaded)
        _fill_tables(responses, fyt, dfyt, xpair, nx, out_x, out_y)
    for k, r in enumerate(responses):
        r.__dict__.setdefault("_field_tables", {})[table_spacing_m] = (nx, ny, sx, sy, out_x[k], out_y[k])
    return out_x, out_y


def _fill_tables(responses, fyt, dfyt, xpair, nx, out_x, out_y) -> None:
    """The tables of :func:`prime_field_tables` into ``out_x``, ``out_y`` (preallocated work buffers:
    fresh ~1 MB temporaries per response cost page faults that dominated the arithmetic)."""
    ny = fyt.shape[0]
    z = np.empty((fyt.shape[1], 4 * nx))
    a = np.empty((ny, 4 * nx))
    b = np.empty((ny, 2 * nx))
    t1 = np.empty((ny, nx))
    t2 = np.empty((ny, nx))
    zy = np.empty((fyt.shape[1], 2 * nx))
    for k, r in enumerate(responses):
        # Z = C^T [X | X'] (nby, 4 nx): Re W, Re Wx, Im W, Im Wx (before the y functions)
        np.matmul(r.grid.real.T, xpair, out=z[:, : 2 * nx])
        np.matmul(r.grid.imag.T, xpair, out=z[:, 2 * nx :])
        np.matmul(fyt, z, out=a)
        zy[:, :nx], zy[:, nx:] = z[:, :nx], z[:, 2 * nx : 3 * nx]
        np.matmul(dfyt, zy, out=b)  # Re Wy | Im Wy
        wr, wxr, wi, wxi = (a[:, j * nx : (j + 1) * nx] for j in range(4))
        if r.base != 0:
            wr += r.base.real
            wi += r.base.imag
        s_ = -2.0 * r.freq_hz
        ox = out_x[k].reshape(ny, nx)
        oy = out_y[k].reshape(ny, nx)
        np.multiply(wr, wxr, out=t1)
        np.multiply(wi, wxi, out=t2)
        np.add(t1, t2, out=t1)
        np.multiply(t1, s_, out=ox)
        np.multiply(wr, b[:, :nx], out=t1)
        np.multiply(wi, b[:, nx:], out=t2)
        np.add(t1, t2, out=t1)
        np.multiply(t1, s_, out=oy)


def modal_field(
    setup: int,
    freq_hz: float,
    plate: Plate = DEFAULT_PLATE,
    *,
    kappa: float = 1.0,
    drive: Drive | None = None,
    basis: int = DEFAULT_BASIS,
    rtol: float = 1e-4,
) -> ModalField:
    """Shortcut: ``ModalField(forced_response(...), kappa, rtol)``."""
    return ModalField(forced_response(setup, freq_hz, plate, drive=drive, basis=basis), kappa, rtol)


def scaled_to_peak(field: ModalField, peak_n_m2: float) -> ModalField:
    """``field`` with kappa chosen so that its peak force density is ``peak_n_m2`` (N/m^2)."""
    return field.scaled(peak_n_m2 / field.peak_density())


# ---------------------------------------------------------------------------------------------
# node lines
# ---------------------------------------------------------------------------------------------


#: Grid margin (m) for node-line extraction: the edge rows are 0.5 mm inside the plate.
NODE_MARGIN_M = 5e-4


def zero_contours(xs: np.ndarray, ys: np.ndarray, values: np.ndarray, *, min_points: int = 3) -> list[np.ndarray]:
    """Zero level lines of ``values`` (ny, nx) on the grid ``xs`` (nx,), ``ys`` (ny,): list of (k, 2) m."""
    import contourpy

    gen = contourpy.contour_generator(xs, ys, values, line_type=contourpy.LineType.Separate)
    lines = gen.lines(0.0)
    return [np.asarray(ln, dtype=float) for ln in lines if len(ln) >= min_points]


def node_lines_of(values_fn, plate: Plate, n: int = 201, *, hinge: bool = False) -> list[np.ndarray]:
    """Node lines (list of polylines (k, 2), m) of a real deflection ``values_fn(points (N, 2)) -> (N,)``.

    ``hinge`` (set-up 2): the hinge y = b/2 is a node line by constraint (W = 0 on it for every mode,
    also where W does not change sign across it); it is returned first and the zero contours are
    taken on each half separately so that it is not found twice.
    """
    ny = max(int(round(n * plate.width_m / plate.length_m)), 21)
    m = NODE_MARGIN_M
    xs = np.linspace(m, plate.length_m - m, n)
    if not hinge:
        # a 0.5 mm margin keeps the clamped edge itself (W = 0 there by construction, sign noise only) out
        bands = [np.linspace(m, plate.width_m - m, ny)]
        lines: list[np.ndarray] = []
    else:
        half = 0.5 * plate.width_m
        bands = [np.linspace(m, half - m, ny // 2), np.linspace(half + m, plate.width_m - m, ny // 2)]
        lines = [np.array([[0.0, half], [plate.length_m, half]])]
    for ys in bands:
        gx, gy = np.meshgrid(xs, ys)
        vals = np.asarray(values_fn(np.column_stack([gx.ravel(), gy.ravel()]))).reshape(len(ys), n)
        lines += zero_contours(xs, ys, vals)
    return lines


def mode_node_lines(modes: PlateModes, k: int, n: int = 201) -> list[np.ndarray]:
    """Node lines of free mode k (zero set of W_k); a rigid-body mode's too (set-up 2's: the hinge)."""
    return node_lines_of(lambda p: modes.shape(k, p[:, 0], p[:, 1]), modes.plate, n, hinge=modes.setup == 2)


def response_node_lines(response: ForcedResponse, n: int = 201) -> list[np.ndarray]:
    """Node lines of a forced response: zero set of Re(W e^{-i phi}) at the principal phase."""
    return node_lines_of(response.real_shape, response.plate, n, hinge=response.modes.setup == 2)


def node_x_on_line(lines: list[np.ndarray], y: float) -> np.ndarray:
    """x (m) where node lines cross the line y = const, sorted (linear interpolation on each polyline)."""
    out = []
    for ln in lines:
        d = ln[:, 1] - y
        a, b = d[:-1], d[1:]
        s = np.nonzero(((a <= 0) & (b > 0)) | ((a > 0) & (b <= 0)))[0]  # half-open: a vertex on y counts once
        for i in s:
            t = d[i] / (d[i] - d[i + 1])
            out.append(ln[i, 0] + t * (ln[i + 1, 0] - ln[i, 0]))
    return np.sort(np.array(out))
