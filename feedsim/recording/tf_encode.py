"""Vectorised protobuf encoding of many ``/tf`` frames at once (``foxglove.FrameTransforms``).

Byte for byte what the protobuf runtime (upb) writes for :func:`feedsim.recording.foxglove.
tf_template` filled with each frame (the tests compare the two): fields in number order; the
``timestamp``, ``translation`` and ``rotation`` sub-messages always present; proto3 scalars
left out when zero (a double is zero when all its bits are, so -0.0 is written).  Encoding
T frames is a few NumPy operations instead of T x N Python attribute writes.
"""

from __future__ import annotations

import numpy as np

_MAX_VARINT = 5  # seconds and nanoseconds below 2**35 (a simulated run of up to 1000 years)


def _varint_bytes(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``v`` (...,) non-negative integers -> bytes (..., 5) uint8 and their count (...,) (0 for v = 0)."""
    v = v.astype(np.int64)
    if np.any(v < 0) or np.any(v >= 1 << (7 * _MAX_VARINT)):
        raise ValueError("timestamp out of the encodable range")
    shifts = 7 * np.arange(_MAX_VARINT)
    groups = (v[..., None] >> shifts) & 0x7F
    nbytes = np.where(v > 0, 1 + np.floor(np.log2(np.maximum(v, 1)) / 7).astype(np.int64), 0)
    more = np.arange(_MAX_VARINT) < (nbytes[..., None] - 1)
    return (groups | (more << 7)).astype(np.uint8), nbytes


def _doubles(values: np.ndarray, first_tag: int) -> tuple[np.ndarray, np.ndarray]:
    """(..., K) doubles -> (..., K*9) bytes (tag + 8 little-endian bytes each) and a keep mask."""
    k = values.shape[-1]
    raw = np.ascontiguousarray(values, dtype="<f8").view(np.uint8).reshape(*values.shape, 8)
    tags = (np.arange(first_tag, first_tag + k) << 3 | 1).astype(np.uint8)  # wire type 1: 64-bit
    out = np.concatenate([np.broadcast_to(tags, values.shape)[..., None], raw], axis=-1)
    present = values.view(np.uint64) != 0
    keep = np.broadcast_to(present[..., None], (*values.shape, 9))
    return out.reshape(*values.shape[:-1], k * 9), keep.reshape(*values.shape[:-1], k * 9)


def encode_frame_transforms(
    t_ns: np.ndarray, positions: np.ndarray, quats_wxyz: np.ndarray, parent: str, children: list[str]
) -> list[bytes]:
    """Serialised ``FrameTransforms`` for T frames of N bodies.

    Args:
        t_ns: (T,) simulated times, integer ns (every transform's ``timestamp``).
        positions: (T, N, 3) translations, m.
        quats_wxyz: (T, N, 4) rotations, MuJoCo order (written as x, y, z, w).
        parent: every transform's ``parent_frame_id``; children: the N ``child_frame_id``.

    Raises:
        ValueError: a transform longer than 127 bytes (a child name over ~40 characters): the
            caller then encodes with the protobuf runtime.
    """
    t_ns = np.asarray(t_ns, dtype=np.int64)
    T, N = positions.shape[:2]
    sec, nsec = np.divmod(t_ns, 1_000_000_000)
    sec_b, sec_n = _varint_bytes(sec)
    ns_b, ns_n = _varint_bytes(nsec)
    # timestamp body: [0x08 sec...][0x10 nanos...], each left out when zero
    ts = np.concatenate([np.full((T, 1), 0x08, np.uint8), sec_b, np.full((T, 1), 0x10, np.uint8), ns_b], axis=1)
    ts_keep = np.concatenate(
        [(sec_n > 0)[:, None], np.arange(_MAX_VARINT) < sec_n[:, None], (ns_n > 0)[:, None],
         np.arange(_MAX_VARINT) < ns_n[:, None]], axis=1,
    )  # fmt: skip
    ts_len = ts_keep.sum(axis=1)  # (T,)
    tr, tr_keep = _doubles(positions, 1)  # (T, N, 27)
    q = quats_wxyz[..., [1, 2, 3, 0]]
    rot, rot_keep = _doubles(q, 1)  # (T, N, 36)
    tr_len, rot_len = tr_keep.sum(axis=-1), rot_keep.sum(axis=-1)  # (T, N)
    parent_b = b"\x12" + bytes([len(parent)]) + parent.encode()
    pieces, keeps = [], []
    ft_len_const = 2 + len(parent_b) + 2 + 2  # timestamp, translation, rotation tags+lengths; parent
    for j, child in enumerate(children):
        child_b = b"\x1a" + bytes([len(child.encode())]) + child.encode()
        ft_len = ft_len_const + len(child_b) + ts_len + tr_len[:, j] + rot_len[:, j]  # (T,)
        if np.any(ft_len > 127) or len(parent) > 127 or len(child.encode()) > 127:
            raise ValueError("transform too long for the vectorised encoder")
        head = np.stack([np.full(T, 0x0A), ft_len, np.full(T, 0x0A), ts_len], axis=1).astype(np.uint8)
        mid = np.broadcast_to(np.frombuffer(parent_b + child_b, np.uint8), (T, len(parent_b) + len(child_b)))
        tr_head = np.stack([np.full(T, 0x22), tr_len[:, j]], axis=1).astype(np.uint8)
        rot_head = np.stack([np.full(T, 0x2A), rot_len[:, j]], axis=1).astype(np.uint8)
        pieces += [head, ts, mid, tr_head, tr[:, j], rot_head, rot[:, j]]
        keeps += [np.ones((T, 4), bool), ts_keep, np.ones(mid.shape, bool), np.ones((T, 2), bool), tr_keep[:, j],
                  np.ones((T, 2), bool), rot_keep[:, j]]
    data = np.concatenate(pieces, axis=1)
    keep = np.concatenate(keeps, axis=1)
    flat = data[keep].tobytes()
    ends = np.cumsum(keep.sum(axis=1))
    starts = np.concatenate([[0], ends[:-1]])
    return [flat[a:b] for a, b in zip(starts.tolist(), ends.tolist(), strict=True)]
