"""Loading planar parts: a built-in name or a JSON part file (``../shared/cli-contract.md``).

Part file: ``{"name": "L", "vertices": [[x, y], ...], "holes": [[[x, y], ...], ...]}`` in
metres, the outer boundary in either orientation, ``holes`` optional, ``name`` optional
(defaults to the file's stem).
"""

from __future__ import annotations

import json
from pathlib import Path

from feedsim.errors import InputError
from feedsim.planar.builtins import builtin_names, builtin_part
from feedsim.planar.part import PlanarPart, make_part

MESH_SUFFIXES = (".stl", ".obj", ".ply")


def _reject_constant(token: str) -> float:
    raise ValueError(f"non-finite number {token}")


def load_part_file(path: str | Path) -> PlanarPart:
    """Read and validate a JSON part file; errors start with ``part file <path>:``."""
    path = Path(path)
    where = f"part file {path}"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{where}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: cannot read ({exc.__class__.__name__}: {exc})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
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
    return make_part(name, data["vertices"], holes, description=str(description), where=where)


def load_part(spec: str) -> PlanarPart:
    """A built-in part by name, or a part file by path (anything ending ``.json`` or existing).

    Raises:
        InputError: unknown name, unreadable or invalid file, or a 3-D mesh path.
    """
    if spec in builtin_names():
        return builtin_part(spec)
    path = Path(spec)
    if path.suffix.lower() in MESH_SUFFIXES:
        raise InputError(f"part {spec!r} is a 3-D mesh; this command needs a planar part (JSON or built-in)")
    if path.suffix.lower() == ".json" or path.exists() or "/" in spec:
        return load_part_file(path)
    raise InputError(f"unknown part {spec!r} (built-ins: {', '.join(builtin_names())}; or a .json part file)")
