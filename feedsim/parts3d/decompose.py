"""Convex collision geometry for parts: the part itself, or a coacd decomposition.

MuJoCo collides a mesh geom through its convex hull, so a non-convex part needs
several convex pieces.  coacd computes them; the result is cached on disk under
``<cache>/coacd/<mesh sha256>-<threshold>.npz`` so a part is decomposed once.
Entries are validated when read and rebuilt when damaged (garbage, truncated, empty,
missing keys, out-of-range indices); they are written atomically (:mod:`feedsim.outputs`).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import trimesh

from feedsim.errors import InputError
from feedsim.outputs import atomic_write
from feedsim.parts3d.limits import COACD_MAX_FACES
from feedsim.parts3d.part import Part3D
from feedsim.paths import CACHE_DIR

DEFAULT_THRESHOLD = 0.05  # coacd's concavity threshold (its default): pieces deviate < 5 % of the bbox diagonal
MAX_PIECES = 32


def _cache_file(part: Part3D, threshold: float, cache_dir: Path) -> Path:
    return cache_dir / "coacd" / f"{part.digest}-{threshold:.4f}.npz"


def _run_coacd(mesh: trimesh.Trimesh, threshold: float) -> list[trimesh.Trimesh]:
    import coacd

    coacd.set_log_level("error")
    pieces = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
        threshold=threshold,
        max_convex_hull=MAX_PIECES,
        seed=0,  # coacd's search is randomised: fix it so collision geometry is reproducible
    )
    return [trimesh.Trimesh(v, f, process=True).convex_hull for v, f in pieces]


def _read_cache(path: Path) -> list[trimesh.Trimesh]:
    """The pieces stored in a cache file; ValueError naming what is wrong if it is not a valid entry."""
    try:
        with np.load(path, allow_pickle=False) as z:
            count = int(z["count"])
            if not 1 <= count <= MAX_PIECES:
                raise ValueError(f"piece count {count} outside 1..{MAX_PIECES}")
            pieces = []
            for i in range(count):
                v = np.asarray(z[f"v{i}"], dtype=float)
                f = np.asarray(z[f"f{i}"])
                if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.all(np.isfinite(v)):
                    raise ValueError(f"piece {i}: bad vertices {v.shape}")
                if f.ndim != 2 or f.shape[1] != 3 or len(f) < 4 or f.min() < 0 or f.max() >= len(v):
                    raise ValueError(f"piece {i}: bad faces {f.shape}")
                pieces.append(trimesh.Trimesh(v, f.astype(np.int64), process=False))
    except ValueError:
        raise
    except Exception as exc:  # noqa: BLE001 - zip/npz/key errors of a damaged file
        raise ValueError(f"{type(exc).__name__}: {exc}") from None
    return pieces


def _write_cache(path: Path, pieces: list[trimesh.Trimesh]) -> None:
    arrays = {"count": np.array(len(pieces))}
    for i, p in enumerate(pieces):
        arrays[f"v{i}"] = np.asarray(p.vertices)
        arrays[f"f{i}"] = np.asarray(p.faces)
    # Write then rename (feedsim.outputs): a concurrent or interrupted run never sees a partial file.
    try:
        with atomic_write(path, "wb", what="coacd cache") as fh:
            np.savez(fh, **arrays)
    except (InputError, OSError) as exc:
        # The cache is an optimisation: an unwritable cache folder must not fail the run.
        warnings.warn(f"coacd cache {path} not written ({exc})", RuntimeWarning, stacklevel=2)


def convex_pieces(
    part: Part3D, *, threshold: float = DEFAULT_THRESHOLD, cache_dir: Path | None = None
) -> list[trimesh.Trimesh]:
    """Convex meshes whose union approximates ``part`` (part frame, metres).

    A convex part is returned as its own hull; a non-convex one is decomposed
    with coacd (cached by mesh hash and threshold); one above
    :data:`~feedsim.parts3d.limits.COACD_MAX_FACES` faces is refused (InputError).
    A cache entry that cannot be read or does not hold valid pieces is rebuilt
    (and rewritten atomically).
    """
    if part.is_convex:
        return [part.hull]
    if len(part.mesh.faces) > COACD_MAX_FACES:
        # coacd's cost grows steeply with faces, and MuJoCo's compile of large non-convex meshes
        # (its own qhull on the visual mesh) took minutes: refuse, naming the limit.
        raise InputError(
            f"part {part.source}: non-convex mesh with {len(part.mesh.faces)} faces; simulations accept non-convex "
            f"meshes up to {COACD_MAX_FACES} faces (convex ones up to the mesh limit; see docs/cli.md, Limits)"
        )
    cache_dir = CACHE_DIR if cache_dir is None else cache_dir
    path = _cache_file(part, threshold, cache_dir)
    if path.is_file():
        try:
            return _read_cache(path)
        except ValueError as exc:
            warnings.warn(f"coacd cache {path} is damaged ({exc}); rebuilding it", RuntimeWarning, stacklevel=2)
    elif path.exists():  # a directory or other non-file where the entry belongs
        raise InputError(f"coacd cache {path}: exists and is not a file; remove it")
    pieces = _run_coacd(part.mesh, threshold)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        warnings.warn(f"coacd cache folder {path.parent} not created ({exc})", RuntimeWarning, stacklevel=2)
        return pieces
    _write_cache(path, pieces)
    return pieces
