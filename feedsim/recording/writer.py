"""Write a feedsim MCAP recording, atomically, at a small cost to the simulation.

The file is written to a temporary file beside the target and renamed onto
the target only by :meth:`Recorder.commit`; :meth:`Recorder.abort` (or leaving
the ``with`` block without committing) deletes it, so an interrupted or failed
run never leaves a half-written file at the target path and never clobbers an
earlier recording there.

While the simulation runs, the recorder only copies each frame's poses into byte buffers (one
memcpy of ``xpos`` and of ``xquat``) and keeps each metrics sample as a dict, with the other
records in order (a record made while nothing is buffered - the metadata, the model,
predictions before the run - is written at once).  At :meth:`Recorder.commit` (and every
:data:`BULK_FRAMES` frames, or :data:`MAX_BUFFERED` records) it encodes all buffered ``/tf``
frames at once (:func:`~feedsim.recording.tf_encode.encode_frame_transforms`, byte-identical to
the protobuf runtime's), all metrics samples with one ``orjson`` call over a NumPy array per
name set (byte-identical to :func:`metrics_json`), and writes the messages in batches of
NumPy-built records through the ``mcap`` package's writer (:mod:`feedsim.recording.mcap_bulk`,
zstd level :data:`ZSTD_LEVEL`).  No thread competes with the simulation for the GIL.  The file
is byte for byte what the same records written one by one give (the thread candidate in
:mod:`feedsim.recording.backends`).  ``benchmarks/bench_runner.py`` measures the cost against a
writer thread, a writer process and ``foxglove-sdk`` (Rust); figures in
``docs/recording-format.md`` (*Recording cost*).  What is left is mostly fixed per file, not per
frame: code run for the first time after the physics (NumPy calls, the MCAP records and summary,
zstd) at the commit, and the setup (the temporary file, metadata, model attachment, ``/scene``);
the file is not ``fsync``ed unless asked (``durable``).  All log times are
simulated time (ns), never wall-clock time, and nothing depends on timing, so the same scenario
and seed give a byte-identical file.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import orjson
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType
from mcap_protobuf.schema import build_file_descriptor_set

from feedsim import outputs
from feedsim.jsonable import jsonable
from feedsim.recording import topics
from feedsim.recording.foxglove import event_log, prediction_scene_update, scene_update, sim_time_ns, tf_template
from feedsim.recording.geometry import GeomShape, body_names, drawable_geoms
from feedsim.recording.mcap_bulk import BulkWriter
from feedsim.recording.tf_encode import encode_frame_transforms

# Records are handed to a writer thread (feedsim.recording.backends) in batches: one hand-over
# per batch, not per message, keeps the two threads from trading the GIL at every frame.
_BATCH = 64
BULK_FRAMES = 4096  # /tf frames buffered before an intermediate write (4096 x N x 7 doubles)
ZSTD_LEVEL = 1  # chunk compression: 60 % of level 3's time on a drop-test recording, 3 % larger
MAX_BUFFERED = 65536  # records of any kind buffered before an intermediate write


# json.dumps with these options makes a JSONEncoder per call: made once
_RECORD_JSON = json.JSONEncoder(sort_keys=True, separators=(",", ":"), allow_nan=False)  # the JSON channels' payloads
_SORTED_JSON = json.JSONEncoder(sort_keys=True)  # json.dumps(value, sort_keys=True): the MCAP metadata record's values


def _json_bytes(obj: Any) -> bytes:
    """A JSON channel's payload: ``jsonable(obj)``, keys sorted, no spaces, no NaN."""
    return _RECORD_JSON.encode(jsonable(obj)).encode()


_JSON_SCHEMAS: dict[str, bytes] = {}


def _json_schema(title: str, schema: dict) -> bytes:
    """A JSON channel's schema bytes (:func:`_json_bytes` of ``schema``), made once per title:
    the schemas are the module constants of :mod:`feedsim.recording.topics`."""
    data = _JSON_SCHEMAS.get(title)
    if data is None:
        data = _JSON_SCHEMAS[title] = _json_bytes(schema)
    return data


@functools.cache
def _proto_schema(message_class: type) -> bytes:
    """The schema of a protobuf channel: the serialised FileDescriptorSet of ``message_class`` and
    its imports, as ``mcap_protobuf.schema.register_schema`` writes it (built once per class)."""
    return build_file_descriptor_set(message_class).SerializeToString()


def _ns(t_s: np.ndarray) -> np.ndarray:
    """:func:`~feedsim.recording.foxglove.sim_time_ns` of every element (``int(round(t * 1e9))``:
    both round half to even), int64 ns."""
    return np.rint(np.asarray(t_s, dtype=float) * 1e9).astype(np.int64)


def metrics_json(t_s: float, values: dict[str, float]) -> bytes:
    """One ``/feedsim/metrics`` payload: ``{"t_s": t_s, "values": {name: value}}`` as orjson
    writes it (no spaces, names in the dict's order, floats as the shortest text that reads back
    to the same double, non-finite values as ``null``).  The reference for
    :func:`_encode_metrics`, which writes the same bytes for many samples at once."""
    return orjson.dumps({"t_s": float(t_s), "values": {str(k): float(v) for k, v in values.items()}})


def _doubles(values: Any) -> np.ndarray:
    """``values`` (numbers: a list, an iterable or an array) as a float64 array, as
    ``np.array(list(values), np.float64)`` gives it: through ``np.fromiter`` (no search for the
    items' shape and type, which costs ``np.array`` more than the conversion), ``np.array``'s own
    conversion where that refuses an item."""
    if isinstance(values, np.ndarray):
        return values.astype(np.float64, copy=False)
    items = values if isinstance(values, list) else list(values)
    try:
        return np.fromiter(items, np.float64, len(items))
    except (TypeError, ValueError):
        return np.array(items, np.float64)


def _encode_metrics(times: Any, runs: list[tuple[int, tuple]], flat: list[Any], n: int) -> list[bytes]:
    """:func:`metrics_json` of ``n`` samples as :meth:`Recorder.write_metrics` buffers them:
    ``times`` (n,) s; ``runs`` the (first sample, names) of each run of samples with the same
    names, in order; ``flat`` every sample's values one after the other.

    The floats of all samples with the same names are written by one orjson call over a NumPy
    array (orjson formats a float64 array's items as it formats Python floats, and non-finite
    ones as ``null``), then put into one template per name set with one bytes ``%``: no Python
    work per float (``repr`` of a double's 17 digits, what ``json`` does, cost more than the rest
    of the recording).
    """
    if not n:
        return []
    t = _doubles(times)
    values = _doubles(flat)
    if len(runs) == 1:  # one name set (the usual case)
        names = runs[0][1]
        return _metrics_lines(names, t, values.reshape(n, len(names)))
    by_names: dict[tuple, list[tuple[int, int, int]]] = {}  # names -> (first, stop, offset in flat)
    offset = 0
    for (first, names), (stop, _) in zip(runs, [*runs[1:], (n, ())], strict=True):
        by_names.setdefault(names, []).append((first, stop, offset))
        offset += (stop - first) * len(names)
    out: list[bytes] = [b""] * n
    for names, parts in by_names.items():
        k = len(names)
        idx = np.concatenate([np.arange(first, stop) for first, stop, _ in parts])
        vals = np.concatenate([values[o : o + (stop - first) * k] for first, stop, o in parts]).reshape(len(idx), k)
        for i, line in zip(idx.tolist(), _metrics_lines(names, t[idx], vals), strict=True):
            out[i] = line
    return out


def _metrics_lines(names: tuple, t: np.ndarray, values: np.ndarray) -> list[bytes]:
    """The payloads of samples at times ``t`` (n,) with ``values`` (n, len(names)), in order."""
    n, k = values.shape
    arr = np.empty((n, k + 1), np.float64)
    arr[:, 0] = t
    arr[:, 1:] = values
    tokens = orjson.dumps(arr.ravel(), option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].split(b",")
    fields = b",".join(orjson.dumps(str(name)).replace(b"%", b"%%") + b":%b" for name in names)
    template = b'{"t_s":%b,"values":{' + fields + b"}}"
    # orjson escapes newlines in names, so no line holds one but the separators
    return (b"\n".join([template] * n) % tuple(tokens)).split(b"\n")


def _finite_scalar(what: str, value: Any) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return v


def _finite_array(what: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of ``shape`` (-1: any length), all finite."""
    if value is None:
        raise ValueError(f"{what} is required")
    a = np.asarray(value, dtype=float)
    if a.ndim != len(shape) or any(n not in (-1, m) for n, m in zip(shape, a.shape, strict=True)):
        raise ValueError(f"{what} must have shape {shape}, got {a.shape}")
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be non-empty and finite")
    return a


class _CountedFile:
    """A file just created, as an MCAP writer uses it (``write``, ``tell``, ``flush``): the
    position counted here, so ``tell`` asks the kernel nothing (a buffered file's ``tell`` is an
    ``lseek``; the writer asks five times per recording, each a system call after the physics)."""

    __slots__ = ("_file", "_pos")

    def __init__(self, file: Any) -> None:
        self._file = file
        self._pos = 0  # (a new, empty file)

    def write(self, data: Any) -> int:
        n = self._file.write(data)
        self._pos += n
        return n

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        self._file.flush()


class Recorder:
    """An MCAP recording being written.

    Use as a context manager; call :meth:`commit` to publish the file::

        with Recorder(path) as rec:
            rec.write_metadata({...})
            rec.attach_model(model, xml, assets)
            rec.write_tf(t_s, data)
            rec.commit()

    Args:
        path: the final ``.mcap`` path (see :func:`feedsim.outputs.check_writable` for folders).
        tf_rate_hz: nominal rate of ``/tf`` frames in simulated time (stored in the
            metadata; the caller decides when to call :meth:`write_tf`).
        durable: ``fsync`` the file before renaming it onto ``path``
            (:meth:`feedsim.outputs.PendingFile.commit`).  Off by default: a recording is
            reproduced exactly from its scenario and seed, and the rename already makes it
            all-or-nothing whatever happens to the process; the flush would only guard it
            against a power cut in the seconds after the run, at a disk flush per file (in a
            sweep, one per run).
    """

    def __init__(self, path: Path | str, *, tf_rate_hz: float = 100.0, durable: bool = False) -> None:
        self.path = Path(path)
        self.tf_rate_hz = float(tf_rate_hz)
        self.durable = bool(durable)
        # feedsim.outputs: checked up front (InputError naming the path), umask-honouring mode,
        # removed on error and on SIGTERM.
        self._pending = outputs.begin(self.path, "wb", what="recording")
        self._tmp_path = self._pending.tmp_path
        self._fh = self._pending.file
        self._writer: Any = None  # the MCAP writer, made by _start_worker (in the worker's process)
        self._channels: dict[str, int] = {}
        self._tf_names: list[str] | None = None  # the /tf child frames (set by attach_model)
        self._tf_msg: FrameTransforms | None = None  # the protobuf runtime's /tf message (_tf_template)
        self._tf_fields: list[tuple] = []  # (timestamp, translation, rotation) sub-messages of _tf_msg
        self._body_shapes: dict[str, list[GeomShape]] = {}  # drawable geoms per body, for prediction ghosts
        self._done = False
        self._error: BaseException | None = None
        self._batch: list[tuple[Any, tuple]] = []
        self._start_worker()

    # -- buffering and writing (feedsim.recording.backends has the other candidates) ----------
    def _new_writer(self) -> Any:
        """The MCAP writer on ``self._fh``: the ``mcap`` package's, with a batch call for many
        messages (:class:`~feedsim.recording.mcap_bulk.BulkWriter`); zstd chunks, chunk and
        data-section CRCs on (DataEnd's data_section_crc lets a reader tell a damaged file)."""
        out = _CountedFile(self._fh)
        writer = BulkWriter(out, compression=CompressionType.ZSTD, enable_data_crcs=True, zstd_level=ZSTD_LEVEL)
        writer.start(profile="", library="feedsim")
        return writer

    def _finish_file(self) -> None:
        """Write the MCAP summary and footer (after the last records are written)."""
        self._finished = True  # one finish() only, even if it fails
        self._writer.finish()

    def _start_worker(self) -> None:
        self._writer = self._new_writer()
        self._kinds = bytearray()  # every buffered record's kind, in order: 0 /tf frame, 1 metrics, 2 other
        self._times: list[float] = []  # simulated time of each buffered /tf frame and metrics sample, in order, s
        self._n_tf = 0  # buffered /tf frames
        self._m_runs: list[tuple[int, tuple]] = []  # (first sample, names) of each run of metrics samples
        self._m_values: list[Any] = []  # the buffered metrics samples' values, one after the other
        self._n_m = 0  # buffered metrics samples
        self._other: list[tuple[Callable[..., None], tuple]] = []  # the other records, (fn, args)
        self._tf_data: Any = None  # the MjData whose xpos, xquat write_tf copies (None: checked first)
        self._aborting = False

    def _submit(self, fn: Callable[..., None], *args: Any) -> None:
        if self._done:
            raise RuntimeError("recording already closed")
        if not self._kinds:  # nothing buffered to come first (metadata, model, predictions before the run)
            fn(*args)
            return
        self._other.append((fn, args))
        self._kinds.append(2)
        if len(self._kinds) >= MAX_BUFFERED:
            self._flush()

    def _flush(self) -> None:
        """Encode the buffered /tf frames and metrics samples, each kind all at once, and write
        every buffered record in order: the messages between two other records as one batch
        (``BulkWriter.add_messages``), a channel registered just before its first message (the
        order ``add_message`` per record gives)."""
        kinds = np.frombuffer(self._kinds, np.uint8)
        t_s = _doubles(self._times)  # (a list append per record costs less in the run than an array's)
        other, n_tf = self._other, self._n_tf
        m_runs, m_values, n_m = self._m_runs, self._m_values, self._n_m
        self._kinds, self._times, self._other, self._n_tf = bytearray(), [], [], 0
        self._m_runs, self._m_values, self._n_m = [], [], 0
        t_ns = _ns(t_s)
        msg_kinds = kinds[kinds != 2] if other else kinds  # the messages' kinds, in order
        is_tf = msg_kinds == 0
        n = len(msg_kinds)
        payloads: list[bytes] = []
        if n:
            tf_ns = t_ns[is_tf] if n_tf < n else t_ns
            tf_payloads: list[bytes] = []
            if n_tf:
                pos = np.frombuffer(self._tf_pos, np.float64).reshape(n_tf, -1, 3)[:, 1:]
                quat = np.frombuffer(self._tf_quat, np.float64).reshape(n_tf, -1, 4)[:, 1:]
                self._tf_pos, self._tf_quat = bytearray(), bytearray()
                try:
                    tf_payloads = encode_frame_transforms(tf_ns, pos, quat, topics.WORLD_FRAME, self._tf_names)
                except ValueError:  # a time the vectorised encoder cannot take: the protobuf runtime
                    tf_payloads = [self._tf_payload(int(tf_ns[k]), pos[k], quat[k]) for k in range(n_tf)]
            if n_tf == n:
                payloads = tf_payloads
            else:
                m_payloads = _encode_metrics(t_s[~is_tf] if n_tf else t_s, m_runs, m_values, n_m)
                if not n_tf:
                    payloads = m_payloads
                else:  # interleaved in the order they were recorded
                    both = np.empty(n, object)
                    both[is_tf] = tf_payloads
                    both[~is_tf] = m_payloads
                    payloads = both.tolist()
        # what comes between the messages, in order: the other records (at the number of messages
        # before each) and each channel's registration (just before its first message)
        breaks = [(p - o, 0, o) for o, p in enumerate(np.flatnonzero(kinds == 2).tolist())]
        for kind, topic in ((0, topics.TF), (1, topics.METRICS)):
            if topic not in self._channels and (n_tf if kind == 0 else n - n_tf):
                breaks.append((int(np.argmax(msg_kinds == kind)), 1, kind))
        start = 0
        for at, what, which in [*sorted(breaks), (n, 2, 0)]:
            if at > start:
                tf_id, m_id = self._channels.get(topics.TF, 0), self._channels.get(topics.METRICS, 0)
                seg = is_tf[start:at]
                self._writer.add_messages(np.where(seg, tf_id, m_id), t_ns[start:at], payloads[start:at])
                start = at
            if what == 0:
                fn, args = other[which]
                fn(*args)
            elif what == 1 and which == 0:
                self._proto_channel(topics.TF, FrameTransforms)
            elif what == 1:
                self._json_channel(topics.METRICS, topics.METRIC_SCHEMA)

    def _tf_template(self) -> list[tuple]:
        """The /tf message for the protobuf runtime (:func:`tf_template`), made at its first use
        (only the per-record writers and the vectorised encoder's fallback use it); returns
        its (timestamp, translation, rotation) sub-messages, filled in place per frame."""
        if self._tf_msg is None:
            self._tf_msg = tf_template(self._tf_names)
            self._tf_fields = [(t.timestamp, t.translation, t.rotation) for t in self._tf_msg.transforms]
        return self._tf_fields

    def _tf_payload(self, t_ns: int, pos: np.ndarray, quat: np.ndarray) -> bytes:
        """One frame ((N, 3) positions, (N, 4) wxyz quaternions) serialised by the protobuf runtime
        (the template filled in place)."""
        sec, nsec = divmod(t_ns, 1_000_000_000)
        pos, quat = pos.tolist(), quat.tolist()
        for (stamp, tr, rot), p, q in zip(self._tf_template(), pos, quat, strict=True):
            stamp.seconds, stamp.nanos = sec, nsec
            tr.x, tr.y, tr.z = p
            rot.w, rot.x, rot.y, rot.z = q
        return self._tf_msg.SerializeToString()

    def _stop_thread(self) -> None:
        if not self._aborting:
            try:
                self._flush()
            except BaseException as exc:  # noqa: BLE001 - re-raised by commit()
                self._error = exc

    # -- channels (writer thread only) ------------------------------------------------
    def _proto_channel(self, topic: str, message_class: type) -> int:
        if topic not in self._channels:
            name, data = message_class.DESCRIPTOR.full_name, _proto_schema(message_class)
            schema_id = self._writer.register_schema(name=name, encoding=SchemaEncoding.Protobuf, data=data)
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.Protobuf, schema_id=schema_id
            )
        return self._channels[topic]

    def _json_channel(self, topic: str, schema: dict) -> int:
        if topic not in self._channels:
            schema_id = self._writer.register_schema(
                name=schema["title"], encoding=SchemaEncoding.JSONSchema, data=_json_schema(schema["title"], schema)
            )
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.JSON, schema_id=schema_id
            )
        return self._channels[topic]

    def _write(self, channel: int, t_ns: int, data: bytes) -> None:
        self._writer.add_message(channel_id=channel, log_time=t_ns, publish_time=t_ns, data=data)

    def _do_json(self, topic: str, schema: dict, t_ns: int, payload: dict) -> None:
        self._write(self._json_channel(topic, schema), t_ns, _json_bytes(payload))

    def _do_metadata(self, record: dict) -> None:
        """``record``: already :func:`jsonable` (:meth:`write_metadata`), so encoded as it is."""
        payload = _RECORD_JSON.encode(record).encode()
        self._write(self._json_channel(topics.METADATA, topics.METADATA_SCHEMA), 0, payload)
        self._writer.add_metadata("feedsim", {k: _SORTED_JSON.encode(v) for k, v in record.items()})

    def _do_model(self, model: mujoco.MjModel, xml: str, assets: dict[str, bytes], shapes: list[GeomShape]) -> None:
        self._writer.add_attachment(0, 0, topics.MODEL_ATTACHMENT, "application/xml", xml.encode())
        for name in sorted(assets):
            self._writer.add_attachment(0, 0, topics.ASSET_PREFIX + name, "application/octet-stream", assets[name])
        scene = scene_update(model, shapes=shapes).SerializeToString()
        self._write(self._proto_channel(topics.SCENE, SceneUpdate), 0, scene)

    def _do_tf(self, t_ns: int, xpos: np.ndarray, xquat: np.ndarray) -> None:
        self._write(self._proto_channel(topics.TF, FrameTransforms), t_ns, self._tf_payload(t_ns, xpos, xquat))

    def _do_metrics(self, t_ns: int, t_s: float, values: dict) -> None:
        self._write(self._json_channel(topics.METRICS, topics.METRIC_SCHEMA), t_ns, metrics_json(t_s, values))

    def _do_event(self, t_ns: int, payload: dict) -> None:
        self._do_json(topics.EVENTS, topics.EVENT_SCHEMA, t_ns, payload)
        self._write(self._proto_channel(topics.LOG, Log), t_ns, event_log(t_ns, payload).SerializeToString())

    def _do_prediction(self, t_ns: int, payload: dict, shapes: list[GeomShape]) -> None:
        self._write(self._json_channel(topics.PREDICTIONS, topics.PREDICTION_SCHEMA), t_ns, _json_bytes(payload))
        scene = prediction_scene_update(payload, shapes).SerializeToString()
        self._write(self._proto_channel(topics.PREDICTIONS_SCENE, SceneUpdate), t_ns, scene)

    # -- content (any thread) -------------------------------------------------------------
    def write_metadata(self, metadata: dict[str, Any]) -> None:
        """Write the run's metadata (``/feedsim/metadata`` at t = 0 and an MCAP metadata record)."""
        record = {"format_version": topics.FORMAT_VERSION, "tf_rate_hz": self.tf_rate_hz, **metadata}
        self._submit(self._do_metadata, jsonable(record))

    def attach_model(self, model: mujoco.MjModel, xml: str, assets: dict[str, bytes]) -> None:
        """Attach the compiled MJCF and its assets, and write the ``/scene`` geometry."""
        if self._tf_names is not None:
            raise RuntimeError("a recording holds one model; attach_model() was already called")
        self._tf_names = body_names(model)
        shapes = drawable_geoms(model)
        for shape in shapes:
            self._body_shapes.setdefault(shape.body, []).append(shape)
        # Frames as MuJoCo has them, appended to bytearrays (world body included: one memcpy of each
        # whole array through the buffer protocol costs a fraction of a NumPy item assignment);
        # times in a list, as float s (ns computed at the write, vectorised).
        self._tf_pos, self._tf_quat = bytearray(), bytearray()
        self._tf_shapes = ((model.nbody, 3), (model.nbody, 4))
        self._submit(self._do_model, model, xml, dict(assets), shapes)

    def write_tf(self, t_s: float, data: mujoco.MjData) -> None:
        """Write every body's world pose (``data.xpos``/``data.xquat``) at simulated time ``t_s``."""
        if data is not self._tf_data:  # a new MjData (or the recording closed): checked, once
            self._bind_tf(data)
        # MjData's arrays are views of fixed memory: one memcpy of each through the buffer protocol
        self._tf_pos += self._xpos
        self._tf_quat += self._xquat
        self._times.append(t_s)
        self._kinds.append(0)
        self._n_tf += 1
        if self._n_tf >= BULK_FRAMES or len(self._kinds) >= MAX_BUFFERED:
            self._flush()

    def _bind_tf(self, data: mujoco.MjData) -> None:
        """Check ``data`` and keep live views of its ``xpos`` and ``xquat`` for :meth:`write_tf`."""
        if self._tf_names is None:
            raise RuntimeError("attach_model() must be called before write_tf()")
        if self._done:
            raise RuntimeError("recording already closed")
        views = (data.xpos, data.xquat)
        if tuple(v.shape for v in views) != self._tf_shapes or not all(
            v.dtype == np.float64 and v.flags.c_contiguous for v in views
        ):
            raise ValueError(f"write_tf needs the MjData of the attached model (xpos {self._tf_shapes[0]})")
        self._xpos, self._xquat = (memoryview(v) for v in views)  # live views, no copy
        self._tf_data = data

    def write_event(self, t_s: float, kind: str, message: str = "", **data: Any) -> None:
        """An event on ``/feedsim/events`` (``kind`` e.g. ``settled``, ``fell_off``)."""
        payload = {"t_s": float(t_s), "kind": kind, "message": message, "data": jsonable(data)}
        self._submit(self._do_event, sim_time_ns(t_s), payload)

    def write_metrics(self, t_s: float, values: dict[str, float]) -> None:
        """Named scalars sampled at simulated time ``t_s``: one ``/feedsim/metrics`` message.

        ``values``: numbers by name (anything ``float()`` takes; non-finite ones are written as
        null); copied, so the caller may reuse the dict."""
        if self._done:
            raise RuntimeError("recording already closed")
        names = tuple(values)  # encoded at the next write (_encode_metrics)
        if not self._m_runs or names != self._m_runs[-1][1]:  # a new run of samples with these names
            self._m_runs.append((self._n_m, names))
        self._m_values.extend(values.values())
        self._n_m += 1
        self._times.append(t_s)
        self._kinds.append(1)
        if len(self._kinds) >= MAX_BUFFERED:
            self._flush()

    def write_prediction(
        self,
        t_s: float,
        kind: str,
        name: str,
        *,
        label: str = "",
        issued_t_s: float = 0.0,
        pos_m: Any = None,
        quat_xyzw: Any = None,
        points_m: Any = None,
        times_s: Any = None,
        fate: str | None = None,
    ) -> None:
        """What a planner predicted about body ``name``: one ``/feedsim/predictions`` record
        (schema ``topics.PREDICTION_SCHEMA``) and its ghost on ``/feedsim/predictions/scene``.

        Args:
            t_s: simulated time the prediction refers to, s (the message's log time).
            kind: ``pose`` (needs ``pos_m`` (3,) m and ``quat_xyzw`` (4,), world frame),
                ``trajectory`` (needs ``points_m`` (N, 3) m, optional ``times_s`` (N,) s) or
                ``fate`` (needs ``fate``, e.g. ``fed``/``rejected``; optional ``pos_m``).
            label: which prediction about ``name`` (``rest_pose``, ``goal``...); a later record
                with the same name and label replaces the earlier one in the viewers.
            issued_t_s: simulated time at which the prediction was made, s.

        Raises:
            ValueError: unknown kind, missing or non-finite values, wrong shapes.
        """
        if kind not in topics.PREDICTION_KINDS:
            raise ValueError(f"prediction kind must be one of {topics.PREDICTION_KINDS}, got {kind!r}")
        t_s, issued_t_s = _finite_scalar("t_s", t_s), _finite_scalar("issued_t_s", issued_t_s)
        payload: dict[str, Any] = {
            "t_s": t_s,
            "issued_t_s": issued_t_s,
            "kind": kind,
            "name": str(name),
            "label": str(label),
            "pos_m": None,
            "quat_xyzw": None,
            "points_m": None,
            "times_s": None,
            "fate": None,
        }
        if kind == "pose":
            payload["pos_m"] = _finite_array("pos_m", pos_m, (3,)).tolist()
            q = _finite_array("quat_xyzw", quat_xyzw, (4,))
            norm = float(np.linalg.norm(q))
            if abs(norm - 1.0) > 1e-3:
                raise ValueError(f"quat_xyzw must be a unit quaternion, |q| = {norm}")
            payload["quat_xyzw"] = (q / norm).tolist()
        elif kind == "trajectory":
            pts = _finite_array("points_m", points_m, (-1, 3))
            payload["points_m"] = pts.tolist()
            if times_s is not None:
                payload["times_s"] = _finite_array("times_s", times_s, (len(pts),)).tolist()
        else:
            if not isinstance(fate, str) or not fate:
                raise ValueError("a fate prediction needs fate, a non-empty string")
            payload["fate"] = fate
            if pos_m is not None:
                payload["pos_m"] = _finite_array("pos_m", pos_m, (3,)).tolist()
        shapes = self._body_shapes.get(str(name), [])
        self._submit(self._do_prediction, sim_time_ns(t_s), payload, shapes)

    def write_metric(self, t_s: float, name: str, value: float) -> None:
        """One named scalar sample (see :meth:`write_metrics`)."""
        self.write_metrics(t_s, {name: value})

    # -- lifetime -----------------------------------------------------------------
    def commit(self) -> Path:
        """Finish the file and rename it onto the target path; returns the path."""
        if self._done:
            raise RuntimeError("recording already closed")
        self._done = True
        self._tf_data = None  # write_tf checks again (and raises)
        self._stop_thread()
        if self._error is not None:
            self._discard()
            raise RuntimeError(f"recording {self.path}: writing failed") from self._error
        try:
            self._finish_file()
            self._pending.commit(durable=self.durable)
        except BaseException:
            self._discard()
            raise
        return self.path

    def _discard(self) -> None:
        # Close the MCAP writer before its file goes (feedsim.outputs removes it): an SDK writer
        # left open logs "Failed to close MCAP writer" when collected, a second stderr line.
        writer, self._writer = self._writer, None
        if writer is not None and not getattr(self, "_finished", False):
            with contextlib.suppress(Exception):
                writer.finish()
        self._pending.discard()

    def abort(self) -> None:
        """Discard the temporary file; the target path is left untouched."""
        if self._done:
            return
        self._done = True
        self._tf_data = None
        self._aborting = True  # nothing more to encode: the file is thrown away
        self._stop_thread()
        self._discard()

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if not self._done:
            self.abort()
