"""Force fields as values (source paper section 6.1): squeeze fields, ``f + g`` and ``f * g``.

A *field* is a force density over the plate plane (N/m^2).  It answers two questions, both
pure (no MuJoCo): its value at points (:meth:`Field.value`) and its net force and moment over
footprints (:meth:`Field.wrench`, the :class:`feedsim.sim.force_fields.PlanarField`
protocol, so a field object can be handed straight to the MuJoCo field hook).

- :class:`SqueezeField`: unit squeeze field (Definition 1) with its squeeze line at any angle
  through any point: ``f(z) = -magnitude * sign(n . (z - point)) n``, 0 on the line, ``n`` the
  line's unit normal.  ``angle`` is the line's direction, rad CCW from the x axis.
- ``f + g`` (:class:`SumField`): pointwise superposition.
- ``f * g`` (:class:`FieldSequence`): f, then g (each run until the part settles).  A sequence
  is not a field; it is what a plan executes.

Frame: the plate frame of the grammar planner (x, y in metres, origin where the paper's
vocabulary puts it, section 6.2; in ``models/chladni`` the plate centre).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from feedsim.chladni import interaction
from feedsim.errors import InputError

PAPER_UNIT_M = 0.02  # 1 unit of the paper's section 6.2 figures, metres (issue 10)


class Field:
    """Base class: a planar force density (N/m^2) with superposition and sequencing."""

    name: str = ""

    def value(self, points: np.ndarray) -> np.ndarray:
        """Field at ``points`` ``(N, 2)`` m: ``(N, 2)`` N/m^2."""
        raise NotImplementedError

    def wrench(
        self, p0: np.ndarray, p1: np.ndarray, owner: np.ndarray, centres: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Net force ``(n, 2)`` N and moment about ``centres`` ``(n,)`` N m over footprints
        (see :class:`feedsim.sim.force_fields.PlanarField`)."""
        raise NotImplementedError

    def regions(self, extent_m: float = 10.0) -> list[tuple[Polygon, np.ndarray]]:
        """Piecewise-constant description ``[(region, vector)]`` inside the square
        ``[-extent, extent]^2`` (for exact shapely clipping, :func:`interaction.piecewise_wrench`)."""
        raise NotImplementedError

    def __add__(self, other: Field) -> SumField:
        if not isinstance(other, Field):
            return NotImplemented
        terms = (*_terms(self), *_terms(other))
        return SumField(terms, name=f"{self.name}+{other.name}")

    def __mul__(self, other: Field | FieldSequence) -> FieldSequence:
        return FieldSequence((self,)) * other


def _terms(f: Field) -> tuple[Field, ...]:
    return f.terms if isinstance(f, SumField) else (f,)


@dataclass(frozen=True)
class SqueezeField(Field):
    """Unit squeeze field with squeeze line through ``point`` at direction ``angle``.

    Attributes:
        angle: line direction, rad CCW from the x axis (the field is the same for angle + pi).
        point: ``(2,)`` a point on the line, m.
        magnitude: force density away from the line, N/m^2 (1 for the unit field).
        name: label (``"A"``).
    """

    angle: float
    point: tuple[float, float] = (0.0, 0.0)
    magnitude: float = 1.0
    name: str = ""

    def __post_init__(self) -> None:
        vals = [self.angle, *self.point, self.magnitude]
        if not all(math.isfinite(float(v)) for v in vals):
            raise ValueError(f"squeeze field {self.name!r}: angle, point and magnitude must be finite")
        object.__setattr__(self, "point", (float(self.point[0]), float(self.point[1])))

    @property
    def direction(self) -> np.ndarray:
        """``(2,)`` unit vector along the line."""
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    @property
    def normal(self) -> np.ndarray:
        """``(2,)`` unit normal (the direction rotated by +pi/2)."""
        return np.array([-math.sin(self.angle), math.cos(self.angle)])

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance ``(N,)`` m of ``points`` ``(N, 2)`` from the line (along :attr:`normal`)."""
        q = np.asarray(points, dtype=float).reshape(-1, 2) - np.asarray(self.point)
        return q @ self.normal

    def value(self, points: np.ndarray) -> np.ndarray:
        d = self.distance(points)
        return -self.magnitude * np.sign(d)[:, None] * self.normal[None, :]

    def wrench(self, p0, p1, owner, centres):
        return interaction.squeeze_wrench(p0, p1, owner, centres, np.asarray(self.point), self.normal, self.magnitude)

    def wrench_at_poses(self, fp, poses):
        """Fast path: wrench on footprints ``fp`` at ``poses`` ``(n, 3)`` (body-frame clipping)."""
        return interaction.squeeze_wrench_at_poses(fp, poses, np.asarray(self.point), self.normal, self.magnitude)

    def line_tuple(self) -> tuple[float, float, float, float, float]:
        """``(px, py, nx, ny, magnitude)`` as Python floats (the scalar kernel's line)."""
        n = self.normal
        return (self.point[0], self.point[1], float(n[0]), float(n[1]), float(self.magnitude))

    def wrench_lists(self, fp, poses):
        """Scalar fast path for a few footprints: ``[(fx, fy, moment), ...]`` (see ``force_fields``)."""
        if len(fp.owner) > interaction.SMALL_EDGES:
            f, m = self.wrench_at_poses(fp, np.asarray(poses, dtype=float).reshape(-1, 3))
            return [(a, b, c) for (a, b), c in zip(f.tolist(), m.tolist(), strict=True)]
        return interaction.squeeze_wrench_lists(fp, poses, [self.line_tuple()])

    def regions(self, extent_m: float = 10.0):
        e = float(extent_m)
        t, n, p = self.direction, self.normal, np.asarray(self.point)
        big = 4.0 * e + 2.0 * float(np.hypot(*p))
        pos = Polygon([p - big * t, p + big * t, p + big * t + big * n, p - big * t + big * n])
        neg = Polygon([p - big * t, p - big * t - big * n, p + big * t - big * n, p + big * t])
        box = Polygon([(-e, -e), (e, -e), (e, e), (-e, e)])
        return [(pos.intersection(box), -self.magnitude * n), (neg.intersection(box), self.magnitude * n)]

    def line_intersection(self, other: SqueezeField) -> np.ndarray:
        """``(2,)`` point where this line meets ``other``'s (raises ``ValueError`` if parallel)."""
        t1, t2 = self.direction, other.direction
        den = t1[0] * t2[1] - t1[1] * t2[0]
        if abs(den) < 1e-12:
            raise ValueError(f"squeeze lines {self.name!r} and {other.name!r} are parallel")
        dp = np.asarray(other.point) - np.asarray(self.point)
        s = (dp[0] * t2[1] - dp[1] * t2[0]) / den
        return np.asarray(self.point) + s * t1

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "type": "squeeze", "angle": self.angle, "point": list(self.point)}


@dataclass(frozen=True)
class SumField(Field):
    """Pointwise superposition ``f + g + ...`` of fields (section 6.1)."""

    terms: tuple[Field, ...]
    name: str = ""

    def value(self, points):
        return sum(f.value(points) for f in self.terms)

    def wrench(self, p0, p1, owner, centres):
        force = np.zeros((len(centres), 2))
        moment = np.zeros(len(centres))
        for f in self.terms:
            fo, mo = f.wrench(p0, p1, owner, centres)
            force += fo
            moment += mo
        return force, moment

    def wrench_at_poses(self, fp, poses):
        """Sum of the terms' wrenches at ``poses`` (their fast paths where they have one)."""
        if len(fp.owner) <= interaction.SMALL_EDGES and all(type(f) is SqueezeField for f in self.terms):
            return interaction.squeeze_wrench_small(
                fp,
                np.asarray(poses, dtype=float).reshape(-1, 3),
                [f.point for f in self.terms],
                [f.normal for f in self.terms],
                [f.magnitude for f in self.terms],
            )
        force = np.zeros((len(poses), 2))
        moment = np.zeros(len(poses))
        for f in self.terms:
            if hasattr(f, "wrench_at_poses"):
                fo, mo = f.wrench_at_poses(fp, poses)
            else:
                p0, p1 = fp.placed(poses[:, :2], poses[:, 2])
                fo, mo = f.wrench(p0, p1, fp.owner, poses[:, :2])
            force += fo
            moment += mo
        return force, moment

    def wrench_lists(self, fp, poses):
        """Scalar fast path (squeeze terms only; otherwise the array path)."""
        if len(fp.owner) <= interaction.SMALL_EDGES and all(type(f) is SqueezeField for f in self.terms):
            return interaction.squeeze_wrench_lists(fp, poses, [f.line_tuple() for f in self.terms])
        f, m = self.wrench_at_poses(fp, np.asarray(poses, dtype=float).reshape(-1, 3))
        return [(a, b, c) for (a, b), c in zip(f.tolist(), m.tolist(), strict=True)]

    def regions(self, extent_m: float = 10.0):
        # overlay: every combination of the terms' pieces, with the vectors summed
        pieces = [
            (
                Polygon([(-extent_m, -extent_m), (extent_m, -extent_m), (extent_m, extent_m), (-extent_m, extent_m)]),
                np.zeros(2),
            )
        ]
        for f in self.terms:
            nxt = []
            for reg, vec in pieces:
                for r2, v2 in f.regions(extent_m):
                    g = reg.intersection(r2)
                    if g.area > 0:
                        nxt.append((g, vec + v2))
            pieces = nxt
        return pieces


class SqueezeBatch(Field):
    """One squeeze field per footprint (vectorised planning: many poses, each in its own field).

    Args:
        fields: ``n`` squeeze fields, field k acting on footprint k only.
    """

    def __init__(self, fields: Sequence[SqueezeField]) -> None:
        self.fields = tuple(fields)
        self.name = "batch"
        self.points = np.array([f.point for f in self.fields], dtype=float).reshape(-1, 2)
        self.normals = np.array([f.normal for f in self.fields], dtype=float).reshape(-1, 2)
        self.magnitudes = np.array([f.magnitude for f in self.fields], dtype=float)

    def subset(self, idx: np.ndarray) -> SqueezeBatch:
        """The batch for footprints ``idx`` (renumbered in that order)."""
        return SqueezeBatch([self.fields[i] for i in np.asarray(idx, dtype=int)])

    def wrench(self, p0, p1, owner, centres):
        if len(centres) != len(self.fields):
            raise ValueError(f"batch of {len(self.fields)} fields for {len(centres)} footprints")
        return interaction.squeeze_wrench(p0, p1, owner, centres, self.points, self.normals, self.magnitudes)

    def wrench_at_poses(self, fp, poses):
        """Fast path: wrench on footprints ``fp`` at ``poses`` ``(n, 3)`` (body-frame clipping)."""
        return interaction.squeeze_wrench_at_poses(fp, poses, self.points, self.normals, self.magnitudes)


@dataclass(frozen=True)
class FieldSequence:
    """Fields applied one after another, ``f * g`` (section 6.1); each until the part settles."""

    steps: tuple[Field, ...]

    @property
    def name(self) -> str:
        return "".join(f.name for f in self.steps)

    def __mul__(self, other: Field | FieldSequence) -> FieldSequence:
        if isinstance(other, FieldSequence):
            return FieldSequence((*self.steps, *other.steps))
        if isinstance(other, Field):
            return FieldSequence((*self.steps, other))
        return NotImplemented

    def __len__(self) -> int:
        return len(self.steps)


def paper_vocabulary(unit_m: float = PAPER_UNIT_M) -> dict[str, SqueezeField]:
    """The unit squeeze fields of section 6.2 (Figs. 18 and 22) with 1 paper unit = ``unit_m``.

    A: line at 0 deg through (0, 2 u); B: 90 deg through (3 u, 0); C: 60 deg and D: 150 deg
    through the origin; F: vertical line x = -3 u; G: horizontal line y = -2 u.
    """
    u = float(unit_m)
    return {
        "A": SqueezeField(0.0, (0.0, 2 * u), name="A"),
        "B": SqueezeField(math.pi / 2, (3 * u, 0.0), name="B"),
        "C": SqueezeField(math.radians(60.0), (0.0, 0.0), name="C"),
        "D": SqueezeField(math.radians(150.0), (0.0, 0.0), name="D"),
        "F": SqueezeField(math.pi / 2, (-3 * u, 0.0), name="F"),
        "G": SqueezeField(0.0, (0.0, -2 * u), name="G"),
    }


FIELD_TYPES = ("squeeze",)


def fields_from_obj(obj: Any, where: str = "fields") -> dict[str, SqueezeField]:
    """Fields from ``{"fields": [{"name", "type": "squeeze", "angle", "point": [x, y]}, ...]}``.

    Raises:
        InputError: malformed document, missing keys, unknown type, non-finite numbers,
            duplicate or empty names.
    """
    if not isinstance(obj, Mapping) or "fields" not in obj:
        raise InputError(f'{where}: expected an object with a "fields" list')
    items = obj["fields"]
    if not isinstance(items, list) or not items:
        raise InputError(f'{where}: "fields" must be a non-empty list')
    out: dict[str, SqueezeField] = {}
    for i, it in enumerate(items):
        at = f"{where}: field {i}"
        if not isinstance(it, Mapping):
            raise InputError(f"{at}: expected an object")
        for key in ("name", "type", "angle", "point"):
            if key not in it:
                raise InputError(f"{at}: missing key {key!r}")
        name = it["name"]
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"{at}: name must be a non-empty string")
        if name in out:
            raise InputError(f"{at}: duplicate field name {name!r}")
        if it["type"] not in FIELD_TYPES:
            raise InputError(f"{at} ({name}): unknown field type {it['type']!r} (known: {', '.join(FIELD_TYPES)})")
        angle = _finite(it["angle"], f"{at} ({name}): angle")
        pt = it["point"]
        if not isinstance(pt, (list, tuple)) or len(pt) != 2:
            raise InputError(f"{at} ({name}): point must be [x, y] in metres")
        x = _finite(pt[0], f"{at} ({name}): point x")
        y = _finite(pt[1], f"{at} ({name}): point y")
        mag = _finite(it.get("magnitude", 1.0), f"{at} ({name}): magnitude")
        if mag <= 0:
            raise InputError(f"{at} ({name}): magnitude must be positive, got {mag}")
        out[name] = SqueezeField(angle, (x, y), mag, name=name)
    return out


def _finite(v: Any, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{what} must be a number, got {v!r}")
    f = float(v)
    if not math.isfinite(f):
        raise InputError(f"{what} must be finite, got {v!r}")
    return f


def load_fields(path: str | Path) -> dict[str, SqueezeField]:
    """Fields from a FIELDS.json file (see :func:`fields_from_obj`); InputError on any problem."""
    p = Path(path)
    where = f"fields file {p}"
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{where}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise InputError(f"{where}: not UTF-8 text") from None
    try:
        obj = json.loads(text, parse_constant=lambda c: float(c))
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}") from None
    return fields_from_obj(obj, where)


def fields_to_obj(fields: Iterable[SqueezeField]) -> dict[str, Any]:
    """The FIELDS.json document of ``fields``."""
    return {"fields": [f.to_dict() for f in fields]}
