"""Built-in 3-D parts and loading of mesh files (``.stl``, ``.obj``, ``.ply``)."""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

import numpy as np
import shapely.geometry
import trimesh

from feedsim.errors import InputError
from feedsim.jsonable import one_line
from feedsim.parts3d.limits import MAX_FACES, MAX_MESH_FILE_BYTES, MAX_PART_EXTENT_M
from feedsim.parts3d.part import Part3D, make_part

MESH_SUFFIXES = (".stl", ".obj", ".ply")


def _box() -> trimesh.Trimesh:
    return trimesh.creation.box(extents=(0.04, 0.03, 0.02))


def _cube() -> trimesh.Trimesh:
    return trimesh.creation.box(extents=(0.03, 0.03, 0.03))


def _tetrahedron() -> trimesh.Trimesh:
    # An irregular tetrahedron: its four faces have different stability.
    pts = np.array([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.012, 0.04, 0.0], [0.015, 0.012, 0.03]])
    return trimesh.convex.convex_hull(pts - pts.mean(axis=0))


def _prism(sides: int, radius: float, height: float) -> trimesh.Trimesh:
    ang = 2 * np.pi * np.arange(sides) / sides
    poly = shapely.geometry.Polygon(np.c_[radius * np.cos(ang), radius * np.sin(ang)])
    mesh = trimesh.creation.extrude_polygon(poly, height)
    mesh.apply_translation((0.0, 0.0, -height / 2))
    return mesh


def _extruded(outline: list[tuple[float, float]], height: float) -> trimesh.Trimesh:
    mesh = trimesh.creation.extrude_polygon(shapely.geometry.Polygon(outline), height)
    mesh.apply_translation(-mesh.center_mass)
    return mesh


def _wedge() -> trimesh.Trimesh:
    # A right-triangle prism: 40 mm x 20 mm legs, 25 mm long.
    return _extruded([(0.0, 0.0), (0.04, 0.0), (0.0, 0.02)], 0.025)


def _l_block() -> trimesh.Trimesh:
    # Non-convex: an L-shaped extrusion, 40 mm legs 15 mm wide, 15 mm thick.
    return _extruded([(0, 0), (0.04, 0), (0.04, 0.015), (0.015, 0.015), (0.015, 0.04), (0, 0.04)], 0.015)


def _stepped_block() -> trimesh.Trimesh:
    # Non-convex: a two-step profile (40 x 20 mm, step 20 x 10 mm) extruded 20 mm.
    return _extruded([(0, 0), (0.04, 0), (0.04, 0.01), (0.02, 0.01), (0.02, 0.02), (0, 0.02)], 0.02)


def _chamfered_peg() -> trimesh.Trimesh:
    # Octagonal peg, 6 mm circumradius, 30 mm long, one end chamfered to 3.5 mm over 3 mm.
    ang = 2 * np.pi * (np.arange(8) + 0.5) / 8
    ring = np.c_[np.cos(ang), np.sin(ang)]
    pts = np.vstack(
        [
            np.c_[0.006 * ring, np.zeros(8)],
            np.c_[0.006 * ring, np.full(8, 0.027)],
            np.c_[0.0035 * ring, np.full(8, 0.03)],
        ]
    )
    mesh = trimesh.convex.convex_hull(pts)
    mesh.apply_translation(-mesh.center_mass)
    return mesh


_BUILTINS: dict[str, tuple[Callable[[], trimesh.Trimesh], str]] = {
    "cube": (_cube, "30 mm cube"),
    "box": (_box, "40 x 30 x 20 mm box: three pairs of faces of different stability"),
    "tetrahedron": (_tetrahedron, "irregular tetrahedron, 50 mm base"),
    "tri-prism": (lambda: _prism(3, 0.02, 0.03), "equilateral triangular prism, 20 mm circumradius, 30 mm long"),
    "hex-prism": (lambda: _prism(6, 0.015, 0.02), "hexagonal prism (nut blank), 15 mm circumradius, 20 mm tall"),
    "wedge": (_wedge, "right-triangle wedge, 40 x 20 mm legs, 25 mm long"),
    "l-block": (_l_block, "non-convex L extrusion, 40 mm legs, 15 mm thick (coacd collision)"),
    "stepped-block": (_stepped_block, "non-convex two-step block, 40 x 20 x 20 mm, step 20 x 10 mm"),
    "chamfered-peg": (_chamfered_peg, "octagonal peg, 12 mm across corners, 30 mm long, one end chamfered"),
}


def builtin_names() -> list[str]:
    """Names of the built-in 3-D parts, sorted."""
    return sorted(_BUILTINS)


def builtin_description(name: str) -> str:
    """One-line description of a built-in 3-D part."""
    return _BUILTINS[name][1]


def _declared_faces(path: Path, size: int) -> int | None:
    """The face count a binary STL or a PLY header declares, read before parsing (None: not declared)."""
    try:
        with path.open("rb") as fh:
            head = fh.read(4096)
    except OSError:
        return None
    suffix = path.suffix.lower()
    if suffix == ".stl" and len(head) >= 84 and not head[:5].lower() == b"solid":
        count = int.from_bytes(head[80:84], "little")
        return count if size == 84 + 50 * count else None
    if suffix == ".ply" and head.startswith(b"ply"):
        for line in head.split(b"\n"):
            parts = line.split()
            if len(parts) == 3 and parts[:2] == [b"element", b"face"] and parts[2].isdigit():
                return int(parts[2])
    return None


def _stl_truncation(path: Path, size: int) -> str | None:
    """Why a binary STL cannot be whole (its size disagrees with its triangle count), or None.

    A binary STL is an 80-byte header, a uint32 triangle count N and N 50-byte records: 84 + 50 N
    bytes.  A file that starts with ``solid`` and reads as text is ASCII STL (checked after parsing).
    """
    try:
        with path.open("rb") as fh:
            head = fh.read(512)
    except OSError:
        return None
    if head[:5].lower() == b"solid" and (b"facet" in head or size < 84 or b"\x00" not in head):
        return None  # ASCII STL
    if size < 84:
        return f"{size} bytes, shorter than a binary STL's 84-byte header"
    count = int.from_bytes(head[80:84], "little")
    if size < 84 + 50 * count:  # trailing bytes are tolerated (some exporters pad)
        return (
            f"its header declares {count} triangles (84 + 50 x {count} = {84 + 50 * count} bytes), the file has {size}"
        )
    return None


def load_mesh_file(path: Path) -> trimesh.Trimesh:
    """Read a mesh file as one triangle mesh (scenes are concatenated).

    Raises:
        InputError: missing, unreadable, too large (:mod:`feedsim.parts3d.limits`) or not a
            mesh file, non-finite coordinates, or no triangles.
    """
    if path.is_dir():
        raise InputError(f"part file {path}: is a directory, not a mesh file")
    if not path.exists():
        raise InputError(f"part file {path}: no such file")
    if not path.is_file():
        raise InputError(f"part file {path}: not a regular file")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise InputError(f"part file {path}: unsupported mesh format {path.suffix!r} (use {', '.join(MESH_SUFFIXES)})")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"part file {path}: cannot read ({exc.strerror or type(exc).__name__})") from None
    if size > MAX_MESH_FILE_BYTES:
        raise InputError(
            f"part file {path}: {size} bytes; mesh files are limited to {MAX_MESH_FILE_BYTES} bytes "
            "(see docs/cli.md, Limits)"
        )
    if size == 0:
        raise InputError(f"part file {path}: empty file")
    declared = _declared_faces(path, size)
    if declared is not None and declared > MAX_FACES:
        raise InputError(
            f"part file {path}: {declared} faces; meshes are limited to {MAX_FACES} faces "
            "(see docs/cli.md, Limits; simplify the mesh first)"
        )
    suffix = path.suffix.lower()
    if suffix == ".stl":
        why = _stl_truncation(path, size)
        if why is not None:
            raise InputError(f"part file {path}: cannot be read as STL (truncated or corrupt): {why}")
    try:
        raw = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # noqa: BLE001 - trimesh raises many types for bad files
        raise InputError(f"part file {path}: cannot read mesh ({type(exc).__name__}: {one_line(exc)})") from None
    if not isinstance(raw, trimesh.Trimesh) or len(raw.faces) == 0:
        fmt = suffix.lstrip(".").upper()
        raise InputError(
            f"part file {path}: cannot be read as {fmt} (truncated or corrupt): no complete triangle in it"
        )
    if not np.all(np.isfinite(raw.vertices)):
        raise InputError(f"part file {path}: mesh has non-finite vertex coordinates (NaN or infinity)")
    if len(raw.faces) > MAX_FACES:
        raise InputError(
            f"part file {path}: {len(raw.faces)} faces; meshes are limited to {MAX_FACES} faces "
            "(see docs/cli.md, Limits; simplify the mesh first)"
        )
    try:
        loaded = trimesh.Trimesh(raw.vertices, raw.faces, process=True)
    except Exception as exc:  # noqa: BLE001
        raise InputError(f"part file {path}: malformed mesh ({type(exc).__name__}: {one_line(exc)})") from None
    if len(loaded.faces) == 0:
        raise InputError(f"part file {path}: contains no triangles (all faces degenerate)")
    extent = float(np.max(loaded.extents))
    if extent > MAX_PART_EXTENT_M:
        raise InputError(
            f"part file {path}: part is {extent:.4g} m across: is the mesh in millimetres? feedsim expects metres "
            f"(parts up to {MAX_PART_EXTENT_M:g} m; see docs/cli.md, Limits)"
        )
    return loaded


_LAST: list = [None, None]  # (file key, Part3D) of the last mesh file loaded


def _file_key(path: Path, com: np.ndarray | None, density: float | None) -> tuple | None:
    try:
        st = path.stat()
    except OSError:
        return None
    com_key = None if com is None else tuple(np.asarray(com, dtype=float).ravel().tolist())
    return (str(path.resolve()), st.st_mtime_ns, st.st_size, st.st_ino, com_key, density)


def load_part3d(spec: str, *, com: np.ndarray | None = None, density_kg_m3: float | None = None) -> Part3D:
    """A built-in 3-D part by name, or a part from a mesh file path.

    Args:
        spec: a name from :func:`builtin_names` or a path ending in .stl/.obj/.ply.
        com: optional centre of mass in the part frame (m); default: uniform density.
        density_kg_m3: optional density; default :data:`DEFAULT_DENSITY_KG_M3`.

    Raises:
        InputError: unknown name, unreadable or malformed mesh.
    """
    kwargs = {} if density_kg_m3 is None else {"density_kg_m3": density_kg_m3}
    if not spec.strip():
        raise InputError("part: empty name (give a built-in name or a mesh file path)")
    if spec in _BUILTINS:
        return make_part(spec, _BUILTINS[spec][0](), com=com, **kwargs)
    path = Path(spec)
    if path.suffix.lower() in MESH_SUFFIXES or path.exists() or "/" in spec:
        key = _file_key(path, com, density_kg_m3)
        if key is not None and key == _LAST[0]:
            return _LAST[1]  # the same unchanged file again (a scenario's check, then its run)
        mesh = load_mesh_file(path)
        part = make_part(path.stem, mesh, source=str(path), com=com, **kwargs)
        if key is not None:
            _LAST[:] = [key, part]
        return part
    raise InputError(f"unknown part {spec!r} (3-D built-ins: {', '.join(builtin_names())}; or a mesh file path)")


@lru_cache(maxsize=64)
def _checked_part(spec: str, stamp: tuple[int, int] | None) -> None:
    load_part3d(spec)  # raises InputError naming what is wrong


def check_part_spec(spec: str) -> str:
    """A scenario's ``part`` parameter check: ``spec`` loads as a 3-D part (a built-in name or a mesh
    file), else :class:`InputError` naming what is wrong; returns ``spec``.  Checked once per part and
    file version (path, mtime, size): a sweep resolves the parameters of every run."""
    path = Path(spec)
    stat = path.stat() if path.suffix and path.is_file() else None
    _checked_part(spec, None if stat is None else (stat.st_mtime_ns, stat.st_size))
    return spec
