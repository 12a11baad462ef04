"""Bad mesh files, for every command that loads a 3-D part (``feedsim.parts3d.library.load_mesh_file``):
a mesh in millimetres, truncated binary and ASCII STL.  Rows: (case id, argv, a fragment of the
one-line error); ``{tmp}`` is the row's fresh folder, written by :func:`make_files`."""

from __future__ import annotations

from pathlib import Path

MM = "part is 20 m across: is the mesh in millimetres? feedsim expects metres"
TRUNC = "cannot be read as STL (truncated or corrupt)"

CASES: list[tuple[str, list[str], str]] = [
    ("parts-mesh-in-mm", ["parts", "{tmp}/mm.stl"], MM),
    ("vtrap-design-mesh-in-mm", ["vtrap", "design", "{tmp}/mm.stl"], MM),
    ("vtrap-check-mesh-in-mm", ["vtrap", "check", "{tmp}/mm.stl", "--alpha", "1", "--beta", "2"], MM),
    ("drop-test-mesh-in-mm", ["run", "drop-test", "--no-record", "--set", "part={tmp}/mm.stl"], MM),
    (
        "parts-stl-truncated",
        ["parts", "{tmp}/trunc.stl"],
        TRUNC + ": its header declares 12 triangles (84 + 50 x 12 = 684 bytes), the file has 342",
    ),
    ("parts-stl-header-cut", ["parts", "{tmp}/header.stl"], TRUNC + ": 60 bytes, shorter than"),
    ("vtrap-design-stl-ascii-truncated", ["vtrap", "design", "{tmp}/ascii.stl"], TRUNC + ": no complete triangle"),
    ("drop-test-stl-truncated", ["run", "drop-test", "--no-record", "--set", "part={tmp}/trunc.stl"], TRUNC),
]


def make_files(tmp: Path) -> None:
    """A 20 x 10 x 5 box written in millimetres, and a 20 x 10 x 5 mm box's STL cut short."""
    import trimesh

    trimesh.creation.box(extents=(20.0, 10.0, 5.0)).export(tmp / "mm.stl")
    box = trimesh.creation.box(extents=(0.02, 0.01, 0.005))
    data = box.export(file_type="stl")  # binary: 84 + 50 x 12 = 684 bytes
    (tmp / "trunc.stl").write_bytes(data[: len(data) // 2])
    (tmp / "header.stl").write_bytes(data[:60])
    text = box.export(file_type="stl_ascii").encode()
    (tmp / "ascii.stl").write_bytes(text[: len(text) // 2])
