"""The ``mcap`` package's :class:`~mcap.writer.Writer` with a batch call for many messages.

Why this exists: ``mcap.writer.Writer`` (and ``foxglove-sdk``'s Rust writer) take one message
per Python call, which costs 2-5 us each (a ``Message`` record object, five ``struct.pack``
writes, a message-index tuple; in the SDK, a streaming zstd write per message), about as much as
the recording's whole budget per 100 Hz frame (:mod:`feedsim.recording.writer`).  Neither has a
batch API.  :meth:`BulkWriter.add_messages` builds the Message records of a whole batch with
NumPy (the record header is fixed: opcode, length, channel id, sequence, log and publish time)
and their message indexes as arrays, and hands them to the library's own chunk builder; the
library still does everything else - header, schemas and channels, attachments, metadata,
chunk compression and CRCs, chunk indexes, statistics, the summary and the footer.

The result is byte for byte what ``Writer.add_message`` called once per message in the same
order writes (chunks are cut after the same message; indexes and statistics list channels in
the same order); ``tests/test_recording.py`` compares the two files.

The batch reaches into the writer's chunk builder and statistics, which ``mcap`` keeps private
(``Writer.__chunk_builder``...): :class:`BulkWriter` checks for them when made and, where a
future ``mcap`` renames them, writes the batch through ``add_message`` one by one (the same
file, at the per-message cost).
"""

from __future__ import annotations

import struct
import threading
import zlib
from collections.abc import Sequence
from typing import Any

import numpy as np
import zstandard
from mcap.opcode import Opcode
from mcap.records import Chunk, ChunkIndex
from mcap.writer import CompressionType, IndexType, Writer

# A Message record's fixed part: opcode, record length, channel id, sequence, log time, publish time.
_HEADER = np.dtype(
    [("opcode", "u1"), ("length", "<u8"), ("channel_id", "<u2"), ("sequence", "<u4"), ("log_time", "<u8"),
     ("publish_time", "<u8")]
)  # fmt: skip
_HEADER_BYTES = _HEADER.itemsize  # 31: packed, as the MCAP spec lays it out
_HEADER_STRUCT = struct.Struct("<BQHIQQ")  # the same, for one message
_SMALL = 8  # batches up to this many messages are added one by one (NumPy's overhead is not worth it)
_PRIVATE = ("_Writer__chunk_builder", "_Writer__statistics", "_Writer__chunk_size", "_Writer__maybe_finalize_chunk")
# what the chunk compression at a chosen zstd level (BulkWriter's zstd_level) also reads
_PRIVATE_CHUNK = ("_Writer__compression", "_Writer__enable_crcs", "_Writer__flush", "_Writer__stream",
                  "_Writer__record_builder", "_Writer__index_types", "_Writer__chunk_indices")  # fmt: skip


_COMPRESSORS = threading.local()  # per thread (a ZstdCompressor is not for concurrent use): level -> compressor


def _compressor(level: int) -> zstandard.ZstdCompressor:
    """This thread's zstd compressor at ``level``, made once: making one (its context) costs about
    as much as compressing a drop-test chunk, and ``compress`` writes the same frame either way."""
    cache = getattr(_COMPRESSORS, "by_level", None)
    if cache is None:
        cache = _COMPRESSORS.by_level = {}
    comp = cache.get(level)
    if comp is None:
        comp = cache[level] = zstandard.ZstdCompressor(level=level)
    return comp


class _ArrayMessageIndex:
    """One channel's message index in the current chunk: (log time, offset) pairs kept as arrays
    and written as one ``MessageIndex`` record (what ``mcap.records.MessageIndex.write`` writes)."""

    def __init__(self, channel_id: int) -> None:
        self.channel_id = channel_id
        self._parts: list[np.ndarray] = []
        self._pending: list[tuple[int, int]] = []  # single entries (BulkWriter's small batches)

    def add(self, log_times: np.ndarray, offsets: np.ndarray) -> None:
        self._gather()
        pairs = np.empty((len(log_times), 2), "<u8")  # (what np.stack then astype makes, in two copies)
        pairs[:, 0] = log_times
        pairs[:, 1] = offsets
        self._parts.append(pairs)

    def add_one(self, log_time: int, offset: int) -> None:
        self._pending.append((log_time, offset))

    def _gather(self) -> None:
        if self._pending:
            self._parts.append(np.array(self._pending, "<u8").reshape(-1, 2))
            self._pending = []

    def write(self, stream: Any) -> None:
        self._gather()
        body = np.concatenate(self._parts).tobytes()
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        stream.write4(len(body))
        stream.write(body)
        stream.finish_record()


def _first_seen(ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct values of ``ids`` (channel ids, >= 0) in order of first appearance, and how
    often each occurs."""
    counts = np.bincount(ids)  # a batch holds a few channels: no sort of the whole batch
    values = np.flatnonzero(counts)
    if len(values) <= 4:
        first = [int(np.argmax(ids == v)) for v in values.tolist()]
        order = np.argsort(first, kind="stable")
        return values[order], counts[values[order]]
    values, first, counts = np.unique(ids, return_index=True, return_counts=True)
    order = np.argsort(first, kind="stable")
    return values[order], counts[order]


class BulkWriter(Writer):
    """``mcap.writer.Writer`` plus :meth:`add_messages` (same arguments as ``Writer``).

    Args:
        zstd_level: with ZSTD compression, the zstd level of the chunks, one compressor reused
            for every chunk (None: the library's ``zstandard.compress``, level 3).  Level 1
            compresses a drop-test recording in 60 % of level 3's time, 3 % larger.
    """

    def __init__(self, *args: Any, zstd_level: int | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._batched = all(hasattr(self, name) for name in _PRIVATE) and self._Writer__chunk_builder is not None
        self._zstd = None
        if (zstd_level is not None and self._batched and all(hasattr(self, name) for name in _PRIVATE_CHUNK)
                and self._Writer__compression == CompressionType.ZSTD):  # fmt: skip
            self._zstd = _compressor(zstd_level)

    def _Writer__finalize_chunk(self) -> None:  # noqa: N802 - overrides Writer.__finalize_chunk
        """The library's chunk finalisation (mcap 1.x ``Writer.__finalize_chunk``), compressing
        with this writer's zstd compressor."""
        if self._zstd is None:
            Writer._Writer__finalize_chunk(self)
            return
        cb = self._Writer__chunk_builder
        if cb.num_messages == 0:
            return
        self._Writer__statistics.chunk_count += 1
        chunk_data = cb.end()
        compressed = self._zstd.compress(chunk_data)
        chunk = Chunk(
            compression="zstd",
            data=compressed,
            message_start_time=cb.message_start_time,
            message_end_time=cb.message_end_time,
            uncompressed_crc=zlib.crc32(chunk_data) if self._Writer__enable_crcs else 0,
            uncompressed_size=len(chunk_data),
        )
        self._Writer__flush()
        builder, stream = self._Writer__record_builder, self._Writer__stream
        chunk_start_offset = stream.tell()
        chunk.write(builder)
        chunk_index = ChunkIndex(
            message_start_time=chunk.message_start_time,
            message_end_time=chunk.message_end_time,
            chunk_start_offset=chunk_start_offset,
            chunk_length=builder.count,
            message_index_offsets={},
            message_index_length=0,
            compression=chunk.compression,
            compressed_size=len(compressed),
            uncompressed_size=chunk.uncompressed_size,
        )
        self._Writer__flush()
        index_start = stream.tell()
        if self._Writer__index_types & IndexType.MESSAGE:
            for channel_id, index in cb.message_indices.items():
                chunk_index.message_index_offsets[channel_id] = index_start + builder.count
                index.write(builder)
        chunk_index.message_index_length = builder.count
        self._Writer__flush()
        self._Writer__chunk_indices.append(chunk_index)
        cb.reset()

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        self.add_messages([channel_id], [log_time], [data], publish_times=[publish_time], sequences=[sequence])

    def add_messages(
        self,
        channel_ids: Sequence[int] | np.ndarray,
        log_times: Sequence[int] | np.ndarray,
        payloads: Sequence[bytes],
        *,
        publish_times: Sequence[int] | np.ndarray | None = None,
        sequences: Sequence[int] | np.ndarray | None = None,
    ) -> None:
        """Add ``len(payloads)`` messages in this order, as ``add_message`` would one by one.

        Args:
            channel_ids: (M,) registered channel ids.
            log_times: (M,) log times, integer ns.
            payloads: the M message bodies.
            publish_times: (M,) publish times, ns (default: the log times).
            sequences: (M,) sequence numbers (default 0).
        """
        m = len(payloads)
        if m == 0:
            return
        if m <= _SMALL and self._batched:
            publish_times = log_times if publish_times is None else publish_times
            sequences = [0] * m if sequences is None else sequences
            for row in zip(channel_ids, log_times, payloads, publish_times, sequences, strict=True):
                self._add_one(*(int(x) for x in row[:2]), row[2], *(int(x) for x in row[3:]))
            return
        channel_ids = np.asarray(channel_ids, np.int64)
        log_times = np.asarray(log_times, np.int64)
        publish_times = log_times if publish_times is None else np.asarray(publish_times, np.int64)
        sequences = None if sequences is None else np.asarray(sequences, np.int64)  # None: all 0
        if not self._batched:
            seqs = [0] * m if sequences is None else sequences.tolist()
            for row in zip(channel_ids.tolist(), log_times.tolist(), payloads, publish_times.tolist(), seqs,
                           strict=True):  # fmt: skip
                super().add_message(*row)
            return
        stats = self._Writer__statistics
        lo, hi = int(log_times.min()), int(log_times.max())
        stats.message_start_time = lo if stats.message_count == 0 else min(stats.message_start_time, lo)
        stats.message_end_time = max(stats.message_end_time, hi)
        channels = _first_seen(channel_ids)
        for c, n in zip(*(a.tolist() for a in channels), strict=True):
            stats.channel_message_counts[c] += n
        stats.message_count += m

        if not isinstance(payloads, list):
            payloads = list(payloads)
        lengths = np.fromiter(map(len, payloads), np.int64, m)
        rec_len = _HEADER_BYTES + lengths
        cb, limit = self._Writer__chunk_builder, self._Writer__chunk_size
        ends = np.cumsum(rec_len)  # each record's end, from the batch's start
        if cb.count + int(ends[-2] if m > 1 else 0) <= limit:  # no chunk closed before the last message
            self._append(cb, channel_ids, log_times, publish_times, sequences, payloads, rec_len, ends, channels[0],
                         (lo, hi))  # fmt: skip
            self._Writer__maybe_finalize_chunk()
            return
        i = 0
        while i < m:
            # The library closes a chunk after the first message that takes it past chunk_size.
            part_ends = ends[i:] - (ends[i - 1] if i else 0)  # each record's end, from this part's start
            over = np.flatnonzero(cb.count + part_ends > limit)
            j = i + int(over[0]) + 1 if over.size else m
            seq = None if sequences is None else sequences[i:j]
            self._append(cb, channel_ids[i:j], log_times[i:j], publish_times[i:j], seq, payloads[i:j], rec_len[i:j],
                         part_ends[: j - i])  # fmt: skip
            self._Writer__maybe_finalize_chunk()
            i = j

    def _add_one(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int) -> None:
        """One message, as ``Writer.add_message`` adds it (into this class's message indexes)."""
        stats, cb = self._Writer__statistics, self._Writer__chunk_builder
        stats.message_start_time = log_time if stats.message_count == 0 else min(stats.message_start_time, log_time)
        stats.message_end_time = max(stats.message_end_time, log_time)
        stats.channel_message_counts[channel_id] += 1
        stats.message_count += 1
        index = cb.message_indices.get(channel_id)
        if index is None:
            index = cb.message_indices[channel_id] = _ArrayMessageIndex(channel_id)
        index.add_one(log_time, cb.count)
        cb.message_start_time = log_time if cb.num_messages == 0 else min(cb.message_start_time, log_time)
        cb.message_end_time = max(cb.message_end_time, log_time)
        cb.num_messages += 1
        head = _HEADER_STRUCT.pack(Opcode.MESSAGE, _HEADER_BYTES - 9 + len(data), channel_id, sequence, log_time,
                                   publish_time)  # fmt: skip
        cb.record_writer.write(head)
        cb.record_writer.write(data)
        self._Writer__maybe_finalize_chunk()

    @staticmethod
    def _append(
        cb: Any, channel_ids: np.ndarray, log_times: np.ndarray, publish_times: np.ndarray,
        sequences: np.ndarray | None, payloads: list[bytes], rec_len: np.ndarray, ends: np.ndarray,
        distinct: np.ndarray | None = None, lo_hi: tuple[int, int] | None = None,
    ) -> None:  # fmt: skip
        """Messages (arrays (M,), and the M bodies) into chunk builder ``cb``: records,
        message-index entries, start and end times.  ``rec_len``: each record's length (header and
        body); ``ends``: their cumulative sums (each record's end from the first's start);
        ``sequences`` None: all 0.  What the caller may have already: ``distinct`` (the channel ids
        in order of first appearance), ``lo_hi`` (the least and greatest log time)."""
        m = len(rec_len)
        head = np.zeros(m, _HEADER)
        head["opcode"] = Opcode.MESSAGE
        head["length"] = rec_len - 9  # the record body: all but opcode and length
        head["channel_id"] = channel_ids
        head["log_time"] = log_times
        if sequences is not None:
            head["sequence"] = sequences
        head["publish_time"] = publish_times
        records: list[bytes] = [b""] * (2 * m)  # header, body, header, body...
        records[0::2] = head.view(f"V{_HEADER_BYTES}").tolist()  # one bytes object per header, made in C
        records[1::2] = payloads
        offsets = ends + (cb.count - rec_len)
        for c in _first_seen(channel_ids)[0] if distinct is None else distinct:
            index = cb.message_indices.get(int(c))
            if index is None:
                index = cb.message_indices[int(c)] = _ArrayMessageIndex(int(c))
            mine = channel_ids == c
            index.add(log_times[mine], offsets[mine])
        lo, hi = (int(log_times.min()), int(log_times.max())) if lo_hi is None else lo_hi
        cb.message_start_time = lo if cb.num_messages == 0 else min(cb.message_start_time, lo)
        cb.message_end_time = max(cb.message_end_time, hi)
        cb.num_messages += m
        cb.record_writer.write(b"".join(records))
