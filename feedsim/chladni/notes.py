"""Multi-part note control on one plate (after Zhou, Sariola, Latifi & Liimatainen, Nat. Commun. 7, 12764, 2016).

Several parts are moved independently with a single actuator by choosing, note after note, the
drive frequency whose averaged field best moves every part along its own path.

Library (:func:`note_library`): the averaged fields f_k = -kappa_k nu_k grad|W_k|^2 of set-up 2
(the plate hinged about y = b/2, driven by the rod at :data:`LIBRARY_ROD_POINT`, off both of the
plate's mirror lines; :mod:`feedsim.chladni.modal_field`) at ``count`` frequencies log-spaced over a
band (default :data:`LIBRARY_COUNT` = 256 notes over :data:`LIBRARY_BAND_HZ` = 8..800 Hz: the finer
fields of the notes above 400 Hz make more wanted moves reachable).  Set-up 2 is used because its
drive point is off the plate's mirror line: set-up 1's base drive excites only modes symmetric about
y = b/2, so its fields move mirror-image parts mirror-symmetrically and cannot steer them apart.
Each note is played at the drive level that makes its peak force density the same (kappa_k chosen
so that max |f_k| = 1 in the unit of the plant's unit fields), so the notes differ in shape, not
strength.  Fields are tabulated at 2 mm (bilinear; ~1e-3 of the peak), all notes' tables built at
once (:func:`feedsim.chladni.modal_field.prime_field_tables`, ~1 s for 256 notes).
Positions are in the ``models/chladni`` frame (origin at the plate centre) unless stated.

Motion model (:class:`NotePredictor`): the first-order simulator (:mod:`feedsim.chladni.firstorder`)
with the plant's speed ``FIELD_SPEED_M_S`` (:mod:`feedsim.contact.chladni`): velocity = speed * F_k / A,
spin = speed * M_k / J, F_k and M_k by the adaptive quadrature of each note's field.

Planner: the path tracker (:class:`PathTracker`, :func:`track_paths`), closed loop on the measured
poses as Zhou et al. re-plan from their camera after every note.  It is the one planner: the
``chladni-notes`` scenario runs it on MuJoCo (the poses measured after every note), ``feedsim chladni
notes`` on the first-order model (each part's path the straight segment from its start to its target;
the poses "measured" are the model's predictions, i.e. the planner's own forecast of the loop).

1. carrots (:class:`PathState`): each part's progress is its projection on its path; every part's
   target is at the same fraction of its path, the least fraction reached plus ``lookahead_m`` over
   the longest path (so no part has to be held still while another moves - a hard move for fields
   that all pull to their node lines);
2. the rates ``(K, n, 3)`` of every part under every note at once (:class:`FieldStack`: the library's
   tables stacked; :class:`PartSamples`: a fixed 1.5 mm cell quadrature of each part);
3. durations tau >= 0 minimising ``|V tau - D|^2 + ridge^2 |tau|^2`` (scipy's NNLS; D the wanted moves
   to the carrots), notes under ``tau_min_s`` dropped and the rest re-fitted, at most ``max_group``
   notes, each at most ``tau_max_s``; where the fit covers under ``min_reach`` of D the ridge is cut
   (x0.1, then 0);
4. the group is played note by note (each note's poses predicted from the measured ones), then 1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from feedsim.chladni.firstorder import FirstOrderModel, FirstOrderSimulator
from feedsim.chladni.interaction import footprints_of
from feedsim.chladni.modal_field import (
    DEFAULT_ROD_FORCE_N,
    Drive,
    ModalField,
    forced_responses,
    prime_field_tables,
)
from feedsim.chladni.plate import DEFAULT_PLATE, Plate
from feedsim.contact.chladni import FIELD_SPEED_M_S
from feedsim.planar import PlanarPart

LIBRARY_SETUP = 2
LIBRARY_BAND_HZ = (8.0, 800.0)
LIBRARY_COUNT = 256
LIBRARY_SPACING_M = 2e-3
#: The rod's point for the library (plate frame, m): off both mirror lines of the plate.  With the rod
#: at (L/2, b/4) (the figures' default) every field is symmetric about x = L/2, so a part on that
#: line gets no force across it (measured with the greedy planner this module had before the path
#: tracker: the parts stalled 18, 32 and 14 mm from their targets, against 14, 11 and 18 mm with
#: this point).
LIBRARY_ROD_POINT = (0.18, 0.07)


@dataclass(frozen=True)
class Note:
    """One played note: drive frequency (Hz) and duration (s)."""

    freq_hz: float
    duration_s: float


@dataclass(frozen=True)
class NoteLibrary:
    """Unit-peak averaged fields, one per frequency, in the ``models/chladni`` frame.

    ``tables``: the fields' force-density tables stacked, ``(fx, fy)`` each ``(K, ny * nx)`` N/m^2 at
    kappa = 1 (:func:`feedsim.chladni.modal_field.prime_field_tables`; every field's own table is a
    view of a row), or None.
    """

    freqs_hz: np.ndarray
    fields: tuple[ModalField, ...]
    setup: int
    plate: Plate
    tables: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False, compare=False)

    def __len__(self) -> int:
        return len(self.fields)


def _library_drive(setup: int, rod_point: tuple[float, float] = LIBRARY_ROD_POINT) -> Drive | None:
    return Drive("point", DEFAULT_ROD_FORCE_N, tuple(rod_point)) if setup == 2 else None


def note_library(
    setup: int = LIBRARY_SETUP,
    band_hz: tuple[float, float] = LIBRARY_BAND_HZ,
    count: int = LIBRARY_COUNT,
    plate: Plate = DEFAULT_PLATE,
    rod_point: tuple[float, float] = LIBRARY_ROD_POINT,
) -> NoteLibrary:
    """``count`` notes log-spaced over ``band_hz`` (Hz) of ``setup``, each scaled to unit peak density
    (set-up 2: the rod at ``rod_point``, plate frame, m).

    Built in one pass: the forced responses at every frequency from one set of modes
    (:func:`forced_responses`) and every field table at once (:func:`prime_field_tables`); the fields are
    those of ``ModalField(forced_response(...), 1, rtol=1e-3, table_spacing_m=LIBRARY_SPACING_M)``
    scaled to unit peak and centred (tested to rounding)."""
    freqs = np.geomspace(band_hz[0], band_hz[1], count)
    responses = forced_responses(setup, freqs, plate, drive=_library_drive(setup, rod_point))
    tx, ty = prime_field_tables(responses, LIBRARY_SPACING_M)
    peaks = np.array([math.sqrt(float(np.max(a * a + b * b))) for a, b in zip(tx, ty, strict=True)])
    centre = (0.5 * plate.length_m, 0.5 * plate.width_m)
    fields = tuple(
        ModalField(r, 1.0 / pk, rtol=1e-3, table_spacing_m=LIBRARY_SPACING_M, origin_m=centre, name=f"note {f:.2f} Hz")
        for r, pk, f in zip(responses, peaks, freqs, strict=True)
    )
    return NoteLibrary(freqs, fields, setup, plate, (tx, ty))


@lru_cache(maxsize=1)
def default_library() -> NoteLibrary:
    """The default library (:data:`LIBRARY_COUNT` notes of set-up 2 over :data:`LIBRARY_BAND_HZ`), built
    once per process."""
    return note_library()


def planner_model(speed_m_s: float = FIELD_SPEED_M_S) -> FirstOrderModel:
    """The planner's first-order model at ``speed_m_s`` (m/s in a unit-peak field).

    Heun steps of up to 25 % of a part's radius (3.5-6 mm for the built-ins): the library's fields
    vary over >= 28 mm (a quarter wavelength at 800 Hz), so the step error stays well below a
    millimetre over a note (the scenario checks the predictions against MuJoCo).
    """
    return FirstOrderModel(speed_m_s=speed_m_s, max_move_frac=0.25, max_turn_rad=0.1)


class NotePredictor:
    """The first-order motion of ``parts`` under one note at a time (the planner's forecast).

    :meth:`rates` by each note's adaptive quadrature (the reference for the tracker's fixed-cell rates);
    :meth:`predict` integrates a note's motion.
    """

    def __init__(
        self, library: NoteLibrary, parts: Sequence[PlanarPart], *, model: FirstOrderModel | None = None
    ) -> None:
        self.library = library
        self.parts = list(parts)
        self.model = model or planner_model()
        self.sim = FirstOrderSimulator(footprints_of(self.parts), self.model)

    def rates(self, poses: np.ndarray) -> np.ndarray:
        """``(K, n, 3)`` pose rates of every part under every note at ``poses`` ``(n, 3)``."""
        return np.stack([self.sim.velocity(f, poses) for f in self.library.fields])

    def predict(self, k: int, poses: np.ndarray, duration_s: float) -> np.ndarray:
        """Poses ``(n, 3)`` after note ``k`` for ``duration_s`` (first-order model, Heun steps).

        Steps are sized by motion, not by the squeeze-field stiffness bound of
        :meth:`FirstOrderSimulator.trajectory` (these fields are smooth): each moves a part by at most
        ``max_move_frac`` of its radius and turns it by at most ``max_turn_rad``, re-sized after every
        step from the current rates.
        """
        f = self.library.fields[k]
        q = np.array(poses, dtype=float)
        t = 0.0
        m = self.model
        r = self.sim.radius
        while t < duration_s - 1e-12:
            k1 = self.sim.velocity(f, q)
            lim = min(
                float(np.min(m.max_move_frac * r / np.maximum(np.hypot(k1[:, 0], k1[:, 1]), 1e-300))),
                float(m.max_turn_rad / max(np.max(np.abs(k1[:, 2])), 1e-300)),
            )
            dt = min(duration_s - t, lim)
            k2 = self.sim.velocity(f, q + dt * k1)
            q = q + 0.5 * dt * (k1 + k2)
            t += dt
        return q


def path_points(path: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points every ``spacing_m`` along a polyline ``(k, 2)`` (first and last included)."""
    path = np.asarray(path, float)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    n = max(int(math.ceil(s[-1] / spacing_m - 1e-9)), 1)
    ss = np.linspace(0.0, s[-1], n + 1)
    return np.column_stack([np.interp(ss, s, path[:, 0]), np.interp(ss, s, path[:, 1])])


def distance_to_polyline(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Shortest distance (m) of each point ``(n, 2)`` to the polyline ``(k, 2)``."""
    p = np.asarray(points, float)[:, None, :]
    a = np.asarray(path, float)[None, :-1, :]
    b = np.asarray(path, float)[None, 1:, :]
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0.0, 1.0)
    c = a + t[..., None] * ab
    return np.min(np.linalg.norm(p - c, axis=-1), axis=1)


# -- path tracking: every note at once, closed loop -------------------------------------------------


#: Defaults of the path tracker (measured on the ``chladni-notes`` paths, docs/chladni-modes.md).
TRACK_LOOKAHEAD_M = 4e-3
TRACK_RIDGE_M_S = 3e-3
TRACK_END_TOL_M = 5e-4
#: Stall window: the run stops ("stalled") when the summed distance of the parts to their path ends has
#: not shrunk by :data:`TRACK_STALL_M` over the last :data:`TRACK_STALL_NOTES` notes.  Ordinary runs gain
#: ~0.25 mm per note per part (the documented CLI example: 5-6 cm in 211 notes), so 50 notes without
#: 0.5 mm of gain is far outside them; a part held on a line it cannot leave (set-up 2's hinge, which is a
#: node of every note, see :func:`track_paths`) is caught after 50 notes instead of ``max_notes``.
TRACK_STALL_NOTES = 50
TRACK_STALL_M = 5e-4


@dataclass(frozen=True)
class FieldStack:
    """The library's force-density tables stacked, for evaluating every note at once.

    ``fx``, ``fy``: ``(K, ny * nx)`` N/m^2 at kappa = 1 on the shared grid of spacing ``1 / sx``,
    ``1 / sy`` (m) over the plate; ``kappa`` ``(K,)`` each note's factor (N s/m^3); ``origin_m``:
    plate-frame coordinates of the query frame.
    """

    fx: np.ndarray
    fy: np.ndarray
    kappa: np.ndarray
    nx: int
    ny: int
    sx: float
    sy: float
    origin_m: tuple[float, float]

    @classmethod
    def of(cls, library: NoteLibrary) -> FieldStack:
        """The stack of ``library`` (its stacked tables where it has them, else the fields' own stacked)."""
        tabs = [f._table() for f in library.fields]
        nx, ny, sx, sy = tabs[0][:4]
        if any(t[:4] != (nx, ny, sx, sy) for t in tabs) or len({f.origin_m for f in library.fields}) != 1:
            raise ValueError("the library's fields must share one table grid and frame")
        kappa = np.array([f.kappa for f in library.fields])
        if library.tables is not None and library.tables[0].shape == (len(tabs), nx * ny):
            fx, fy = library.tables  # the fields' tables are views of these rows: no copy
        else:
            fx, fy = np.stack([t[4] for t in tabs]), np.stack([t[5] for t in tabs])
        return cls(fx, fy, kappa, nx, ny, sx, sy, library.fields[0].origin_m)

    def density(self, points: np.ndarray) -> np.ndarray:
        """f of every note at points ``(P, 2)`` m (query frame) -> ``(K, P, 2)`` N/m^2 (bilinear, as
        :meth:`ModalField.force_density`)."""
        p = np.asarray(points, float).reshape(-1, 2) + np.asarray(self.origin_m)
        u, v = p[:, 0] * self.sx, p[:, 1] * self.sy
        i = np.clip(np.floor(u).astype(np.intp), 0, self.nx - 2)
        j = np.clip(np.floor(v).astype(np.intp), 0, self.ny - 2)
        tx, ty = u - i, v - j
        k = j * self.nx + i
        out = np.empty((self.fx.shape[0], len(p), 2))
        for c, g in enumerate((self.fx, self.fy)):
            a = g[:, k] + tx * (g[:, k + 1] - g[:, k])
            b = g[:, k + self.nx] + tx * (g[:, k + self.nx + 1] - g[:, k + self.nx])
            out[:, :, c] = a + ty * (b - a)
        out *= self.kappa[:, None, None]
        return out


@dataclass(frozen=True)
class PartSamples:
    """Fixed quadrature of n parts: cell centres ``points`` ``(P, 2)`` (m, each part's frame centred on
    its centre of area), ``weight`` ``(P,)`` m^2 (summing to each part's area), ``owner`` ``(P,)``."""

    points: np.ndarray
    weight: np.ndarray
    owner: np.ndarray
    count: int

    @classmethod
    def of(cls, parts: Sequence[PlanarPart], spacing_m: float = 1.5e-3) -> PartSamples:
        import shapely

        pts, wts, own = [], [], []
        for i, part in enumerate(parts):
            poly = part.shapely
            x0, y0, x1, y1 = poly.bounds
            xs = np.arange(x0 + 0.5 * spacing_m, x1, spacing_m)
            ys = np.arange(y0 + 0.5 * spacing_m, y1, spacing_m)
            gx, gy = (a.ravel() for a in np.meshgrid(xs, ys))
            inside = shapely.contains_xy(poly, gx, gy)
            p = np.column_stack([gx[inside], gy[inside]]) - part.centroid
            pts.append(p)
            wts.append(np.full(len(p), part.area_m2 / len(p)))
            own.append(np.full(len(p), i, dtype=np.intp))
        return cls(np.concatenate(pts), np.concatenate(wts), np.concatenate(own), len(parts))

    def wrenches(self, stack: FieldStack, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force ``(K, n, 2)`` N and moment about the centres ``(K, n)`` N m of every note on every part
        at ``poses`` ``(n, 3)`` (centre x, y m, yaw rad)."""
        q = np.asarray(poses, float)
        c, s = np.cos(q[self.owner, 2]), np.sin(q[self.owner, 2])
        r = np.column_stack(
            [c * self.points[:, 0] - s * self.points[:, 1], s * self.points[:, 0] + c * self.points[:, 1]]
        )
        f = stack.density(r + q[self.owner, :2]) * self.weight[:, None]  # (K, P, 2)
        onehot = np.zeros((len(self.owner), self.count))
        onehot[np.arange(len(self.owner)), self.owner] = 1.0
        force = np.einsum("kpc,pn->knc", f, onehot)
        moment = (f[:, :, 1] * r[:, 0] - f[:, :, 0] * r[:, 1]) @ onehot
        return force, moment


@dataclass
class PathState:
    """Progress of n parts along their paths: arc length ``s_m`` ``(n,)`` of each part's projection
    (never decreasing), the paths ``(k_i, 2)`` m."""

    paths: list[np.ndarray]
    s_m: np.ndarray

    @classmethod
    def start(cls, paths: Sequence[np.ndarray]) -> PathState:
        return cls([np.asarray(p, float) for p in paths], np.zeros(len(paths)))

    def lengths(self) -> np.ndarray:
        return np.array([np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)) for p in self.paths])

    def point_at(self, i: int, s: float) -> np.ndarray:
        p = self.paths[i]
        cum = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
        s = float(np.clip(s, 0.0, cum[-1]))
        return np.array([np.interp(s, cum, p[:, 0]), np.interp(s, cum, p[:, 1])])

    def project(self, i: int, xy: np.ndarray, window_m: float) -> float:
        """Arc length of the point of path ``i`` nearest ``xy`` within ``[s_i, s_i + window_m]`` (exact,
        per segment)."""
        p = self.paths[i]
        seg = np.diff(p, axis=0)
        ln = np.linalg.norm(seg, axis=1)
        cum = np.r_[0.0, np.cumsum(ln)]
        lo, hi = self.s_m[i], min(self.s_m[i] + window_m, cum[-1])
        t = np.sum((np.asarray(xy, float) - p[:-1]) * seg, axis=1) / np.maximum(ln * ln, 1e-300)
        s = np.clip(cum[:-1] + np.clip(t, 0.0, 1.0) * ln, lo, hi)  # per segment, clipped to the window
        s = np.clip(s, cum[:-1], cum[1:])
        ok = (s >= lo - 1e-12) & (s <= hi + 1e-12)
        if not ok.any():
            return float(lo)
        pts = p[:-1] + ((s - cum[:-1]) / np.maximum(ln, 1e-300))[:, None] * seg
        d = np.where(ok, np.hypot(*(pts - xy).T), np.inf)
        return float(s[np.argmin(d)])

    def carrots(self, xy: np.ndarray, lookahead_m: float, *, sync: bool = True) -> np.ndarray:
        """Advance the progress to the parts' projections ``xy`` ``(n, 2)`` and return the targets
        ``(n, 2)``.  ``sync``: every part's target is at the same fraction of its path, the least
        fraction reached plus ``lookahead_m`` over the longest path (so the parts arrive together and
        none has to be held still while another moves); else each path's point ``lookahead_m`` ahead
        of its own projection.  The ends at most."""
        for i in range(len(self.paths)):
            self.s_m[i] = self.project(i, xy[i], 4 * lookahead_m)
        lengths = self.lengths()
        if sync:
            done = np.divide(self.s_m, lengths, out=np.ones_like(lengths), where=lengths > 0)  # a point: done
            frac = float(np.min(done)) + lookahead_m / max(float(lengths.max()), 1e-300)
            ahead = frac * lengths
        else:
            ahead = self.s_m + lookahead_m
        return np.array([self.point_at(i, ahead[i]) for i in range(len(self.paths))])


class PathTracker:
    """Closed-loop path tracking with every note of a library (see ``docs/chladni-modes.md``).

    At the measured poses, the velocities V ``(2n, K)`` of every part under every note (fixed quadrature,
    :class:`PartSamples`, all notes at once); the wanted displacement D ``(2n,)`` towards each part's
    carrot; the durations tau >= 0 ``(K,)`` minimising ``|V tau - D|^2 + ridge^2 |tau|^2`` (non-negative
    least squares: notes can only be played forward), notes under ``tau_min_s`` dropped and the rest
    re-solved, each at most ``tau_max_s``.  The returned notes are played in turn; then the loop
    measures and plans again.  First-order sequence = sum of displacements while the moves are small
    (a few mm against field scales >= 40 mm).
    """

    def __init__(
        self,
        library: NoteLibrary,
        parts: Sequence[PlanarPart],
        *,
        model: FirstOrderModel | None = None,
        tau_min_s: float = 0.005,
        tau_max_s: float = 0.1,
        ridge_m: float = TRACK_RIDGE_M_S,
        max_group: int = 6,
        min_reach: float = 0.3,
    ) -> None:
        self.library = library
        self.parts = list(parts)
        self.model = model or planner_model()
        self.stack = FieldStack.of(library)
        self.samples = PartSamples.of(self.parts)
        fp = footprints_of(self.parts)
        self.area, self.polar = fp.area, fp.polar
        self.tau_min_s, self.tau_max_s = float(tau_min_s), float(tau_max_s)
        self.ridge_m = float(ridge_m)
        self.max_group = int(max_group)
        self.min_reach = float(min_reach)

    def rates(self, poses: np.ndarray) -> np.ndarray:
        """``(K, n, 3)`` pose rates (m/s, m/s, rad/s) of every part under every note at ``poses``."""
        force, moment = self.samples.wrenches(self.stack, poses)
        v = self.model.speed_m_s
        return np.concatenate(
            [v * force / self.area[None, :, None], (v * moment / self.polar[None, :])[..., None]], axis=2
        )

    def durations(self, poses: np.ndarray, wanted: np.ndarray, ridge_m: float | None = None) -> np.ndarray:
        """Durations ``(K,)`` s (mostly zero) whose summed first-order displacement best matches
        ``wanted`` ``(n, 2)`` m."""
        from scipy.optimize import nnls

        v = self.rates(poses)[:, :, :2].reshape(len(self.library), -1).T  # (2n, K)
        # ridge (m/s): a residual of ridge * tau (m) per note of tau s; keeps the note time short when D is unreachable
        lam = self.ridge_m if ridge_m is None else float(ridge_m)
        k_all = np.arange(v.shape[1])
        keep = k_all
        tau = np.zeros(v.shape[1])
        for _ in range(4):
            a = np.vstack([v[:, keep], lam * np.eye(len(keep))])
            b = np.r_[np.asarray(wanted, float).ravel(), np.zeros(len(keep))]
            x, _ = nnls(a, b, maxiter=50 * len(keep))
            big = x >= self.tau_min_s
            if big.all() or not big.any():
                break
            keep = keep[big] if big.sum() <= self.max_group else keep[np.argsort(-x)[: self.max_group]]
        tau[:] = 0.0
        tau[keep] = x
        best = int(np.argmax(tau))
        short = tau[best] < self.tau_min_s
        tau[tau < self.tau_min_s] = 0.0
        if short and tau[best] == 0.0 and np.max(x) >= 1e-3:  # only short notes wanted: the longest alone
            tau[best] = float(np.max(x))
        if np.count_nonzero(tau) > self.max_group:
            tau[np.argsort(-tau)[self.max_group :]] = 0.0
        return np.minimum(tau, self.tau_max_s)

    def group(self, poses: np.ndarray, wanted: np.ndarray) -> list[tuple[int, float]]:
        """The notes to play next: ``[(library index, duration s)]``, longest first (rounded to 1 ms)."""
        # where the wanted move is hard to reach the ridge shrinks it to a crawl (or to nothing): retry with
        # less of it (longer notes) until the first-order move covers at least ``min_reach`` of the wanted one
        v = self.rates(poses)[:, :, :2]
        w = np.asarray(wanted, float)
        for factor in (1.0, 0.1, 0.0):
            tau = self.durations(poses, wanted, self.ridge_m * factor)
            got = np.einsum("k,knc->nc", np.round(tau, 3), v)
            if np.any(np.round(tau, 3) > 0) and float(np.sum(got * w)) >= self.min_reach * float(np.sum(w * w)):
                break
        ks = np.flatnonzero(tau)
        ks = ks[np.argsort(-tau[ks])]
        return [(int(k), round(float(tau[k]), 3)) for k in ks if round(float(tau[k]), 3) > 0]


def wanted_moves(state: PathState, xy: np.ndarray, lookahead_m: float, *, sync: bool = True) -> np.ndarray:
    """Displacements ``(n, 2)`` m from the parts' centres ``xy`` to their carrots (``state`` advanced)."""
    return state.carrots(xy, lookahead_m, sync=sync) - xy


@dataclass(frozen=True)
class TrackPlan:
    """A path-tracking run: the notes, their library indices, the poses ``(k + 1, n, 3)`` (start, then
    after each note), the distance of every part to its path after each note ``(k, n)`` m."""

    notes: tuple[Note, ...]
    note_index: tuple[int, ...]
    poses: np.ndarray
    track_error_m: np.ndarray
    stop_reason: str

    @property
    def rms_m(self) -> float:
        return float(np.sqrt(np.mean(self.track_error_m**2))) if self.track_error_m.size else 0.0

    @property
    def max_m(self) -> float:
        return float(self.track_error_m.max()) if self.track_error_m.size else 0.0


def track_paths(
    tracker: PathTracker,
    predictor: NotePredictor,
    paths: Sequence[np.ndarray],
    *,
    start_poses: np.ndarray | None = None,
    lookahead_m: float = TRACK_LOOKAHEAD_M,
    max_notes: int = 400,
    end_tol_m: float = TRACK_END_TOL_M,
    stall_notes: int = TRACK_STALL_NOTES,
    stall_m: float = TRACK_STALL_M,
    measure=None,
) -> TrackPlan:
    """Closed-loop tracking of ``paths`` (each ``(k_i, 2)`` m, plant frame) from ``start_poses``
    ``(n, 3)`` (default: the path starts, yaw 0).

    ``measure(k, tau, poses) -> poses``: plays note ``k`` for ``tau`` s from ``poses`` and returns the
    measured poses (a MuJoCo plant in the scenario); default: the first-order prediction
    (:meth:`NotePredictor.predict`), i.e. the planner's own forecast of the closed loop.
    Stops (``stop_reason``) when every part is within ``end_tol_m`` of its path's end ("all paths
    done"), after ``max_notes`` notes ("max_notes"), or "stalled": no note is wanted, or the summed
    distance of the parts to their path ends (m) has not shrunk by ``stall_m`` below its best value
    over the last ``stall_notes`` notes (no progress along the paths).

    Set-up 2's hinge line (y = b/2, y = 0 in this frame) is a node of every note of its library: W = 0
    there for every mode of the hinged plate, so every averaged field f = -kappa grad|W|^2 = -2 kappa
    Re(conj(W) grad W) vanishes on it, and beside it points towards it (W ~ (y - b/2) g(x)).  A part
    reaches the hinge but no note takes it across: a path that crosses the hinge ends "stalled".
    """
    paths = [np.asarray(p, float) for p in paths]
    q = (
        np.column_stack([np.array([p[0] for p in paths]), np.zeros(len(paths))])
        if start_poses is None
        else np.array(start_poses, float)
    )
    play = measure or (lambda k, tau, poses: predictor.predict(k, poses, tau))
    state = PathState.start(paths)
    ends = np.array([p[-1] for p in paths])
    poses, notes, index, err = [q.copy()], [], [], []
    reason = "max_notes"
    best_m, best_at = float(np.sum(np.hypot(*(q[:, :2] - ends).T))), 0  # stall detection: summed distance to the ends
    while len(notes) < max_notes and reason == "max_notes":
        if np.all(np.hypot(*(q[:, :2] - ends).T) <= end_tol_m):
            reason = "all paths done"
            break
        group = tracker.group(q, wanted_moves(state, q[:, :2], lookahead_m))
        if not group:
            reason = "stalled"
            break
        for k, tau in group[: max_notes - len(notes)]:
            q = np.asarray(play(k, tau, q), float)
            notes.append(Note(float(tracker.library.freqs_hz[k]), tau))
            index.append(k)
            poses.append(q.copy())
            err.append([float(distance_to_polyline(q[i : i + 1, :2], p)[0]) for i, p in enumerate(paths)])
            left_m = float(np.sum(np.hypot(*(q[:, :2] - ends).T)))
            if left_m <= best_m - stall_m:
                best_m, best_at = left_m, len(notes)
            elif len(notes) - best_at >= stall_notes:
                reason = "stalled"
                break
    return TrackPlan(tuple(notes), tuple(index), np.stack(poses), np.array(err).reshape(-1, len(paths)), reason)
