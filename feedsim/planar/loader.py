"""Loading planar parts: a built-in name or a JSON part file (``docs/cli.md``).

Part file: ``{"name": "L", "vertices": [[x, y], ...], "holes": [[[x, y], ...], ...]}`` in
metres, the outer boundary in either orientation, ``holes`` optional, ``name`` optional
(defaults to the file's stem).
"""

from __future__ import annotations

import json
from pathlib import Path

from feedsim.errors import InputError
from feedsim.planar.builtins import builtin_names, builtin_part
from feedsim.planar.limits import MAX_PART_FILE_BYTES, MAX_VERTICES, check_vertex_count
from feedsim.planar.part import PlanarPart, make_part

MESH_SUFFIXES = (".stl", ".obj", ".ply")


def _reject_constant(token: str) -> float:
    raise ValueError(f"non-finite number {token}")


def load_part_file(path: str | Path) -> PlanarPart:
    """Read and validate a JSON part file; errors start with ``part file <path>:``."""
    path = Path(path)
    where = f"part file {path}"
    if path.is_dir():
        raise InputError(f"{where}: is a directory, not a part file")
    try:
        size = path.stat().st_size
        if size > MAX_PART_FILE_BYTES:
            raise InputError(f"{where}: {size} bytes; part files are limited to {MAX_PART_FILE_BYTES} bytes "
                             f"({MAX_VERTICES} vertices)")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{where}: no such file") from None
    except UnicodeDecodeError:
        raise InputError(f"{where}: not a UTF-8 text file (a part file is JSON)") from None
    except OSError as exc:
        raise InputError(f"{where}: cannot read ({exc.strerror or exc.__class__.__name__})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise InputError(f"{where}: malformed JSON (nested too deeply)") from None
    except ValueError as exc:
        raise InputError(f"{where}: malformed JSON ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a JSON object with a 'vertices' list")
    unknown = sorted(set(data) - {"name", "vertices", "holes", "description"})
    if unknown:
        raise InputError(f"{where}: unknown field {unknown[0]!r} (fields: name, vertices, holes, description)")
    if "vertices" not in data:
        raise InputError(f"{where}: missing 'vertices'")
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name:
        raise InputError(f"{where}: 'name' must be a non-empty string")
    holes = data.get("holes", [])
    if not isinstance(holes, list):
        raise InputError(f"{where}: 'holes' must be a list of vertex lists")
    description = data.get("description", f"planar part from {path.name}")
    count = sum(len(r) for r in [data["vertices"], *holes] if isinstance(r, list))
    check_vertex_count(count, MAX_VERTICES, where=where)  # before the per-vertex checks
    return make_part(name, data["vertices"], holes, description=str(description), where=where)


def load_part(spec: str, *, max_vertices: int | None = None, command: str = "") -> PlanarPart:
    """A built-in part by name, or a part file by path (anything ending ``.json`` or existing).

    Args:
        spec: built-in name or path.
        max_vertices: the calling command's own size limit (:mod:`feedsim.planar.limits`),
            below :data:`~feedsim.planar.limits.MAX_VERTICES`; ``command`` names it in the message.

    Raises:
        InputError: unknown name, unreadable or invalid file, a 3-D mesh path, or too many vertices.
    """
    if not spec.strip():
        raise InputError("part: empty name (give a built-in name or a .json part file)")
    if spec in builtin_names():
        part = builtin_part(spec)
    else:
        path = Path(spec)
        if path.suffix.lower() in MESH_SUFFIXES:
            raise InputError(f"part {spec!r} is a 3-D mesh; this command needs a planar part (JSON or built-in)")
        if not (path.suffix.lower() == ".json" or path.exists() or "/" in spec):
            raise InputError(f"unknown part {spec!r} (built-ins: {', '.join(builtin_names())}; or a .json part file)")
        part = load_part_file(path)
    if max_vertices is not None:
        count = len(part.vertices) + sum(len(h) for h in part.holes)
        check_vertex_count(count, max_vertices, where=f"part {spec}", command=command)
    return part
