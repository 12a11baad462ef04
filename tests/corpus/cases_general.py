"""Corpus rows for ``feedsim run``, ``list``, ``play``, ``parts`` and ``devices`` (README.md).

Families of faults: files (malformed parts, meshes and recordings), numbers (NaN, infinities,
finite but absurd), paths (directories, missing folders, /proc, wrong suffixes; an existing
target unchanged on failure), signals (SIGTERM and SIGINT while writing), caches (damaged coacd
entries rebuilt), sizes (polygons and meshes at and beyond the documented limits, under a
memory cap).  Issue 9's defects are tagged ``#N``.
"""

from __future__ import annotations

import json
import math
import signal
from functools import cache
from pathlib import Path

from corpus_case import DIR, Case

SMALL_RUN = ("--set", "max_time_s=0.05")  # drop-test for 50 ms: enough to write a recording


# -- file factories (each writes one path) ---------------------------------------------------
def _polygon(n: int, *, cross: bool = False):
    def write(path: Path) -> None:
        r = 0.02
        v = [[r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n)] for i in range(n)]
        if cross:
            v[n // 2], v[n // 2 + 1] = v[n // 2 + 1], v[n // 2]
        path.write_text(json.dumps({"vertices": v}), encoding="utf-8")

    return write


def _nested_json(depth: int):
    def write(path: Path) -> None:
        path.write_text("[" * depth + "]" * depth, encoding="utf-8")

    return write


def _big_file(n_bytes: int):
    def write(path: Path) -> None:
        with path.open("wb") as fh:
            fh.truncate(n_bytes)  # sparse: the size check must come before reading

    return write


@cache
def _mesh_bytes(kind: str) -> bytes:
    import io

    import numpy as np
    import trimesh

    if kind == "box0402":
        mesh = trimesh.creation.box(extents=(0.001, 0.0005, 0.00035))
    elif kind == "box0201":
        mesh = trimesh.creation.box(extents=(0.0006, 0.0003, 0.0003))
    elif kind == "open":
        box = trimesh.creation.box(extents=(0.02, 0.02, 0.02))
        mesh = trimesh.Trimesh(box.vertices, box.faces[box.face_normals[:, 2] < 0.5], process=False)
    elif kind == "flat":
        mesh = trimesh.Trimesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]) * 0.01,
                               [[0, 1, 2], [1, 3, 2], [0, 2, 1], [1, 2, 3]], process=False)
    elif kind == "icosphere327k":
        mesh = trimesh.creation.icosphere(subdivisions=7, radius=0.02)
    elif kind == "cylinder200k":
        mesh = trimesh.creation.cylinder(radius=0.05, height=0.03, sections=50000)
    elif kind == "cylinder440k":
        mesh = trimesh.creation.cylinder(radius=0.05, height=0.03, sections=110000)
    elif kind == "annulus160k":
        mesh = trimesh.creation.annulus(r_min=0.03, r_max=0.05, height=0.01, sections=20000)
    else:
        raise KeyError(kind)
    buf = io.BytesIO()
    mesh.export(buf, file_type="stl")
    return buf.getvalue()


def _mesh(kind: str):
    def write(path: Path) -> None:
        path.write_bytes(_mesh_bytes(kind))

    return write


@cache
def _recording_bytes() -> bytes:
    import tempfile

    from feedsim.runner import run_scenario

    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "r.mcap"
        run_scenario("drop-test", seed=1, overrides={"max_time_s": "0.05"}, out=out)
        return out.read_bytes()


def _recording(path: Path) -> None:
    path.write_bytes(_recording_bytes())


def _truncated_recording(path: Path) -> None:
    data = _recording_bytes()
    path.write_bytes(data[: len(data) // 2])


@cache
def _lblock_cache_entry() -> str:
    from feedsim.parts3d import load_part3d
    from feedsim.parts3d.decompose import DEFAULT_THRESHOLD

    return f"cache/coacd/{load_part3d('l-block').digest}-{DEFAULT_THRESHOLD:.4f}.npz"


def _npz(**arrays):
    def write(path: Path) -> None:
        import numpy as np

        with path.open("wb") as fh:
            np.savez(fh, **arrays)

    return write


def _truncated_npz(path: Path) -> None:
    import io

    import numpy as np

    buf = io.BytesIO()
    np.savez(buf, count=np.array(1), v0=np.zeros((8, 3)), f0=np.zeros((12, 3), dtype=int))
    path.write_bytes(buf.getvalue()[:-40])


def _sparse_stl(n_faces: int):
    """A binary STL whose header declares ``n_faces`` triangles (sparse: the size check reads only the header)."""

    def write(path: Path) -> None:
        with path.open("wb") as fh:
            fh.write(b"\0" * 80 + n_faces.to_bytes(4, "little"))
            fh.truncate(84 + 50 * n_faces)

    return write


def _valid_cache_after(tmp: Path) -> None:
    from feedsim.parts3d.decompose import _read_cache

    pieces = _read_cache(tmp / _lblock_cache_entry())
    assert 1 <= len(pieces) <= 32


def _stat_mode(rel: str, mode: int):
    def check(tmp: Path) -> None:
        got = (tmp / rel).stat().st_mode & 0o777
        assert got == mode, oct(got)

    return check


RUN = ("run", "drop-test", "--no-record")
OUT = ("--out", "{tmp}/r.mcap")
PREV = b"an earlier recording, which a failed run must leave alone"
CACHE_ENV = {"FEEDSIM_CACHE": "{tmp}/cache"}
LBLOCK_RUN = ("run", "drop-test", "--set", "part=l-block", "--set", "max_time_s=0.02", "--no-record")

CASES: list = [
    # -- command line --------------------------------------------------------------------
    ("no-command", [], "COMMAND"),
    ("unknown-command", ["frobnicate"], "invalid choice"),
    ("list-extra-arg", ["list", "extra"], "unrecognized arguments"),
    ("devices-extra-arg", ["devices", "bogus"], "unrecognized arguments"),
    ("run-no-scenario", ["run"], "SCENARIO"),
    ("run-unknown-scenario", ["run", "no-such-scenario"], "unknown scenario"),
    ("run-unknown-flag", [*RUN, "--bogus"], "unrecognized arguments"),
    ("play-no-mode", ["play", "{tmp}/r.mcap"], "--save"),
    ("play-save-and-spawn", ["play", "{tmp}/r.mcap", "--save", "{tmp}/o.rrd", "--spawn"], "not allowed with"),
    # -- numbers ---------------------------------------------------------------------------
    ("seed-word", [*RUN, "--seed", "x"], "argument --seed: expected an integer, got 'x'"),  # 12
    ("seed-negative", [*RUN, "--seed=-1"], "argument --seed: must be in [0, 2^63 - 1], got -1"),
    ("seed-fraction", [*RUN, "--seed", "1.5"], "argument --seed: expected an integer, got '1.5'"),
    ("seed-beyond-int64", [*RUN, "--seed", str(2**63)], f"argument --seed: must be in [0, 2^63 - 1], got {2**63}"),
    ("tf-rate-zero", [*RUN, "--tf-rate", "0"], "argument --tf-rate: must be in [0.1, 10000] Hz, got 0"),
    ("tf-rate-nan", [*RUN, "--tf-rate", "nan"], "argument --tf-rate: must be finite, got 'nan'"),
    ("tf-rate-inf", [*RUN, "--tf-rate", "inf"], "argument --tf-rate: must be finite, got 'inf'"),
    # overflowed to inf frames
    ("tf-rate-tiny", [*RUN, "--tf-rate", "1e-308"], "argument --tf-rate: must be in [0.1, 10000] Hz, got 1e-308"),
    ("tf-rate-huge", [*RUN, "--tf-rate", "1e308"], "argument --tf-rate: must be in [0.1, 10000] Hz, got 1e+308"),
    ("max-time-absurd", [*RUN, "--set", "max_time_s=1e308"], "max_time_s"),  # 7
    ("max-time-negative", [*RUN, "--set", "max_time_s=-1"], "max_time_s"),
    ("timestep-zero", [*RUN, "--set", "timestep_s=0"], "timestep_s"),
    ("timestep-huge", [*RUN, "--set", "timestep_s=1"], "timestep_s"),
    ("timestep-denormal", [*RUN, "--set", "timestep_s=1e-320"], "timestep_s"),
    ("friction-nan", [*RUN, "--set", "friction=nan"], "must be finite"),
    ("friction-inf", [*RUN, "--set", "friction=inf"], "must be finite"),
    ("friction-negative", [*RUN, "--set", "friction=-0.1"], "must be >= 0"),
    ("friction-absurd", [*RUN, "--set", "friction=1e308"], "friction"),
    ("friction-word", [*RUN, "--set", "friction=abc"], "expected float"),
    ("drop-height-absurd", [*RUN, "--set", "drop_height_m=1e308"], "drop_height_m"),
    ("settle-window-absurd", [*RUN, "--set", "settle_window_s=1e308"], "settle_window_s"),
    ("settle-speed-nan", [*RUN, "--set", "settle_speed_m_s=nan"], "settle_speed_m_s"),
    ("set-unknown-key", [*RUN, "--set", "bogus=1"], "unknown parameter 'bogus'"),
    ("set-no-equals", [*RUN, "--set", "friction"], "expected KEY=VALUE"),
    ("set-empty-key", [*RUN, "--set", "=1"], "expected KEY=VALUE"),
    ("com-nan", [*RUN, "--set", "com=nan,0,0"], "com"),
    ("com-two-values", [*RUN, "--set", "com=0,0"], "com"),
    ("com-words", [*RUN, "--set", "com=a,b,c"], "com"),
    ("com-outside-hull", [*RUN, "--set", "com=0,0,1"], "outside the part's convex hull"),
    # -- part files --------------------------------------------------------------------------
    ("part-empty", [*RUN, "--set", "part="], "empty name"),  # 12
    ("part-unknown", [*RUN, "--set", "part=no-such-part"], "unknown part"),
    ("part-missing-file", [*RUN, "--set", "part={tmp}/missing.stl"], "no such file"),
    Case("part-directory", [*RUN, "--set", "part={tmp}/d.stl"], stderr="is a directory", files={"d.stl": DIR}),  # 12
    Case("part-nan-obj", ["parts", "{tmp}/nan.obj"], stderr="non-finite vertex coordinates",  # 12
         files={"nan.obj": "v nan nan nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}),
    Case("part-inf-obj", [*RUN, "--set", "part={tmp}/inf.obj"], stderr="non-finite",
         files={"inf.obj": "v inf 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n"}),
    Case("part-empty-stl", ["parts", "{tmp}/e.stl"], stderr="empty file", files={"e.stl": b""}),
    Case("part-garbage-stl", ["parts", "{tmp}/g.stl"], stderr="part file", files={"g.stl": b"\x00\xffnot a mesh" * 20}),
    Case("part-garbage-obj", [*RUN, "--set", "part={tmp}/g.obj"], stderr="part file",
         files={"g.obj": "this is not\nan obj file\n"}),
    Case("part-open-mesh", ["parts", "{tmp}/open.stl"], stderr="not closed", files={"open.stl": _mesh("open")}),
    Case("part-flat-mesh", ["parts", "{tmp}/flat.stl"], stderr="part", files={"flat.stl": _mesh("flat")}),
    Case("part-unsupported-suffix", ["parts", "{tmp}/p.step"], stderr="unsupported mesh format",
         files={"p.step": "ISO-10303-21;"}),
    Case("part-0201-refused", ["parts", "{tmp}/c0201.stl"], stderr="too small to simulate",  # 10
         files={"c0201.stl": _mesh("box0201")}),
    Case("drop-0201-refused", [*RUN, "--set", "part={tmp}/c0201.stl"], stderr="too small to simulate",  # 10
         files={"c0201.stl": _mesh("box0201")}),
    Case("part-0402-accepted", ["parts", "{tmp}/c0402.stl", "--json"], exit=0, stdout='"kind": "3d"',  # 10
         files={"c0402.stl": _mesh("box0402")}),
    Case("drop-0402-simulates", [*RUN, "--strict", "--set", "part={tmp}/c0402.stl"], exit=0,  # 10
         stdout="all checks passed", files={"c0402.stl": _mesh("box0402")}),
    Case("planar-deep-json", ["parts", "{tmp}/deep.json"], stderr="nested too deeply",  # 11
         files={"deep.json": _nested_json(100_000)}),
    Case("planar-directory", ["parts", "{tmp}/d.json"], stderr="is a directory", files={"d.json": DIR}),  # 12
    Case("planar-not-utf8", ["parts", "{tmp}/b.json"], stderr="UTF-8", files={"b.json": b"\xff\xfe\x00garbage"}),
    Case("planar-nan-token", ["parts", "{tmp}/n.json"], stderr="malformed JSON",
         files={"n.json": '{"vertices": [[0, 0], [NaN, 0], [0, 1]]}'}),
    Case("planar-string-coords", ["parts", "{tmp}/s.json"], stderr="expected [x, y] numbers",
         files={"s.json": '{"vertices": [[0, 0], ["1", 0], [0, 1]]}'}),
    Case("planar-two-vertices", ["parts", "{tmp}/t.json"], stderr="at least 3 vertices",
         files={"t.json": '{"vertices": [[0, 0], [1, 0]]}'}),
    Case("planar-bowtie", ["parts", "{tmp}/bow.json"], stderr="self-intersecting at vertex 2",
         files={"bow.json": '{"vertices": [[0, 0], [0.02, 0.02], [0.02, 0], [0, 0.02]]}'}),
    Case("planar-list-root", ["parts", "{tmp}/l.json"], stderr="expected a JSON object", files={"l.json": "[]"}),
    Case("planar-holes-overlap", ["parts", "{tmp}/h.json"], stderr="holes 0 and 1 overlap",
         files={"h.json": json.dumps({"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]],
                                      "holes": [[[0.2, 0.2], [0.5, 0.2], [0.5, 0.5], [0.2, 0.5]],
                                                [[0.4, 0.4], [0.7, 0.4], [0.7, 0.7], [0.4, 0.7]]]})}),
    # -- sizes (memory-capped children: a regression to n^2 fails here, not on the machine) --
    Case("polygon-10k-validates", ["parts", "{tmp}/c.json", "--json"], exit=0, stdout='"n_vertices": 10000',  # 1
         files={"c.json": _polygon(10_000)}, subprocess=True, memory_mb=1500),
    Case("polygon-10k-crossing", ["parts", "{tmp}/x.json"], stderr="self-intersecting at vertex 5001",  # 1
         files={"x.json": _polygon(10_000, cross=True)}, subprocess=True, memory_mb=1500),
    Case("polygon-100001-refused", ["parts", "{tmp}/c.json"], stderr="at most 100000 vertices",  # 1
         files={"c.json": _polygon(100_001)}),
    Case("polygon-200k-refused-capped", ["parts", "{tmp}/c.json"], stderr="at most 100000 vertices",  # 1
         files={"c.json": _polygon(200_000)}, subprocess=True, memory_mb=1500, slow=True),
    Case("polygon-file-too-big", ["parts", "{tmp}/big.json"], stderr="part files are limited to",
         files={"big.json": _big_file(40 * 1024 * 1024)}),
    Case("mesh-file-too-big", ["parts", "{tmp}/big.stl"], stderr="mesh files are limited to",
         files={"big.stl": _big_file(300 * 1024 * 1024)}),
    Case("mesh-500k-faces-refused", ["parts", "{tmp}/big.stl"], stderr="meshes are limited to 400000 faces",  # 5
         files={"big.stl": _sparse_stl(500_000)}),
    Case("mesh-440k-faces-parsed-refused", ["parts", "{tmp}/cyl.stl"], stderr="meshes are limited to 400000 faces",
         files={"cyl.stl": _mesh("cylinder440k")}, subprocess=True, memory_mb=2000, slow=True),
    Case("mesh-200k-cylinder-parts", ["parts", "{tmp}/cyl.stl", "--json"], exit=0, stdout='"faces": 200000',  # 5
         files={"cyl.stl": _mesh("cylinder200k")}, subprocess=True, memory_mb=2500, timeout_s=60, slow=True),
    Case("mesh-327k-icosphere-drop", ["run", "drop-test", "--set", "part={tmp}/ico.stl", "--set", "max_time_s=0.05",
                                      "--no-record"], exit=0, stdout="scenario drop-test",  # 5
         files={"ico.stl": _mesh("icosphere327k")}, subprocess=True, memory_mb=4000, timeout_s=120, slow=True),
    Case("mesh-160k-annulus-parts-notes", ["parts", "{tmp}/ann.stl", "--json"], exit=0, stdout="simulations refuse",
         files={"ann.stl": _mesh("annulus160k")}, subprocess=True, memory_mb=3000, timeout_s=120, slow=True),
    Case("mesh-160k-annulus-drop-refused", ["run", "drop-test", "--set", "part={tmp}/ann.stl",
                                            "--set", "max_time_s=0.05", "--no-record"],
         stderr="non-convex meshes up to 50000 faces", files={"ann.stl": _mesh("annulus160k")}, subprocess=True,
         memory_mb=3000, timeout_s=120, slow=True),
    # -- output paths (checked before any work; an existing target unchanged) ------------------
    Case("out-is-directory", ["run", "drop-test", "--out", "{tmp}/d.mcap"], stderr="is a directory",  # 8
         files={"d.mcap": DIR}),
    Case("out-missing-folder", ["run", "drop-test", "--out", "{tmp}/no/such/r.mcap"], stderr="does not exist",
         absent=("no",)),
    ("out-proc", ["run", "drop-test", "--out", "/proc/feedsim-x.mcap"], "cannot write in /proc"),
    ("out-wrong-suffix", ["run", "drop-test", "--out", "{tmp}/r.txt"], ".mcap"),
    Case("out-parent-is-file", ["run", "drop-test", "--out", "{tmp}/f/r.mcap"], stderr="not a folder",
         files={"f": b"a file"}),
    Case("out-kept-on-bad-part", ["run", "drop-test", *OUT, "--set", "part={tmp}/missing.stl"],
         stderr="no such file", files={"r.mcap": PREV}, unchanged=("r.mcap",)),
    Case("out-kept-on-bad-number", ["run", "drop-test", *OUT, "--set", "friction=nan"], stderr="friction",
         files={"r.mcap": PREV}, unchanged=("r.mcap",)),
    Case("out-written-0644", ["run", "drop-test", *OUT, *SMALL_RUN], exit=0, stdout="recording",
         present=("r.mcap",), check=_stat_mode("r.mcap", 0o644)),
    Case("save-is-directory", ["play", "{tmp}/r.mcap", "--save", "{tmp}/d.rrd"], stderr="is a directory",  # 3
         files={"r.mcap": _recording, "d.rrd": DIR}),
    Case("save-proc", ["play", "{tmp}/r.mcap", "--save", "/proc/x.rrd"], stderr="cannot write in /proc",  # 8
         files={"r.mcap": _recording}),
    Case("save-missing-folder", ["play", "{tmp}/r.mcap", "--save", "{tmp}/no/o.rrd"], stderr="does not exist",
         files={"r.mcap": _recording}),
    Case("save-wrong-suffix", ["play", "{tmp}/r.mcap", "--save", "{tmp}/o.mcap"], stderr=".rrd",
         files={"r.mcap": _recording}),
    Case("save-kept-on-bad-recording", ["play", "{tmp}/bad.mcap", "--save", "{tmp}/o.rrd"], stderr="recording",
         files={"bad.mcap": b"not an mcap file at all", "o.rrd": PREV}, unchanged=("o.rrd",)),
    Case("save-written", ["play", "{tmp}/r.mcap", "--save", "{tmp}/o.rrd"], exit=0, stdout="wrote",
         files={"r.mcap": _recording}, present=("o.rrd",), check=_stat_mode("o.rrd", 0o644)),
    # -- recordings ---------------------------------------------------------------------------
    Case("play-missing", ["play", "{tmp}/none.mcap", "--save", "{tmp}/o.rrd"], stderr="no such file",
         absent=("o.rrd",)),
    Case("play-directory", ["play", "{tmp}/d.mcap", "--save", "{tmp}/o.rrd"], stderr="is a directory",  # 12
         files={"d.mcap": DIR}, absent=("o.rrd",)),
    Case("play-empty", ["play", "{tmp}/e.mcap", "--save", "{tmp}/o.rrd"], stderr="recording",
         files={"e.mcap": b""}, absent=("o.rrd",)),
    Case("play-truncated", ["play", "{tmp}/t.mcap", "--save", "{tmp}/o.rrd"], stderr="recording",
         files={"t.mcap": _truncated_recording}, absent=("o.rrd",)),
    Case("play-spawn-headless", ["play", "{tmp}/r.mcap", "--spawn"], stderr="--spawn",  # 6
         files={"r.mcap": _recording}, env={"DISPLAY": "", "WAYLAND_DISPLAY": ""}),
    # -- signals (children; the temporary file must go, the target must not appear) ------------
    Case("sigterm-during-run", ["run", "drop-test", *OUT, "--set", "max_time_s=600", "--set", "settle_speed_m_s=0"],
         exit=143, stderr="terminated", subprocess=True, signal=(signal.SIGTERM, ".r.mcap.*.tmp"),  # 2
         absent=("r.mcap",), timeout_s=60),
    Case("sigterm-keeps-old-target", ["run", "drop-test", *OUT, "--set", "max_time_s=600",
                                      "--set", "settle_speed_m_s=0"],
         exit=143, stderr="terminated", subprocess=True, signal=(signal.SIGTERM, ".r.mcap.*.tmp"),
         files={"r.mcap": PREV}, unchanged=("r.mcap",), timeout_s=60, slow=True),
    Case("sigint-during-run", ["run", "drop-test", *OUT, "--set", "max_time_s=600", "--set", "settle_speed_m_s=0"],
         exit=130, stderr="interrupted", subprocess=True, signal=(signal.SIGINT, ".r.mcap.*.tmp"),
         absent=("r.mcap",), timeout_s=60, slow=True),
    # -- caches (in-process with {tmp}/cache as the cache folder) -----------------------------
    Case("cache-garbage-rebuilt", LBLOCK_RUN, exit=0, stdout="scenario drop-test", cache=True,  # 4
         files={_lblock_cache_entry(): b"garbage, not an npz"}, check=_valid_cache_after),
    Case("cache-empty-rebuilt", LBLOCK_RUN, exit=0, stdout="scenario drop-test", cache=True,  # 4
         files={_lblock_cache_entry(): b""}, check=_valid_cache_after),
    Case("cache-keyless-rebuilt", LBLOCK_RUN, exit=0, stdout="scenario drop-test", cache=True,  # 4
         files={_lblock_cache_entry(): _npz(other=[1, 2, 3])}, check=_valid_cache_after),
    Case("cache-bad-indices-rebuilt", LBLOCK_RUN, exit=0, stdout="scenario drop-test", cache=True,
         files={_lblock_cache_entry(): _npz(count=1, v0=[[0, 0, 0]] * 4, f0=[[0, 1, 9]] * 4)},
         check=_valid_cache_after, slow=True),
    Case("cache-truncated-rebuilt", LBLOCK_RUN, exit=0, stdout="scenario drop-test", cache=True,  # 4
         files={_lblock_cache_entry(): _truncated_npz}, check=_valid_cache_after),
    Case("cache-via-env-rebuilt", LBLOCK_RUN, exit=0, stdout="scenario drop-test", subprocess=True,
         env=CACHE_ENV, files={_lblock_cache_entry(): b"PK\x03\x04" + b"\x00" * 30}, check=_valid_cache_after,
         slow=True),
    Case("cache-entry-is-directory", LBLOCK_RUN, stderr="exists and is not a file", cache=True,
         files={_lblock_cache_entry(): DIR}),
]
