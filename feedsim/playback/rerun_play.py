"""Replay a feedsim MCAP recording in Rerun (``feedsim play``).

The geometry is rebuilt from the attached compiled model (boxes, spheres,
cylinders, capsules, flat-shaded meshes), the body poses go on a ``sim_time`` timeline as
columns (one ``send_columns`` call per body, not one ``log`` per frame),
metrics become ``Scalars`` time series, events a text log, predictions translucent
ghosts (:mod:`feedsim.playback.predictions`), and the device's blueprint
(:mod:`feedsim.playback.blueprints`) lays out the views.

Entity layout: ``world/<body>`` carries the body's world pose over time,
``world/<body>/<geom>`` the static geom pose in the body and its shape;
``world/predicted/<body>/<label>`` the predictions; ``metrics/<name>``, ``events``,
``checks`` (the checks table), ``info`` (parameters and final metrics) and ``single_metrics``
(a table of the metrics sampled only once, which the blueprint shows instead of plotting them).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import mujoco
import rerun as rr

from feedsim import outputs
from feedsim.errors import InputError
from feedsim.playback import summary as text
from feedsim.playback.blueprints import SINGLE_METRICS, make_blueprint
from feedsim.playback.predictions import log_predictions
from feedsim.playback.shapes import shape_archetype
from feedsim.recording.geometry import GeomShape, drawable_geoms, wxyz_to_xyzw
from feedsim.recording.reader import Recording, read_recording
from feedsim.recording.topics import WORLD_FRAME

APPLICATION_ID = "feedsim"
TIMELINE = "sim_time"


def compile_attached_model(rec: Recording) -> mujoco.MjModel | None:
    """Recompile the model attached to a recording (None if it has none)."""
    if rec.model_xml is None:
        return None
    try:
        return mujoco.MjModel.from_xml_string(rec.model_xml, rec.assets)
    except ValueError as exc:
        raise InputError(f"recording {rec.path}: attached model does not compile ({exc})") from None


def body_shapes_of(model: mujoco.MjModel | None) -> dict[str, list[GeomShape]]:
    """Drawable geoms per body name (in the body frame); empty without a model."""
    out: dict[str, list[GeomShape]] = {}
    for s in drawable_geoms(model) if model is not None else []:
        out.setdefault(s.body, []).append(s)
    return out


def write_foxglove_layout(recording: Path | str, out: Path | str) -> Path:
    """Write a Foxglove layout for ``recording`` to ``out`` (:mod:`feedsim.playback.foxglove_layout`)."""
    from feedsim.playback.foxglove_layout import write_layout

    if Path(out).suffix != ".json":
        raise InputError(f"--foxglove-layout {out}: Foxglove layouts are .json files")
    outputs.check_writable(Path(out), what="--foxglove-layout")
    rec = read_recording(recording)
    return write_layout(rec, body_shapes_of(compile_attached_model(rec)), out)


def log_recording(rec: Recording, stream: rr.RecordingStream, *, blueprint: bool = True) -> None:
    """Send the whole recording to a Rerun stream, with the device's blueprint (``blueprint``)."""
    stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    summary = text.summary_of(rec.events)
    stream.log("info", rr.TextDocument(text.info_markdown(rec.metadata, summary), media_type="text/markdown"),
               static=True)
    stream.log("checks", rr.TextDocument(text.checks_markdown(summary), media_type="text/markdown"), static=True)
    _, once = text.split_metrics(rec.metrics)
    if once:  # shown as a table (the blueprint plots only metrics with two samples or more)
        stream.log(SINGLE_METRICS, rr.TextDocument(text.single_metrics_markdown(once), media_type="text/markdown"),
                   static=True)  # fmt: skip
    model = compile_attached_model(rec)
    body_shapes: dict[str, list[GeomShape]] = {}
    if model is not None:
        for s in drawable_geoms(model):
            body_shapes.setdefault(s.body, []).append(s)
            base = "world" if s.body == WORLD_FRAME else f"world/{s.body}"
            path = f"{base}/{s.name}"
            arche = shape_archetype(s)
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
    log_predictions(rec, stream, body_shapes, TIMELINE)
    for name, (t, v) in sorted(rec.metrics.items()):
        stream.send_columns(
            f"metrics/{name}", indexes=[rr.TimeColumn(TIMELINE, duration=t)], columns=rr.Scalars.columns(scalars=v)
        )
    if rec.events:
        texts = [text.event_line(e) for e in rec.events]
        stream.send_columns(
            "events",
            indexes=[rr.TimeColumn(TIMELINE, duration=[e["t_s"] for e in rec.events])],
            columns=rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)),
        )
    if blueprint:
        stream.send_blueprint(make_blueprint(rec, body_shapes))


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
