"""Read a feedsim MCAP recording back into arrays."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from mcap.exceptions import McapError
from mcap.reader import make_reader

from feedsim.errors import InputError
from feedsim.recording import topics


@dataclass
class Recording:
    """The content of one recording.

    Attributes:
        path: the file read.
        metadata: the ``/feedsim/metadata`` record.
        model_xml: the attached compiled MJCF (None if the run had no model).
        assets: attached asset files, name -> bytes.
        tf_times_s: (T,) simulated times of the ``/tf`` frames, s.
        frame_names: the N child frames (bodies) in ``/tf`` order.
        positions: (T, N, 3) world positions, metres.
        quaternions_wxyz: (T, N, 4) world orientations, MuJoCo order.
        tf_payloads: the raw serialised ``/tf`` messages, in order.
        events: the ``/feedsim/events`` records, in order.
        metrics: name -> (times_s (K,), values (K,)).
        scene_payload: the raw ``/scene`` message, or None.
        predictions: the ``/feedsim/predictions`` records in log-time order
            (``topics.PREDICTION_SCHEMA``; quaternions are ``quat_xyzw``).
    """

    path: Path
    metadata: dict
    model_xml: str | None
    assets: dict[str, bytes]
    tf_times_s: np.ndarray
    frame_names: list[str]
    positions: np.ndarray
    quaternions_wxyz: np.ndarray
    tf_payloads: list[bytes] = field(repr=False)
    events: list[dict]
    metrics: dict[str, tuple[np.ndarray, np.ndarray]]
    scene_payload: bytes | None = field(default=None, repr=False)
    predictions: list[dict] = field(default_factory=list)


def read_recording(path: Path | str) -> Recording:
    """Read ``path``.

    Raises:
        InputError: missing, unreadable or not a feedsim MCAP file.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"recording {path}: no such file")
    try:
        with path.open("rb") as fh:
            reader = make_reader(fh)
            metadata: dict = {}
            events: list[dict] = []
            metric_samples: dict[str, list[tuple[float, float]]] = {}
            tf_payloads: list[bytes] = []
            scene_payload = None
            predictions: list[dict] = []
            for _schema, channel, message in reader.iter_messages():
                if channel.topic == topics.TF:
                    tf_payloads.append(message.data)
                elif channel.topic == topics.METADATA:
                    metadata = json.loads(message.data)
                elif channel.topic == topics.EVENTS:
                    events.append(json.loads(message.data))
                elif channel.topic == topics.METRICS:
                    m = json.loads(message.data)
                    for name, value in m["values"].items():
                        metric_samples.setdefault(name, []).append((m["t_s"], np.nan if value is None else value))
                elif channel.topic == topics.SCENE:
                    scene_payload = message.data
                elif channel.topic == topics.PREDICTIONS:
                    predictions.append(json.loads(message.data))
            fh.seek(0)
            model_xml, assets = None, {}
            for att in make_reader(fh).iter_attachments():
                if att.name == topics.MODEL_ATTACHMENT:
                    model_xml = att.data.decode()
                elif att.name.startswith(topics.ASSET_PREFIX):
                    assets[att.name[len(topics.ASSET_PREFIX) :]] = bytes(att.data)
    except (McapError, OSError, ValueError, EOFError) as exc:
        raise InputError(f"recording {path}: not a readable MCAP file ({type(exc).__name__}: {exc})") from None
    if not metadata:
        raise InputError(f"recording {path}: no {topics.METADATA} record; not a feedsim recording")
    times, names, pos, quat = _decode_tf(tf_payloads)
    metrics = {k: (np.array([t for t, _ in v]), np.array([x for _, x in v])) for k, v in metric_samples.items()}
    return Recording(
        path=path,
        metadata=metadata,
        model_xml=model_xml,
        assets=assets,
        tf_times_s=times,
        frame_names=names,
        positions=pos,
        quaternions_wxyz=quat,
        tf_payloads=tf_payloads,
        events=events,
        metrics=metrics,
        scene_payload=scene_payload,
        predictions=predictions,
    )


def _decode_tf(payloads: list[bytes]) -> tuple[np.ndarray, list[str], np.ndarray, np.ndarray]:
    if not payloads:
        return np.zeros(0), [], np.zeros((0, 0, 3)), np.zeros((0, 0, 4))
    first = FrameTransforms.FromString(payloads[0])
    names = [t.child_frame_id for t in first.transforms]
    T, N = len(payloads), len(names)
    times = np.empty(T)
    pos = np.empty((T, N, 3))
    quat = np.empty((T, N, 4))
    for i, data in enumerate(payloads):
        msg = FrameTransforms.FromString(data)
        if len(msg.transforms) != N:
            raise InputError("recording: /tf frames change their body set mid-recording")
        stamp = msg.transforms[0].timestamp if N else None
        times[i] = stamp.seconds + stamp.nanos * 1e-9 if stamp is not None else 0.0
        for j, tr in enumerate(msg.transforms):
            pos[i, j] = (tr.translation.x, tr.translation.y, tr.translation.z)
            quat[i, j] = (tr.rotation.w, tr.rotation.x, tr.rotation.y, tr.rotation.z)
    return times, names, pos, quat
