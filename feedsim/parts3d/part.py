"""The :class:`Part3D` type: a closed triangle mesh with mass properties.

Frame: the part's own frame is the frame its mesh vertices are written in
(metres).  The centre of mass defaults to that of a uniform-density solid.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import trimesh

from feedsim.errors import InputError
from feedsim.parts3d.limits import MIN_MASS_KG, MIN_PRINCIPAL_INERTIA_KG_M2

JOGGLE_ABOVE_VERTICES = 5_000  # larger non-convex meshes: hull triangulated on a joggled copy (see _joggled_hull)
JOGGLE_RELATIVE = 1e-9  # joggle, relative to the part's bounding-box diagonal
DEFAULT_DENSITY_KG_M3 = 1200.0  # a typical engineering plastic (ABS/nylon ~1050-1150, POM ~1400)


@dataclass(frozen=True, eq=False)
class Part3D:
    """A rigid part.

    Attributes:
        name: built-in name or the mesh file's stem.
        mesh: closed, consistently oriented triangle mesh in the part frame, metres.
        com: centre of mass in the part frame, shape (3,), metres.
        density_kg_m3: uniform density used for the mass and inertia.
        source: where the part came from (``builtin`` or the file path).
    """

    name: str
    mesh: trimesh.Trimesh
    com: np.ndarray
    density_kg_m3: float = DEFAULT_DENSITY_KG_M3
    source: str = "builtin"
    _extra: dict = field(default_factory=dict, repr=False)

    @cached_property
    def mass_kg(self) -> float:
        """Mass of the uniform solid, kg."""
        return float(self.mesh.volume * self.density_kg_m3)

    @cached_property
    def inertia_com(self) -> np.ndarray:
        """Inertia tensor about ``com`` in part-frame axes, shape (3, 3), kg m^2.

        Uses the uniform solid's inertia about its own centroid, shifted to ``com``
        by the parallel-axis theorem when a different centre of mass was given.
        """
        inertia = np.asarray(self.mesh.moment_inertia, dtype=float) * self.density_kg_m3
        d = np.asarray(self.com) - np.asarray(self.mesh.center_mass)
        if np.any(d):
            inertia = inertia + self.mass_kg * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        return inertia

    @cached_property
    def hull(self) -> trimesh.Trimesh:
        """The convex hull of the mesh (part frame, metres): the mesh itself when it is convex."""
        hull = convex_hull(self.mesh)
        if hull is not self.mesh and len(self.mesh.vertices) > JOGGLE_ABOVE_VERTICES:
            self._extra.setdefault("notes", []).append(
                f"convex hull of {len(self.mesh.vertices)} vertices triangulated by qhull on a copy joggled by "
                f"{JOGGLE_RELATIVE:g} of the part's size (qhull is quadratic on cocircular points); "
                "stable-pose heights change by less than that"
            )
        return hull

    @cached_property
    def is_convex(self) -> bool:
        """True when the mesh equals its convex hull (volume within 1e-6 relative)."""
        return bool(abs(self.hull.volume - self.mesh.volume) <= 1e-6 * self.mesh.volume)

    @property
    def notes(self) -> list[str]:
        """Plain-language remarks on how the part is modelled (e.g. hull collision for a huge mesh)."""
        from feedsim.parts3d.limits import COACD_MAX_FACES

        notes = list(self._extra.get("notes", ()))
        if len(self.mesh.faces) > COACD_MAX_FACES and not self.is_convex:
            notes.append(
                f"{len(self.mesh.faces)} faces is above the limit of {COACD_MAX_FACES} for non-convex parts in a "
                "simulation (coacd decomposition); its stable poses are computed, simulations refuse it"
            )
        return notes

    @cached_property
    def digest(self) -> str:
        """SHA-256 of the vertices and faces: the cache key of derived data."""
        h = hashlib.sha256()
        h.update(np.ascontiguousarray(self.mesh.vertices, dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(self.mesh.faces, dtype=np.int64).tobytes())
        return h.hexdigest()

    def describe(self) -> dict:
        """A JSON-ready summary (``feedsim parts``)."""
        lo, hi = self.mesh.bounds
        return {
            "name": self.name,
            "kind": "3d",
            "source": self.source,
            "vertices": int(len(self.mesh.vertices)),
            "faces": int(len(self.mesh.faces)),
            "volume_m3": float(self.mesh.volume),
            "mass_kg": self.mass_kg,
            "com": [float(c) for c in self.com],
            "extent_m": [float(e) for e in hi - lo],
            "convex": self.is_convex,
            "notes": self.notes,
        }


def make_part(
    name: str,
    mesh: trimesh.Trimesh,
    *,
    source: str = "builtin",
    com: np.ndarray | None = None,
    density_kg_m3: float = DEFAULT_DENSITY_KG_M3,
) -> Part3D:
    """Validate ``mesh`` and build a :class:`Part3D`.

    Raises:
        InputError: the mesh is empty, not closed, has non-finite vertices or zero
            volume, holds separate solids, or ``com`` lies outside its convex hull.
    """
    where = f"part {source}" if source != "builtin" else f"part {name!r}"
    if not np.all(np.isfinite(mesh.vertices)):
        raise InputError(f"{where}: mesh has non-finite vertex coordinates (NaN or infinity)")
    if len(mesh.faces) < 4 or len(mesh.vertices) < 4:
        raise InputError(f"{where}: mesh has {len(mesh.faces)} faces; a solid needs at least 4")
    if not mesh.is_watertight:
        raise InputError(f"{where}: mesh is not closed (watertight); mass properties are undefined")
    if not mesh.is_winding_consistent:
        raise InputError(f"{where}: mesh faces are not consistently oriented")
    if mesh.volume < 0:
        mesh.invert()
    if not mesh.volume > 1e-15:
        raise InputError(f"{where}: mesh has zero volume")
    if mesh.body_count > 1:
        _check_one_body(mesh, where)
    if com is None:
        com_arr = np.asarray(mesh.center_mass, dtype=float)
    else:
        com_arr = np.asarray(com, dtype=float).reshape(3)
        if not np.all(np.isfinite(com_arr)):
            raise InputError(f"{where}: centre of mass must be finite")
        hull = convex_hull(mesh)
        if np.any(np.einsum("ij,ij->i", hull.face_normals, com_arr - hull.triangles[:, 0]) > 1e-12):
            raise InputError(f"{where}: centre of mass {com_arr.tolist()} lies outside the part's convex hull")
    if not (np.isfinite(density_kg_m3) and density_kg_m3 > 0):
        raise InputError(f"{where}: density must be > 0")
    part = Part3D(name=name, mesh=mesh, com=com_arr, density_kg_m3=float(density_kg_m3), source=source)
    _check_simulatable(part, where)
    return part


def _check_one_body(mesh: trimesh.Trimesh, where: str) -> None:
    """Refuse a mesh of separate solids: every shell must lie within the largest one's hull.

    Nested shells (a part with an internal cavity) are one rigid body; two boxes side by side
    in one file are two parts, whose "stable poses" and floor features would be those of a
    rigid pair that no feeder ever sees.
    """
    shells = mesh.split(only_watertight=False)
    outer = max(shells, key=lambda m: abs(m.volume))
    hull = convex_hull(outer)
    scale = float(np.linalg.norm(np.ptp(outer.vertices, axis=0)))
    normals = np.asarray(hull.face_normals)
    offsets = np.einsum("fj,fj->f", normals, hull.triangles[:, 0])
    apart = 0
    for shell in shells:
        if shell is outer:
            continue
        v = np.asarray(shell.vertices, dtype=float)
        outside = any(
            np.any(v[i : i + 4096] @ normals.T - offsets > 1e-9 * scale) for i in range(0, len(v), 4096)
        )
        apart += bool(outside)
    if apart:
        raise InputError(
            f"{where}: mesh holds {apart + 1} separate solids (shells outside the largest one's hull); "
            "a part is one rigid body: export one part per file"
        )


def convex_hull(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The convex hull of a closed mesh; the mesh itself (no qhull) when it is already convex.

    A closed, connected, consistently oriented mesh whose every edge is convex (trimesh's
    ``is_convex``, a vectorised O(F) test) is its own hull, so the result does not change;
    skipping qhull matters for meshes with 10^5 faces, all of them on the hull.
    """
    try:
        if _is_convex_surface(mesh):
            return mesh
    except Exception:  # noqa: BLE001 - fall back to qhull on any degenerate adjacency
        pass
    if len(mesh.vertices) > JOGGLE_ABOVE_VERTICES:
        return _joggled_hull(np.asarray(mesh.vertices, dtype=float))
    return mesh.convex_hull


def _joggled_hull(v: np.ndarray) -> trimesh.Trimesh:
    """Convex hull of ``v`` (N, 3) whose triangles come from qhull on a slightly joggled copy.

    qhull slows down quadratically on many cocircular or coplanar points (the caps of a finely
    tessellated cylinder: 111 s for 80k points); joggling them by 1e-9 of the size (seeded, so
    reproducible) removes the degeneracy (0.09 s for 20k).  The hull is that of the joggled
    copy (heights change by <= 1e-9 of the size, far below any tolerance feedsim uses); each
    triangle is oriented outwards from the hull's centre.
    """
    from scipy.spatial import ConvexHull

    scale = float(np.linalg.norm(np.ptp(v, axis=0)))
    rng = np.random.default_rng(0)
    vj = v + rng.uniform(-1.0, 1.0, size=v.shape) * JOGGLE_RELATIVE * scale
    faces = ConvexHull(vj, qhull_options="Qt").simplices
    used = np.unique(faces)
    centre = vj[used].mean(axis=0)
    a, b, c = vj[faces[:, 0]], vj[faces[:, 1]], vj[faces[:, 2]]
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), a - centre) < 0
    faces[inward] = faces[inward][:, [0, 2, 1]]
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    # The joggled coordinates: strictly convex, no zero-area slivers where cocircular points met.
    return trimesh.Trimesh(vj[used], remap[faces], process=False)


def _is_convex_surface(mesh: trimesh.Trimesh) -> bool:
    """Whether a mesh is the boundary of a convex solid (O(F), no qhull).

    One closed, consistently oriented shell of genus 0 (Euler number 2) whose every edge is
    convex: the unshared vertex of each face lies on or below its neighbour's plane, to
    1e-10 of the part's size.  trimesh's own ``is_convex`` uses an absolute 1e-5 (10 um for
    parts in metres), which passes a finely tessellated concave wall (an annulus' bore).
    """
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.body_count == 1):
        return False
    if mesh.euler_number != 2:
        return False
    scale = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    proj = np.asarray(mesh.face_adjacency_projections)
    return bool(np.all(proj <= 1e-10 * scale))


def _check_simulatable(part: Part3D, where: str) -> None:
    """Refuse parts MuJoCo cannot simulate (one reason, naming the limit): too light or too small."""
    if part.mass_kg < MIN_MASS_KG:
        raise InputError(f"{where}: mass {part.mass_kg:.3g} kg is below MuJoCo's floor {MIN_MASS_KG:g} kg")
    smallest = float(np.linalg.eigvalsh(part.inertia_com)[0])
    if smallest < MIN_PRINCIPAL_INERTIA_KG_M2:
        ext = " x ".join(f"{1e3 * e:.3g}" for e in np.ptp(part.mesh.vertices, axis=0))
        raise InputError(
            f"{where}: too small to simulate ({ext} mm): smallest principal moment of inertia {smallest:.3g} kg m^2 "
            f"is below MuJoCo's floor {MIN_PRINCIPAL_INERTIA_KG_M2:g} kg m^2 (mjMINVAL; an 0402 chip, "
            "1.0 x 0.5 x 0.35 mm, is accepted)"
        )
