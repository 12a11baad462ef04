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
_SHIFTS = 7 * np.arange(_MAX_VARINT)  # each varint byte's bit offset
_BYTE_INDEX = np.arange(_MAX_VARINT)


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
    n_dbl = N * _FIELDS
    v = np.empty((T, 2), np.int64)  # seconds, nanoseconds
    np.divmod(t_ns, 1_000_000_000, out=(v[:, 0], v[:, 1]))
    if (v[:, 0] >> (7 * _MAX_VARINT)).any():  # negative (shifted: -1) or 2**35 s and more
        raise ValueError("timestamp out of the encodable range")
    varint_n = np.searchsorted(_VARINT_STARTS, v, side="right")  # (T, 2): how many of the starts v reaches
    # (T, 56N + 10): the doubles' bytes, then the seconds' and the nanoseconds' varint bytes
    row = np.empty((T, 8 * n_dbl + 2 * _MAX_VARINT), np.uint8)
    vals = row[:, : 8 * n_dbl].view("<f8").reshape(T, N, _FIELDS)
    vals[..., :3] = positions
    vals[..., 3:6] = quats_wxyz[..., 1:]
    vals[..., 6] = quats_wxyz[..., 0]
    row[:, 8 * n_dbl :].reshape(T, 2, _MAX_VARINT)[:] = ((v[..., None] >> _SHIFTS) & 0x7F) | (
        (_BYTE_INDEX < varint_n[..., None] - 1) << 7
    )
    present = vals.reshape(T, n_dbl).view(np.uint64) != 0  # (T, 7N): a zero double is left out
    order, bounds = _group(varint_n, present)
    parent_field, child_fields = _fields(parent, tuple(children))
    width = row.shape[1]
    firsts = order[bounds[:-1]]  # one frame of each layout: its key (see _layout), all keys in one buffer
    keys = np.concatenate([varint_n[firsts].astype(np.uint8), present[firsts]], axis=1).tobytes()
    k = 2 + n_dbl
    layouts = [_record_layout(keys[g * k : (g + 1) * k], parent_field, child_fields, width) for g in range(len(firsts))]
    if len(layouts) == 1:  # every frame laid out alike
        return _fill(*layouts[0], row)
    grouped = row[order]  # the frames of layout 0, then of layout 1...
    encoded: list[bytes] = []
    for g, layout in enumerate(layouts):
        encoded += _fill(*layout, grouped[bounds[g] : bounds[g + 1]])
    out = np.empty(T, object)
    out[order] = encoded
    return out.tolist()


_KEY_BITS = 57  # presence flags that vary between frames, packed with the varint lengths into one int64


def _group(varint_n: np.ndarray, present: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frames grouped by layout (the two varint lengths and which doubles are present): the frame
    indices ordered by layout (stable) and the G + 1 bounds of the G groups in that order.

    Only the presence flags that differ between frames take part (a body that does not move, or
    sits at the origin, has the same flags in every frame): with up to :data:`_KEY_BITS` of them
    the key is one int64.
    """
    T = len(varint_n)
    key = varint_n[:, 0] + 8 * varint_n[:, 1]  # each 0-5: 6 bits
    some, every = present.any(axis=0), present.all(axis=0)
    varying = np.flatnonzero(some != every)
    if varying.size > _KEY_BITS:
        rows = np.concatenate([varint_n.astype(np.uint8), present[:, varying]], axis=1)
        _, inverse = np.unique(rows.view(f"V{rows.shape[1]}").ravel(), return_inverse=True)
        key = inverse.ravel()
    elif varying.size:
        key = key + present[:, varying].astype(np.int64) @ _bit_weights(varying.size)
    counts = np.bincount(key) if key.max() < 4 * T + 4096 else np.unique(key, return_counts=True)[1]
    counts = counts[counts > 0]
    if len(counts) == 1:
        return np.arange(1), np.array([0, T])
    order = np.argsort(key, kind="stable")
    bounds = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(counts, out=bounds[1:])
    return order, bounds


@functools.lru_cache(maxsize=64)
def _bit_weights(k: int) -> np.ndarray:
    """(k,) int64 weights 64, 128, ...: k flags as bits above the 6 bits of the varint lengths."""
    w = np.left_shift(np.int64(64), np.arange(k, dtype=np.int64))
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
) -> tuple[np.ndarray, np.dtype, np.dtype, np.dtype]:
    """:func:`_layout` as two structured dtypes with the same fields: one per run of variable
    bytes (a double's 8, a varint's), at its offset in the template (``dst``) and in a frame's
    row of ``width`` bytes (``src``); assigning a ``src`` view to a ``dst`` view copies each run
    for all frames in one strided loop (not byte by byte).  Returns (template as uint8, dst, src,
    the void dtype of a whole message)."""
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
    return template, dst_t, src_t, np.dtype(f"V{len(tmpl)}")


def _fill(template: np.ndarray, dst_t: np.dtype, src_t: np.dtype, void_t: np.dtype, rows: np.ndarray) -> list[bytes]:
    """The template filled from each row of ``rows`` (C-contiguous (n, width) uint8; see
    :func:`_record_layout`), one ``bytes`` per row."""
    block = np.empty((len(rows), len(template)), np.uint8)
    block[:] = template
    if dst_t.names:  # every double and varint byte of every frame: one copy per run of bytes
        block.view(dst_t)[:, 0] = rows.view(src_t)[:, 0]
    # one bytes object per row, made in C (a void item is its raw bytes, trailing zeros included)
    return block.view(void_t).ravel().tolist()
