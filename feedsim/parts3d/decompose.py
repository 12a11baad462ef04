"""Convex collision geometry for parts: the part itself, or a coacd decomposition.

MuJoCo collides a mesh geom through its convex hull, so a non-convex part needs
several convex pieces.  coacd computes them; the result is cached on disk under
``<cache>/coacd/<mesh sha256>-<threshold>.npz`` so a part is decomposed once.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import trimesh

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


def convex_pieces(
    part: Part3D, *, threshold: float = DEFAULT_THRESHOLD, cache_dir: Path | None = None
) -> list[trimesh.Trimesh]:
    """Convex meshes whose union approximates ``part`` (part frame, metres).

    A convex part is returned as its own hull; a non-convex one is decomposed
    with coacd (cached by mesh hash and threshold).
    """
    if part.is_convex:
        return [part.mesh.convex_hull]
    cache_dir = CACHE_DIR if cache_dir is None else cache_dir
    path = _cache_file(part, threshold, cache_dir)
    if path.is_file():
        with np.load(path) as z:
            count = int(z["count"])
            return [trimesh.Trimesh(z[f"v{i}"], z[f"f{i}"], process=False) for i in range(count)]
    pieces = _run_coacd(part.mesh, threshold)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {"count": np.array(len(pieces))}
    for i, p in enumerate(pieces):
        arrays[f"v{i}"] = np.asarray(p.vertices)
        arrays[f"f{i}"] = np.asarray(p.faces)
    # Write then rename: a concurrent or interrupted run never sees a partial cache file.
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return pieces
