"""The other recording-cost candidates measured by ``benchmarks/bench_runner.py``, against the
default :class:`~feedsim.recording.writer.Recorder` (buffer in NumPy, encode vectorised and
write NumPy-built records through the ``mcap`` package's writer at commit, no thread).  All
write the same channels and payloads.

* :class:`ThreadRecorder` - the recorder's design before issue 8: per-record encoding (protobuf
  runtime, :func:`~feedsim.recording.writer.metrics_json`) and the ``mcap`` package's writer
  (``add_message`` per message, the default's zstd level) on a background thread fed batches of
  records.
* :class:`ProcessRecorder` - the thread's encoding code in a forked writer process fed batches
  of records (NumPy pose arrays, metric dicts) through a pipe: no GIL shared with the
  simulation.  The child runs the very ``_do_*`` methods the thread runs, in the same order, so
  the file is byte-identical to the thread's.  POSIX only (``os.fork``).
* :class:`SdkRecorder` - the thread, writing through ``foxglove-sdk``'s MCAP writer (Rust)
  instead of the ``mcap`` package's.  Its header names the SDK, so its bytes differ from the
  thread's.
* :class:`BulkSdkRecorder` - the default Recorder's buffering and bulk encoding, writing through
  ``foxglove-sdk``'s MCAP writer one message per call (the default before the batch writer,
  :mod:`feedsim.recording.mcap_bulk`); its bytes equal the SDK thread's.
"""

from __future__ import annotations

import os
import pickle
import queue
import signal
import sys
import threading
import traceback
from typing import Any

from mcap.writer import CompressionType, Writer

from feedsim.recording.foxglove import sim_time_ns
from feedsim.recording.geometry import body_names
from feedsim.recording.mcap_bulk import BulkWriter
from feedsim.recording.mcap_sdk import SdkMcapWriter
from feedsim.recording.writer import _BATCH, ZSTD_LEVEL, Recorder


class _LibraryWriter(BulkWriter):
    """The ``mcap`` package's writer, message by message (``Writer.add_message``), with the
    default Recorder's chunk compression (zstd level :data:`~feedsim.recording.writer.ZSTD_LEVEL`)."""

    add_message = Writer.add_message


class ThreadRecorder(Recorder):
    """Per-record encoding and the ``mcap`` package's writer on a background thread (the
    recorder before issue 8)."""

    def _new_writer(self) -> Any:
        writer = _LibraryWriter(
            self._fh, compression=CompressionType.ZSTD, enable_data_crcs=True, zstd_level=ZSTD_LEVEL
        )
        writer.start(profile="", library="feedsim")
        return writer

    def _start_worker(self) -> None:
        self._writer = self._new_writer()
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._drain, name="feedsim-recorder", daemon=True)
        self._thread.start()

    def _drain(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            for fn, args in item:
                if self._error is not None:
                    break
                try:
                    fn(*args)
                except BaseException as exc:  # noqa: BLE001 - re-raised on the caller's thread
                    self._error = exc

    def _submit(self, fn: Any, *args: Any) -> None:
        if self._done:
            raise RuntimeError("recording already closed")
        if self._error is not None:
            raise RuntimeError(f"recording {self.path}: writing failed") from self._error
        self._batch.append((fn, args))
        if len(self._batch) >= _BATCH:
            self._queue.put(self._batch)
            self._batch = []

    def _stop_thread(self) -> None:
        if self._batch:
            self._queue.put(self._batch)
            self._batch = []
        self._queue.put(None)
        self._thread.join()

    def write_tf(self, t_s: float, data: Any) -> None:
        if self._tf_names is None:
            raise RuntimeError("attach_model() must be called before write_tf()")
        self._submit(self._do_tf, sim_time_ns(t_s), data.xpos[1:].copy(), data.xquat[1:].copy())

    def write_metrics(self, t_s: float, values: dict[str, float]) -> None:
        self._submit(self._do_metrics, sim_time_ns(t_s), float(t_s), dict(values))


class SdkRecorder(ThreadRecorder):
    """The writer thread, writing through ``foxglove-sdk``'s MCAP writer."""

    def _new_writer(self) -> Any:
        return SdkMcapWriter(self._fh)


class BulkSdkRecorder(Recorder):
    """The default Recorder writing through ``foxglove-sdk``'s MCAP writer."""

    def _new_writer(self) -> Any:
        return SdkMcapWriter(self._fh)


class ProcessRecorder(ThreadRecorder):
    """The writer thread's encoding and writing in a forked child process."""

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
                Recorder._finish_file(self)  # the child's writer: summary and footer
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
        if self._tf_names is None:  # the child fills its own copy of the /tf template
            self._submit(self._do_tf_template, body_names(model))
        super().attach_model(model, xml, assets)

    def _do_tf_template(self, names: list[str]) -> None:
        self._tf_names = names  # the child's: forked before attach_model (made at its first frame)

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
