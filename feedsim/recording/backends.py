"""Other ways to run the :class:`~feedsim.recording.writer.Recorder`'s encoding, for the
recording-cost benchmark (``benchmarks/bench_runner.py``).

* :class:`ProcessRecorder` - the same encoding code, in a forked writer process fed batches of
  records (NumPy pose arrays, metric dicts) through a pipe: no GIL shared with the simulation.
  The child runs the very ``_do_*`` methods the thread runs, in the same order, so the file is
  byte-identical to the thread's.  POSIX only (``os.fork``).
* :class:`SdkRecorder` - today's thread, writing through the ``foxglove-sdk`` package's MCAP
  writer (Rust) instead of the ``mcap`` package's; same channels, schemas and payloads.  Its
  header names the SDK as the library, so its bytes differ from the thread's (but are the same
  run to run).

The default :class:`~feedsim.recording.writer.Recorder` stays the thread: see the benchmark
for the measured costs.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import traceback
from typing import Any

from feedsim.recording.foxglove import tf_template
from feedsim.recording.geometry import body_names
from feedsim.recording.writer import _BATCH, Recorder


class ProcessRecorder(Recorder):
    """A :class:`Recorder` whose encoding and writing run in a forked child process."""

    def _start_worker(self) -> None:
        if not hasattr(os, "fork"):
            raise RuntimeError("ProcessRecorder needs os.fork (POSIX)")
        self._fh.flush()  # nothing written yet: the child writes the whole file
        read_fd, write_fd = os.pipe()
        pid = os.fork()
        if pid == 0:  # child: encode and write, then leave without running the parent's atexit
            os.close(write_fd)
            code = 1
            try:
                signal.signal(signal.SIGTERM, signal.SIG_DFL)
                signal.signal(signal.SIGINT, signal.SIG_IGN)
                self._writer = self._new_writer()
                with os.fdopen(read_fd, "rb") as rx:
                    while True:
                        batch = pickle.load(rx)
                        if batch is None:
                            break
                        for name, args in batch:
                            getattr(self, name)(*args)
                Recorder._finish_file(self)
                self._fh.flush()
                code = 0
            except BaseException:  # noqa: BLE001 - reported by the exit status
                traceback.print_exc(file=sys.stderr)
            finally:
                os._exit(code)
        os.close(read_fd)
        self._child = pid
        self._tx = os.fdopen(write_fd, "wb")

    def attach_model(self, model: Any, xml: str, assets: dict[str, bytes]) -> None:
        if self._tf_msg is None:  # the child fills its own copy of the /tf template
            self._submit(self._do_tf_template, body_names(model))
        super().attach_model(model, xml, assets)

    def _do_tf_template(self, names: list[str]) -> None:
        self._tf_msg = tf_template(names)
        self._tf_fields = [(t.timestamp, t.translation, t.rotation) for t in self._tf_msg.transforms]

    def _submit(self, fn: Any, *args: Any) -> None:
        if self._done:
            raise RuntimeError("recording already closed")
        self._batch.append((fn.__name__, args))
        if len(self._batch) >= _BATCH:
            self._send(self._batch)
            self._batch = []

    def _send(self, batch: list | None) -> None:
        try:
            pickle.dump(batch, self._tx, protocol=pickle.HIGHEST_PROTOCOL)
            self._tx.flush()
        except (BrokenPipeError, OSError) as exc:  # the child died: commit() reports it
            self._error = self._error or exc

    def _stop_thread(self) -> None:
        if self._batch:
            self._send(self._batch)
            self._batch = []
        self._send(None)
        try:
            self._tx.close()
        except OSError:
            pass
        _, status = os.waitpid(self._child, 0)
        if status != 0 and self._error is None:
            self._error = RuntimeError(f"recording writer process exited with status {status}")

    def _finish_file(self) -> None:
        pass  # the child wrote the summary and footer before exiting


class _SdkWriter:
    """The subset of ``mcap.writer.Writer`` the Recorder uses, on ``foxglove-sdk``'s writer."""

    def __init__(self, fh: Any) -> None:
        import foxglove
        from foxglove.mcap import MCAPWriteOptions

        self._fx = foxglove
        self._ctx = foxglove.Context()
        # one compression thread: the output must not depend on thread timing
        opts = MCAPWriteOptions(compression_threads=0, calculate_data_section_crc=True)
        self._mcap = foxglove.open_mcap(fh, context=self._ctx, writer_options=opts)
        self._schemas: list[Any] = []
        self._channels: list[Any] = []

    def start(self, profile: str = "", library: str = "") -> None:
        pass  # the SDK writes the header itself

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        self._schemas.append(self._fx.Schema(name=name, encoding=encoding, data=data))
        return len(self._schemas)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int, metadata=None) -> int:
        ch = self._fx.Channel(topic, schema=self._schemas[schema_id - 1], message_encoding=message_encoding,
                              context=self._ctx)
        self._channels.append(ch)
        return len(self._channels)

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        self._channels[channel_id - 1].log(data, log_time=log_time)

    def add_attachment(self, create_time: int, log_time: int, name: str, media_type: str, data: bytes) -> None:
        self._mcap.attach(log_time=log_time, create_time=create_time, name=name, media_type=media_type, data=data)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._mcap.write_metadata(name, data)

    def finish(self) -> None:
        self._mcap.close()


class SdkRecorder(Recorder):
    """A :class:`Recorder` writing through ``foxglove-sdk``'s MCAP writer (on today's thread)."""

    def _new_writer(self) -> Any:
        return _SdkWriter(self._fh)
