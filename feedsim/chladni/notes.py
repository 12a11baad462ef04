"""Multi-part note control on one plate (after Zhou, Sariola, Latifi & Liimatainen, Nat. Commun. 7, 12764, 2016).

Several parts are moved independently with a single actuator by choosing, note after note, the
drive frequency whose averaged field best moves every part toward its own target.

Library (:func:`note_library`): the averaged fields f_k = -kappa_k nu_k grad|W_k|^2 of set-up 2
(the plate hinged about y = b/2, driven by the rod at :data:`LIBRARY_ROD_POINT`, off both of the
plate's mirror lines; :mod:`feedsim.chladni.modal_field`)
at ``count`` frequencies log-spaced over a band (default 64 notes, 8 .. 400 Hz).  Set-up 2 is used
because its drive point is off the plate's mirror line: set-up 1's base drive excites only modes
symmetric about y = b/2, so its fields move mirror-image parts mirror-symmetrically and cannot
steer them apart.  Each note is played at the drive level that makes its peak force density the
same (kappa_k chosen so that max |f_k| = 1 in the unit of the plant's unit fields), so the notes
differ in shape, not strength.  Fields are tabulated at 2 mm (bilinear; ~1e-3 of the peak).
Positions are in the ``models/chladni`` frame (origin at the plate centre) unless stated.

Motion model: the first-order simulator (:mod:`feedsim.chladni.firstorder`) with the plant's speed
``FIELD_SPEED_M_S`` (:mod:`feedsim.contact.chladni`): velocity = speed * F_k / A, spin = speed *
M_k / J.

Greedy planner (:func:`plan_notes`), cost C(P) = sum_i |p_i - t_i|^2 (m^2) over the parts' centres p_i
and targets t_i.  At each step:

1. for every note k, the velocities v_ik of all parts at their current (predicted) poses;
2. linearised look-ahead: C(tau) = sum_i |d_i + tau v_ik|^2 with d_i = p_i - t_i is quadratic in
   the duration tau; its minimiser tau_k = -sum d.v / sum |v|^2, clipped to [tau_min, tau_max], gives
   the predicted decrease Delta_k = C(0) - C(tau_k);
3. the notes are tried in order of Delta_k (best first, at most ``tries``): each is simulated with
   the first-order model for tau_k; the first whose simulated cost is lower than C(0) is played
   (appended to the plan, poses advanced);
4. when no single note lowers the cost (every field also pulls the parts to its own node lines), a
   two-note look-ahead: for the ``pairs`` best first notes, simulated, the best second note by the
   same linearisation; the pair is played if its simulated cost is below C(0) (the intermediate
   cost may rise);
5. stop when neither exists, when C <= ``tol_m``^2 * N, or after ``max_notes`` notes.

The plan's notes (frequency, duration) and the predicted poses after every note are returned; a
MuJoCo rollout of the same notes is what ``scenarios/chladni_notes.py`` compares them with.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from feedsim.chladni.firstorder import FirstOrderModel, FirstOrderSimulator
from feedsim.chladni.interaction import footprints_of
from feedsim.chladni.modal_field import DEFAULT_ROD_FORCE_N, Drive, ModalField, forced_response
from feedsim.chladni.plate import DEFAULT_PLATE, Plate
from feedsim.contact.chladni import FIELD_SPEED_M_S
from feedsim.planar import PlanarPart

LIBRARY_SETUP = 2
LIBRARY_BAND_HZ = (8.0, 400.0)
LIBRARY_COUNT = 64
LIBRARY_SPACING_M = 2e-3
#: The rod's point for the library (plate frame, m): off both mirror lines of the plate.  With the rod
#: at (L/2, b/4) (the figures' default) every field is symmetric about x = L/2, so a part on that
#: line gets no force across it; measured on the CLI example below, the greedy planner then stalls
#: with the parts 18, 32 and 14 mm from their targets, against 14, 11 and 18 mm with this point.
LIBRARY_ROD_POINT = (0.18, 0.07)


@dataclass(frozen=True)
class Note:
    """One played note: drive frequency (Hz) and duration (s)."""

    freq_hz: float
    duration_s: float


@dataclass(frozen=True)
class NoteLibrary:
    """Unit-peak averaged fields, one per frequency, in the ``models/chladni`` frame."""

    freqs_hz: np.ndarray
    fields: tuple[ModalField, ...]
    setup: int
    plate: Plate

    def __len__(self) -> int:
        return len(self.fields)


def _library_drive(setup: int) -> Drive | None:
    return Drive("point", DEFAULT_ROD_FORCE_N, LIBRARY_ROD_POINT) if setup == 2 else None


def note_library(
    setup: int = LIBRARY_SETUP,
    band_hz: tuple[float, float] = LIBRARY_BAND_HZ,
    count: int = LIBRARY_COUNT,
    plate: Plate = DEFAULT_PLATE,
) -> NoteLibrary:
    """``count`` notes log-spaced over ``band_hz`` (Hz) of ``setup``, each scaled to unit peak density."""
    freqs = np.geomspace(band_hz[0], band_hz[1], count)
    fields = []
    for f in freqs:
        resp = forced_response(setup, float(f), plate, drive=_library_drive(setup))
        base = ModalField(resp, 1.0, rtol=1e-3, table_spacing_m=LIBRARY_SPACING_M)
        fields.append(base.scaled(1.0 / base.peak_density()).centred())
    fields = [ModalField(**{**fl.__dict__, "name": f"note {f:.2f} Hz"}) for fl, f in zip(fields, freqs, strict=True)]
    return NoteLibrary(freqs, tuple(fields), setup, plate)


@lru_cache(maxsize=2)
def default_library() -> NoteLibrary:
    """The default 64-note library of set-up 2 (cached)."""
    return note_library()


@dataclass(frozen=True)
class NotePlan:
    """A greedy plan: ``notes``, ``note_index`` into the library, predicted ``poses`` ``(k + 1, n, 3)``
    (start, then after each note; centres m in the plant frame, yaw rad), costs (m^2) per step."""

    notes: tuple[Note, ...]
    note_index: tuple[int, ...]
    poses: np.ndarray
    costs: np.ndarray
    stop_reason: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def final_positions(self) -> np.ndarray:
        return self.poses[-1, :, :2]

    @property
    def cost_initial(self) -> float:
        return float(self.costs[0])

    @property
    def cost_final(self) -> float:
        return float(self.costs[-1])


def cost(positions: np.ndarray, targets: np.ndarray) -> float:
    """C = sum_i |p_i - t_i|^2 (m^2)."""
    d = np.asarray(positions, float)[:, :2] - np.asarray(targets, float)
    return float(np.sum(d * d))


def planner_model(speed_m_s: float = FIELD_SPEED_M_S) -> FirstOrderModel:
    """The planner's first-order model at ``speed_m_s`` (m/s in a unit-peak field).

    Heun steps of up to 25 % of a part's radius (3.5-6 mm for the built-ins): the library's fields
    vary over >= 40 mm (a quarter wavelength at 400 Hz), so the step error stays well below a
    millimetre over a note (the scenario checks the predictions against MuJoCo).
    """
    return FirstOrderModel(speed_m_s=speed_m_s, max_move_frac=0.25, max_turn_rad=0.1)


class NotePlanner:
    """Greedy note selection for the parts ``parts`` (see the module docstring)."""

    def __init__(
        self,
        library: NoteLibrary,
        parts: Sequence[PlanarPart],
        *,
        model: FirstOrderModel | None = None,
        tau_min_s: float = 0.02,
        tau_max_s: float = 2.0,
        tries: int = 6,
        pairs: int = 8,
    ) -> None:
        self.library = library
        self.parts = list(parts)
        self.model = model or planner_model()
        self.sim = FirstOrderSimulator(footprints_of(self.parts), self.model)
        self.tau_min_s = float(tau_min_s)
        self.tau_max_s = float(tau_max_s)
        self.tries = int(tries)
        self.pairs = int(pairs)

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

    def _candidates(self, poses: np.ndarray, targets: np.ndarray):
        """Per note: linearised best duration ``tau`` (K,) and predicted cost (K,) at ``poses``."""
        c0 = cost(poses, targets)
        d = poses[:, :2] - targets
        v = self.rates(poses)[:, :, :2]  # (K, n, 2)
        dv = np.einsum("knc,nc->k", v, d)
        vv = np.einsum("knc,knc->k", v, v)
        tau = np.clip(-dv / np.maximum(vv, 1e-300), self.tau_min_s, self.tau_max_s)
        return tau, c0 + 2 * tau * dv + tau * tau * vv

    def step(self, poses: np.ndarray, targets: np.ndarray) -> list[tuple[int, float, np.ndarray]] | None:
        """The next move: one note ``[(k, tau, predicted poses)]`` that lowers the cost or, when no single
        note does, a pair of notes that does (two-note look-ahead, :attr:`pairs` first notes tried);
        None when neither exists."""
        c0 = cost(poses, targets)
        tau, predicted = self._candidates(poses, targets)
        order = np.argsort(predicted)
        for k in order[: self.tries]:
            if predicted[k] >= c0:
                break
            q = self.predict(int(k), poses, float(tau[k]))
            if cost(q, targets) < c0:
                return [(int(k), float(tau[k]), q)]
        best = None
        for k in order[: self.pairs]:
            q1 = self.predict(int(k), poses, float(tau[k]))
            tau2, pred2 = self._candidates(q1, targets)
            k2 = int(np.argmin(pred2))
            if pred2[k2] < c0 and (best is None or pred2[k2] < best[0]):
                best = (float(pred2[k2]), int(k), float(tau[k]), q1, k2, float(tau2[k2]))
        if best is not None:
            _, k, t1, q1, k2, t2 = best
            q2 = self.predict(k2, q1, t2)
            if cost(q2, targets) < c0:
                return [(k, t1, q1), (k2, t2, q2)]
        return None


def plan_notes(
    library: NoteLibrary,
    parts: Sequence[PlanarPart],
    starts: Sequence[Sequence[float]],
    targets: Sequence[Sequence[float]],
    *,
    max_notes: int = 60,
    tol_m: float = 1e-3,
    frame: str = "plate",
    planner: NotePlanner | None = None,
) -> NotePlan:
    """Greedy plan moving ``parts`` from ``starts`` to ``targets`` (``(n, 2)`` m; ``frame`` "plate":
    plate frame, origin at a corner - the CLI's; "plant": the ``models/chladni`` frame).  The returned
    poses are in the same frame as the inputs."""
    offset = np.zeros(2)
    if frame == "plate":
        offset = np.array([0.5 * library.plate.length_m, 0.5 * library.plate.width_m])
    elif frame != "plant":
        raise ValueError(f"frame must be 'plate' or 'plant', got {frame!r}")
    p = planner or NotePlanner(library, parts)
    q = np.column_stack([np.asarray(starts, float) - offset, np.zeros(len(starts))])
    t = np.asarray(targets, float) - offset
    poses = [q.copy()]
    costs = [cost(q, t)]
    notes: list[Note] = []
    index: list[int] = []
    reason = "max_notes"
    while True:
        if costs[-1] <= tol_m * tol_m * len(parts):
            reason = "converged"
            break
        if len(notes) >= max_notes:
            break
        nxt = p.step(q, t)
        if nxt is None:
            reason = "no note or pair of notes lowers the cost"
            break
        if len(notes) + len(nxt) > max_notes:  # a pair with one note left: its first note alone may not help
            break
        for k, tau, q in nxt:
            notes.append(Note(float(library.freqs_hz[k]), round(tau, 6)))
            index.append(k)
            poses.append(q.copy())
            costs.append(cost(q, t))
    arr = np.stack(poses)
    arr[:, :, :2] += offset
    return NotePlan(tuple(notes), tuple(index), arr, np.array(costs), reason)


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
