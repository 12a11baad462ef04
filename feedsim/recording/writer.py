"""Write a feedsim MCAP recording, atomically.

The file is written to a temporary file beside the target and renamed onto
the target only by :meth:`Recorder.commit`; :meth:`Recorder.abort` (or leaving
the ``with`` block by an exception) deletes it, so an interrupted or failed run
never leaves a half-written file at the target path and never clobbers an
earlier recording there.

All log times are simulated time (ns), never wall-clock time, so the same
scenario and seed give byte-identical ``/tf`` payloads.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import mujoco
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from feedsim.jsonable import jsonable
from feedsim.recording import topics
from feedsim.recording.foxglove import frame_transforms, scene_update, sim_time_ns
from feedsim.recording.geometry import body_names


def _json_bytes(obj: Any) -> bytes:
    return json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


class Recorder:
    """An MCAP recording being written.

    Use as a context manager; call :meth:`commit` to publish the file::

        with Recorder(path) as rec:
            rec.write_metadata({...})
            rec.attach_model(model, xml, assets)
            rec.write_tf(t_s, data)
            rec.commit()

    Args:
        path: the final ``.mcap`` path; its folder is created if needed.
        tf_rate_hz: nominal rate of ``/tf`` frames in simulated time (informative;
            the caller decides when to call :meth:`write_tf`).
    """

    def __init__(self, path: Path | str, *, tf_rate_hz: float = 100.0) -> None:
        self.path = Path(path)
        self.tf_rate_hz = float(tf_rate_hz)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp")
        self._tmp_path = Path(tmp)
        self._fh = os.fdopen(fd, "wb")
        self._writer = Writer(self._fh, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="feedsim")
        self._channels: dict[str, int] = {}
        self._names: list[str] | None = None
        self._done = False

    # -- channels -----------------------------------------------------------------
    def _proto_channel(self, topic: str, message_class: type) -> int:
        if topic not in self._channels:
            schema_id = register_schema(self._writer, message_class)
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.Protobuf, schema_id=schema_id
            )
        return self._channels[topic]

    def _json_channel(self, topic: str, schema: dict) -> int:
        if topic not in self._channels:
            schema_id = self._writer.register_schema(
                name=schema["title"], encoding=SchemaEncoding.JSONSchema, data=_json_bytes(schema)
            )
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.JSON, schema_id=schema_id
            )
        return self._channels[topic]

    def _write(self, channel: int, t_ns: int, data: bytes) -> None:
        self._writer.add_message(channel_id=channel, log_time=t_ns, publish_time=t_ns, data=data)

    # -- content ------------------------------------------------------------------
    def write_metadata(self, metadata: dict[str, Any]) -> None:
        """Write the run's metadata (``/feedsim/metadata`` at t = 0 and an MCAP metadata record)."""
        record = {"format_version": topics.FORMAT_VERSION, "tf_rate_hz": self.tf_rate_hz, **metadata}
        self._write(self._json_channel(topics.METADATA, topics.METADATA_SCHEMA), 0, _json_bytes(record))
        self._writer.add_metadata("feedsim", {k: json.dumps(jsonable(v), sort_keys=True) for k, v in record.items()})

    def attach_model(self, model: mujoco.MjModel, xml: str, assets: dict[str, bytes]) -> None:
        """Attach the compiled MJCF and its assets, and write the ``/scene`` geometry."""
        self._writer.add_attachment(0, 0, topics.MODEL_ATTACHMENT, "application/xml", xml.encode())
        for name in sorted(assets):
            self._writer.add_attachment(0, 0, topics.ASSET_PREFIX + name, "application/octet-stream", assets[name])
        self._names = body_names(model)
        self._write(self._proto_channel(topics.SCENE, SceneUpdate), 0, scene_update(model).SerializeToString())

    def write_tf(self, t_s: float, data: mujoco.MjData) -> None:
        """Write every body's world pose (``data.xpos``/``data.xquat``) at simulated time ``t_s``."""
        if self._names is None:
            raise RuntimeError("attach_model() must be called before write_tf()")
        t_ns = sim_time_ns(t_s)
        msg = frame_transforms(t_ns, self._names, data.xpos[1:], data.xquat[1:])
        self._write(self._proto_channel(topics.TF, FrameTransforms), t_ns, msg.SerializeToString())

    def write_event(self, t_s: float, kind: str, message: str = "", **data: Any) -> None:
        """An event on ``/feedsim/events`` (``kind`` e.g. ``settled``, ``fell_off``)."""
        payload = {"t_s": float(t_s), "kind": kind, "message": message, "data": data}
        self._write(self._json_channel(topics.EVENTS, topics.EVENT_SCHEMA), sim_time_ns(t_s), _json_bytes(payload))

    def write_metric(self, t_s: float, name: str, value: float) -> None:
        """A named scalar sample on ``/feedsim/metrics``."""
        payload = {"t_s": float(t_s), "name": name, "value": float(value)}
        self._write(self._json_channel(topics.METRICS, topics.METRIC_SCHEMA), sim_time_ns(t_s), _json_bytes(payload))

    # -- lifetime -----------------------------------------------------------------
    def commit(self) -> Path:
        """Finish the file and rename it onto the target path; returns the path."""
        if self._done:
            raise RuntimeError("recording already closed")
        self._writer.finish()
        self._fh.close()
        os.replace(self._tmp_path, self.path)
        self._done = True
        return self.path

    def abort(self) -> None:
        """Discard the temporary file; the target path is left untouched."""
        if self._done:
            return
        self._done = True
        try:
            self._fh.close()
        finally:
            self._tmp_path.unlink(missing_ok=True)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if not self._done:
            self.abort()
