"""Replay a feedsim MCAP recording in Rerun (``feedsim play``).

The geometry is rebuilt from the attached compiled model (boxes, spheres,
cylinders, capsules, meshes), the body poses go on a ``sim_time`` timeline as
columns (one ``send_columns`` call per body, not one ``log`` per frame),
metrics become ``Scalars`` time series and events a text log.

Entity layout: ``world/<body>`` carries the body's world pose over time,
``world/<body>/<geom>`` the static geom pose in the body and its shape;
``metrics/<name>`` and ``events``.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import trimesh

from feedsim import outputs
from feedsim.errors import InputError
from feedsim.recording.geometry import GeomShape, drawable_geoms, wxyz_to_xyzw
from feedsim.recording.reader import Recording, read_recording
from feedsim.recording.topics import WORLD_FRAME

APPLICATION_ID = "feedsim"
TIMELINE = "sim_time"
PLANE_HALF_EXTENT_M = 2.0


def _rgba8(rgba: np.ndarray) -> list[int]:
    return [int(round(255 * float(np.clip(c, 0, 1)))) for c in rgba]


def _shape_archetype(s: GeomShape):
    color = _rgba8(s.rgba)
    size = s.size
    if s.type == "box":
        return rr.Boxes3D(half_sizes=[size], colors=[color], fill_mode="solid")
    if s.type == "sphere":
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[color], fill_mode="solid")
    if s.type == "ellipsoid":
        return rr.Ellipsoids3D(half_sizes=[size], colors=[color], fill_mode="solid")
    if s.type == "cylinder":
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color], fill_mode="solid")
    if s.type == "capsule":
        # Rerun's capsule runs from its origin along +z; MuJoCo's is centred.
        return rr.Capsules3D(
            lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]], colors=[color], fill_mode="solid"
        )
    if s.type == "plane":
        hx = size[0] if size[0] > 0 else PLANE_HALF_EXTENT_M
        hy = size[1] if size[1] > 0 else PLANE_HALF_EXTENT_M
        return rr.Boxes3D(half_sizes=[[hx, hy, 5e-5]], colors=[color], fill_mode="solid")
    if s.type == "mesh":
        normals = trimesh.Trimesh(s.vertices, s.faces, process=False).vertex_normals
        return rr.Mesh3D(
            vertex_positions=s.vertices, triangle_indices=s.faces, vertex_normals=normals, albedo_factor=color
        )
    return None


def compile_attached_model(rec: Recording) -> mujoco.MjModel | None:
    """Recompile the model attached to a recording (None if it has none)."""
    if rec.model_xml is None:
        return None
    try:
        return mujoco.MjModel.from_xml_string(rec.model_xml, rec.assets)
    except ValueError as exc:
        raise InputError(f"recording {rec.path}: attached model does not compile ({exc})") from None


def log_recording(rec: Recording, stream: rr.RecordingStream) -> None:
    """Send the whole recording to a Rerun stream."""
    stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    stream.log("info", rr.TextDocument(_info_text(rec), media_type="text/markdown"), static=True)
    model = compile_attached_model(rec)
    if model is not None:
        for s in drawable_geoms(model):
            base = "world" if s.body == WORLD_FRAME else f"world/{s.body}"
            path = f"{base}/{s.name}"
            arche = _shape_archetype(s)
            if arche is None:
                continue
            stream.log(path, rr.Transform3D(translation=s.pos, quaternion=wxyz_to_xyzw(s.quat_wxyz)), static=True)
            stream.log(path, arche, static=True)
    if len(rec.tf_times_s):
        times = rr.TimeColumn(TIMELINE, duration=rec.tf_times_s)
        quats = wxyz_to_xyzw(rec.quaternions_wxyz)
        for j, name in enumerate(rec.frame_names):
            stream.send_columns(
                f"world/{name}",
                indexes=[times],
                columns=rr.Transform3D.columns(translation=rec.positions[:, j], quaternion=quats[:, j]),
            )
    for name, (t, v) in sorted(rec.metrics.items()):
        stream.send_columns(
            f"metrics/{name}", indexes=[rr.TimeColumn(TIMELINE, duration=t)], columns=rr.Scalars.columns(scalars=v)
        )
    if rec.events:
        texts = [f"{e['kind']}: {e.get('message', '')}".rstrip(": ") for e in rec.events]
        stream.send_columns(
            "events",
            indexes=[rr.TimeColumn(TIMELINE, duration=[e["t_s"] for e in rec.events])],
            columns=rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)),
        )


def _info_text(rec: Recording) -> str:
    md = rec.metadata
    lines = [f"# {md.get('scenario', '?')} (seed {md.get('seed', '?')})", "", "| parameter | value |", "|---|---|"]
    units = md.get("units", {})
    for k, v in md.get("parameters", {}).items():
        unit = units.get(k)
        lines.append(f"| {k} | {v}{' ' + unit if unit else ''} |")
    return "\n".join(lines)


def play(recording: Path | str, *, save: Path | str | None = None, spawn: bool = False) -> Path | None:
    """Replay ``recording`` into an ``.rrd`` file (``save``) and/or a spawned viewer.

    The ``.rrd`` is written to a temporary file and renamed when complete.

    Returns:
        The saved path, or None when only spawning.
    """
    if save is None and not spawn:
        raise InputError("play: give --save OUT.rrd or --spawn")
    if save is not None:  # checked before any work (feedsim.outputs)
        save = Path(save)
        if save.suffix != ".rrd":
            raise InputError(f"--save {save}: Rerun recordings are .rrd files")
        outputs.check_writable(save, what="--save")
    viewer = viewer_executable() if spawn else None
    rec = read_recording(recording)
    rec_id = f"{rec.metadata.get('scenario')}-seed{rec.metadata.get('seed')}"
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=rec_id)
    pending = None
    try:
        if save is not None:
            pending = outputs.begin(save, None, what="--save", check=False)
            stream.save(pending.tmp_path)
        if spawn:
            rr.spawn(connect=save is None, recording=stream, executable_path=viewer)
        log_recording(rec, stream)
        stream.flush()
        stream.disconnect()
        if pending is not None:
            pending.commit()
            return save
    except BaseException:
        if pending is not None:
            pending.discard()
        raise
    return None


def viewer_executable() -> str:
    """The Rerun viewer: next to the running interpreter (the venv's ``bin/``), else on PATH.

    Raises:
        InputError: no ``rerun`` executable found, or (Linux) no display to open it on.
    """
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("play --spawn: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); use --save OUT.rrd")
    found = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if found is None:
        raise InputError(
            f"play --spawn: the Rerun viewer 'rerun' is neither in {Path(sys.executable).parent} nor on PATH "
            "(pip install rerun-sdk, or use --save OUT.rrd)"
        )
    return found
