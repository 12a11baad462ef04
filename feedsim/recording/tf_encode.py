"""Vectorised protobuf encoding of many ``/tf`` frames at once (``foxglove.FrameTransforms``).

Byte for byte what the protobuf runtime (upb) writes for :func:`feedsim.recording.foxglove.
tf_template` filled with each frame (the tests compare the two): fields in number order; the
``timestamp``, ``translation`` and ``rotation`` sub-messages always present; proto3 scalars
left out when zero (a double is zero when all its bits are, so -0.0 is written).

Only two things make one frame's bytes laid out differently from another's: how many varint
bytes the timestamp's seconds and nanoseconds take (none when zero), and which doubles are
zero.  Frames are grouped by that layout (a handful of groups: t = 0, whole seconds, the
varint lengths of the nanoseconds); each group's layout is worked out once in Python, and its
frames are filled in with one NumPy gather.  Encoding T frames costs a few NumPy operations per
group instead of T x N Python attribute writes.
"""

from __future__ import annotations

import functools

import numpy as np

_MAX_VARINT = 5  # seconds and nanoseconds below 2**35 (a simulated run of up to 1000 years)
_FIELDS = 7  # doubles per transform: translation x, y, z; rotation x, y, z, w


def _varint(n: int) -> bytes:
    """Protobuf base-128 varint of ``n`` >= 0."""
    out = bytearray()
    while n > 0x7F:
        out.append(n & 0x7F | 0x80)
        n >>= 7
    out.append(n)
    return bytes(out)


_VARINT_STARTS = 1 << (7 * np.arange(_MAX_VARINT))  # the smallest value of each varint length 1..5


def _varint_bytes(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``v`` (...,) non-negative integers -> bytes (..., 5) uint8 and their count (...,) (0 for v = 0)."""
    v = v.astype(np.int64)
    if v.size and (v.min() < 0 or v.max() >= 1 << (7 * _MAX_VARINT)):
        raise ValueError("timestamp out of the encodable range")
    groups = (v[..., None] >> (7 * np.arange(_MAX_VARINT))) & 0x7F
    nbytes = np.searchsorted(_VARINT_STARTS, v, side="right")  # how many of the starts v reaches
    more = np.arange(_MAX_VARINT) < (nbytes[..., None] - 1)
    return (groups | (more << 7)).astype(np.uint8), nbytes


@functools.lru_cache(maxsize=1024)
def _layout(key: bytes, parent_field: bytes, child_fields: tuple[bytes, ...]) -> tuple[bytes, np.ndarray, np.ndarray]:
    """One layout's template, and its variable bytes as index arrays ``dst``, ``src``: template
    byte ``dst[i]`` is a frame's row byte ``src[i]`` (read-only int arrays, one gather per layout).

    ``key`` = (seconds varint length, nanoseconds varint length, 7N presence flags), one byte
    each.  Sources index a frame's row ``[7N doubles as 8 bytes each | seconds varint (5) |
    nanoseconds varint (5)]``.
    """
    sec_n, ns_n, present = key[0], key[1], [bool(b) for b in key[2:]]
    n_doubles = len(present)
    ts = bytearray()
    ts_src: list[int] = []
    if sec_n:
        ts += b"\x08"
        ts_src += [-1] + [8 * n_doubles + k for k in range(sec_n)]
        ts += bytes(sec_n)
    if ns_n:
        ts += b"\x10"
        ts_src += [-1] + [8 * n_doubles + _MAX_VARINT + k for k in range(ns_n)]
        ts += bytes(ns_n)
    out = bytearray()
    dst: list[int] = []
    src: list[int] = []
    for j, child_field in enumerate(child_fields):
        body = bytearray(b"\x0a" + _varint(len(ts)))
        at = len(body)
        body += ts
        var = [(at + i, s) for i, s in enumerate(ts_src) if s >= 0]
        body += parent_field + child_field
        for tag, fields in ((0x22, range(0, 3)), (0x2A, range(3, 7))):
            kept = [f for f in fields if present[j * _FIELDS + f]]
            body += bytes([tag]) + _varint(9 * len(kept))
            for f in kept:
                body.append((f - fields.start + 1) << 3 | 1)  # field number, wire type 1 (64-bit)
                var += [(len(body) + b, 8 * (j * _FIELDS + f) + b) for b in range(8)]
                body += bytes(8)
        head = b"\x0a" + _varint(len(body))
        base = len(out) + len(head)
        dst += [base + d for d, _ in var]
        src += [s for _, s in var]
        out += head + body
    dst_a, src_a = np.array(dst, np.intp), np.array(src, np.intp)
    dst_a.flags.writeable = src_a.flags.writeable = False
    return bytes(out), dst_a, src_a


def encode_frame_transforms(
    t_ns: np.ndarray, positions: np.ndarray, quats_wxyz: np.ndarray, parent: str, children: list[str]
) -> list[bytes]:
    """Serialised ``FrameTransforms`` for T frames of N bodies, one ``bytes`` per frame.

    Args:
        t_ns: (T,) simulated times, integer ns (every transform's ``timestamp``).
        positions: (T, N, 3) translations, m.
        quats_wxyz: (T, N, 4) rotations, MuJoCo order (written as x, y, z, w).
        parent: every transform's ``parent_frame_id``; children: the N ``child_frame_id``.

    Raises:
        ValueError: a negative time (or one past 2**35 s).
    """
    t_ns = np.asarray(t_ns, dtype=np.int64)
    T, N = positions.shape[:2]
    if T == 0:
        return []
    varint_b, varint_n = _varint_bytes(np.stack(np.divmod(t_ns, 1_000_000_000), axis=1))  # (T, 2, 5), (T, 2)
    vals = np.empty((T, N, _FIELDS), "<f8")
    vals[..., :3] = positions
    vals[..., 3:6] = quats_wxyz[..., 1:]
    vals[..., 6] = quats_wxyz[..., 0]
    vals = vals.reshape(T, N * _FIELDS)
    # (T, 56N + 10): the doubles' bytes, then the seconds' and the nanoseconds' varint bytes
    row = np.concatenate([vals.view(np.uint8), varint_b.reshape(T, 2 * _MAX_VARINT)], axis=1)
    keys = np.concatenate([varint_n, vals.view(np.uint64) != 0], axis=1).astype(np.uint8)
    # One layout per distinct key (a handful: t = 0, whole seconds, the nanoseconds' varint length);
    # up to 7 bodies the key is one int64 (sorting those is a fraction of sorting the byte rows)
    if keys.shape[1] <= _INT_KEY_MAX:
        key_of = keys.astype(np.int64) @ _key_weights(keys.shape[1])
    else:
        key_of = keys.view(f"V{keys.shape[1]}").ravel()
    _, first, inverse = np.unique(key_of, return_index=True, return_inverse=True)
    parent_field, child_fields = _fields(parent, tuple(children))
    width = row.shape[1]
    layouts = [_record_layout(keys[i].tobytes(), parent_field, child_fields, width) for i in first.tolist()]
    if len(layouts) == 1:  # every frame laid out alike
        return _fill(*layouts[0], row)
    order = np.argsort(inverse, kind="stable")  # the frames of layout 0, then of layout 1...
    bounds = np.searchsorted(inverse[order], np.arange(len(layouts) + 1)).tolist()
    grouped = row[order]
    encoded: list[bytes] = []
    for g, layout in enumerate(layouts):
        encoded += _fill(*layout, grouped[bounds[g] : bounds[g + 1]])
    out: list[bytes] = [b""] * T
    for i, payload in zip(order.tolist(), encoded, strict=True):
        out[i] = payload
    return out


_INT_KEY_MAX = 2 + 7 * 7  # key bytes (2 varint lengths, 7N presence flags) that fit one int64 key


@functools.lru_cache(maxsize=64)
def _key_weights(width: int) -> np.ndarray:
    """Weights making a layout key one int64: the two varint lengths (0-5) in 3 bits each, then
    one bit per presence flag (read-only (width,) int64)."""
    w = np.empty(width, np.int64)
    w[0], w[1] = 1, 8
    w[2:] = np.left_shift(1, 6 + np.arange(width - 2, dtype=np.int64))
    w.flags.writeable = False
    return w


@functools.lru_cache(maxsize=256)
def _fields(parent: str, children: tuple[str, ...]) -> tuple[bytes, tuple[bytes, ...]]:
    """The ``parent_frame_id`` field and each transform's ``child_frame_id`` field, as bytes."""

    def field(tag: int, s: str) -> bytes:
        b = s.encode()
        return bytes([tag]) + _varint(len(b)) + b

    return field(0x12, parent), tuple(field(0x1A, c) for c in children)


@functools.lru_cache(maxsize=1024)
def _record_layout(
    key: bytes, parent_field: bytes, child_fields: tuple[bytes, ...], width: int
) -> tuple[np.ndarray, np.dtype, np.dtype]:
    """:func:`_layout` as two structured dtypes with the same fields: one per run of variable
    bytes (a double's 8, a varint's), at its offset in the template (``dst``) and in a frame's
    row of ``width`` bytes (``src``); assigning a ``src`` view to a ``dst`` view copies each run
    for all frames in one strided loop (not byte by byte).  Returns (template as uint8, dst, src)."""
    tmpl, dst, src = _layout(key, parent_field, child_fields)
    runs: list[list[int]] = []  # [template offset, row offset, length]
    for d, s in zip(dst.tolist(), src.tolist(), strict=True):
        if runs and runs[-1][0] + runs[-1][2] == d and runs[-1][1] + runs[-1][2] == s:
            runs[-1][2] += 1
        else:
            runs.append([d, s, 1])
    names = [f"f{i}" for i in range(len(runs))]
    formats = [f"V{r[2]}" for r in runs]
    dst_t = np.dtype({"names": names, "formats": formats, "offsets": [r[0] for r in runs], "itemsize": len(tmpl)})
    src_t = np.dtype({"names": names, "formats": formats, "offsets": [r[1] for r in runs], "itemsize": width})
    template = np.frombuffer(tmpl, np.uint8)
    return template, dst_t, src_t


def _fill(template: np.ndarray, dst_t: np.dtype, src_t: np.dtype, rows: np.ndarray) -> list[bytes]:
    """The template filled from each row of ``rows`` (C-contiguous (n, width) uint8; see
    :func:`_record_layout`), one ``bytes`` per row."""
    block = np.empty((len(rows), len(template)), np.uint8)
    block[:] = template
    if dst_t.names:  # every double and varint byte of every frame: one copy per run of bytes
        block.view(dst_t)[:, 0] = rows.view(src_t)[:, 0]
    # one bytes object per row, made in C (a void item is its raw bytes, trailing zeros included)
    return block.view(f"V{len(template)}").ravel().tolist()
