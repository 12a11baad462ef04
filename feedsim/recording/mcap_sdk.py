"""``foxglove-sdk``'s MCAP writer (Rust) behind the few ``mcap.writer.Writer`` methods the
:class:`~feedsim.recording.writer.Recorder` calls.

Messages are written with ``publish_time`` = ``log_time`` (simulated time, ns); zstd chunks,
chunk and data-section CRCs on; one compression thread, so the bytes do not depend on timing.
"""

from __future__ import annotations

from typing import IO, Any

import numpy as np


class SdkMcapWriter:
    """An MCAP file being written by ``foxglove-sdk`` on the open binary file ``fh``."""

    def __init__(self, fh: IO[bytes]) -> None:
        import foxglove
        from foxglove.mcap import MCAPWriteOptions

        self._fx = foxglove
        self._ctx = foxglove.Context()  # channels of this file only
        opts = MCAPWriteOptions(compression_threads=0, calculate_data_section_crc=True, calculate_chunk_crcs=True)
        self._mcap = foxglove.open_mcap(fh, context=self._ctx, writer_options=opts)
        self._schemas: list[Any] = []
        self._channels: list[Any] = []
        self._log: list[Any] = []

    def start(self, profile: str = "", library: str = "") -> None:
        """The SDK writes the header (its own library name) when opened."""

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        self._schemas.append(self._fx.Schema(name=name, encoding=encoding, data=data))
        return len(self._schemas)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int, metadata: Any = None) -> int:
        ch = self._fx.Channel(
            topic, schema=self._schemas[schema_id - 1], message_encoding=message_encoding, context=self._ctx
        )
        self._channels.append(ch)
        self._log.append(ch.base.log)  # the Rust channel: the Python wrapper re-reads the encoding per call
        return len(self._channels)

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        self._log[channel_id - 1](data, log_time, None)

    def add_messages(self, channel_ids: Any, log_times: Any, payloads: Any) -> None:
        """Messages in this order (the SDK takes them one per call)."""
        logs = self._log
        for c, t, data in zip(np.asarray(channel_ids).tolist(), np.asarray(log_times).tolist(), payloads, strict=True):
            logs[c - 1](data, t, None)

    def add_attachment(self, create_time: int, log_time: int, name: str, media_type: str, data: bytes) -> None:
        self._mcap.attach(log_time=log_time, create_time=create_time, name=name, media_type=media_type, data=data)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._mcap.write_metadata(name, data)

    def finish(self) -> None:
        self._mcap.close()
