"""Output files: checked before any work, written atomically, never left half-written.

Every file a feedsim command writes (recordings, ``.rrd`` files, plots, sweep tables,
caches) goes through this module:

- :func:`check_writable` is called when the command starts, before any simulation: a
  target that is a directory, a parent folder that does not exist (or is not a folder),
  a place where no file can be created (``/proc``, a read-only or foreign folder) is an
  :class:`~feedsim.errors.InputError` (one line, exit status 2) naming the path.
- :func:`atomic_write` (a file object) and :func:`atomic_path` (a temporary path, for
  libraries that want a file name) write to a temporary file ``.<name>.<random>.tmp``
  in the target's own folder, give it the mode a plain ``open()`` would (``0o666`` less
  the umask, so ``0644`` by default - not ``mkstemp``'s ``0600``), and rename it onto the
  target only when the block completes.  On any error, on Ctrl-C and on SIGTERM (the CLI
  turns SIGTERM into :class:`~feedsim.errors.Terminated`) the temporary file is removed and
  an existing target is left unchanged.

Folders: feedsim creates its own default output folder (``recordings/``) and cache folders
(``create_parent=True``); it never creates a folder the user named, so a mistyped path is
reported instead of silently growing a tree.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from feedsim.errors import InputError

_PENDING: set[Path] = set()  # temporary files not yet renamed or removed (see cleanup_pending)
_LOCK = threading.Lock()


def _default_dirs() -> tuple[Path, ...]:
    from feedsim.paths import CACHE_DIR, RECORDINGS_DIR

    return (RECORDINGS_DIR.resolve(), CACHE_DIR.resolve())


def _under_default_dir(parent: Path) -> bool:
    p = parent.resolve()
    return any(p == d or d in p.parents for d in _default_dirs())


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def file_mode() -> int:
    """The mode a new file gets from ``open()``: ``0o666`` less the process umask."""
    with _LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return 0o666 & ~mask


def check_writable(
    path: Path | str,
    *,
    what: str = "--out",
    suffixes: Iterable[str] | None = None,
    create_parent: bool | None = None,
    probe: bool = True,
) -> Path:
    """Check that a file can be written at ``path``; return it as a :class:`Path`.

    Call it before any work.  It creates (and removes) an empty temporary file in the
    target's folder, so it catches what permission bits alone do not (``/proc``,
    read-only mounts, running as root).

    Args:
        path: the output file.
        what: how the path is named in messages (``--out``, ``--save``...).
        suffixes: allowed file suffixes (e.g. ``(".mcap",)``), case-insensitive.
        create_parent: create a missing parent folder.  None (default): only inside
            feedsim's own folders (``recordings/``, the cache).
        probe: create the temporary probe file.  False only where the caller creates its
            own temporary file in that folder at once (:func:`begin`): that file is the probe,
            and failing to create it raises the same :class:`InputError`.

    Raises:
        InputError: wrong suffix, the target is a directory or not a regular file, the
            parent folder is missing or not a folder, or no file can be created there.
    """
    path = Path(path)
    where = f"{what} {path}"
    _check_target(path, where, suffixes)
    parent = path.parent
    parent_st = _stat_mode(parent)
    if parent_st is None:
        if parent.is_symlink():
            raise InputError(f"{where}: folder {parent} is a broken link")
        if create_parent is None:
            create_parent = _under_default_dir(parent)
        if not create_parent:
            raise InputError(f"{where}: folder {parent} does not exist")
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{where}: cannot create folder {parent} ({_reason(exc)})") from None
    elif not stat.S_ISDIR(parent_st):
        raise InputError(f"{where}: {parent} is not a folder")
    if not probe:
        return path
    try:
        fd, probe_path = tempfile.mkstemp(dir=parent, prefix=f".{path.name}.", suffix=".probe")
    except OSError as exc:
        raise InputError(f"{where}: cannot write in {parent} ({_reason(exc)})") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe_path)
    return path


def _check_target(path: Path, where: str, suffixes: Iterable[str] | None = None) -> None:
    """:func:`check_writable`'s checks of ``path`` itself (its name, its suffix, what is there now);
    ``where`` names it in the :class:`InputError`."""
    if str(path) == "" or path.name in ("", ".", ".."):
        raise InputError(f"{where}: expected a file path")
    if suffixes is not None:
        allowed = tuple(s.lower() for s in suffixes)
        if path.suffix.lower() not in allowed:
            raise InputError(f"{where}: expected a {' or '.join(allowed)} file")
    st = _stat_mode(path)  # one stat, following links (what is_dir, exists and is_file each did)
    if st is not None and stat.S_ISDIR(st):
        raise InputError(f"{where}: is a directory")
    if st is not None and not stat.S_ISREG(st):
        raise InputError(f"{where}: exists and is not a regular file")


_MISSING_ERRNOS = (errno.ENOENT, errno.ENOTDIR, errno.EBADF, errno.ELOOP)  # what pathlib reads as "no such file"


def _stat_mode(path: Path) -> int | None:
    """``st_mode`` of ``path`` (links followed), or None where there is none (pathlib's
    ``exists()`` False: missing, a broken link, a file as a folder); other errors raise."""
    try:
        return os.stat(path).st_mode
    except OSError as exc:
        if exc.errno in _MISSING_ERRNOS:
            return None
        raise
    except ValueError:  # a path that cannot exist (pathlib's exists() says False)
        return None


_TEMP_FLAGS = os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)


def _create_temp(target: Path) -> tuple[int, Path]:
    """Create ``.<name>.<random>.tmp`` beside ``target`` (``mkstemp``'s flags: exclusive, no
    link followed) with mode ``0o666``, which the kernel reduces by the umask as for any
    ``open()`` (so :func:`file_mode`, atomically, with no ``umask`` calls).  Returns (fd, path)."""
    name, text = target.name, os.fspath(target)
    if name and text.endswith(name):  # the folder as the target's own text has it (no Path made for it)
        folder = text[: len(text) - len(name)]
    else:
        folder = os.path.join(os.fspath(target.parent), "")
    for _ in range(100):  # tempfile.TMP_MAX tries, as mkstemp
        tmp = f"{folder}.{name}.{os.urandom(6).hex()}.tmp"
        try:
            return os.open(tmp, _TEMP_FLAGS, 0o666), Path(tmp)
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no unused temporary file name")


BUFFER_BYTES = 65536  # PendingFile's write buffer, bytes: what a recording writes before its first chunk fits


class PendingFile:
    """A temporary file beside ``target``, published by :meth:`commit` or removed by :meth:`discard`.

    Attributes:
        target: the final path.
        tmp_path: the temporary file (``.<name>.<random>.tmp`` in the target's folder).
        file: the open file object (None for :func:`begin` with ``mode=None``), with a
            :data:`BUFFER_BYTES` buffer.
    """

    def __init__(self, target: Path, mode: str | None, what: str, *, _temp: tuple[int, Path] | None = None) -> None:
        self.target = target
        self.what = what
        if _temp is None:  # (begin passes the temporary file it made)
            try:
                _temp = _create_temp(target)
            except OSError as exc:
                raise InputError(f"{what} {target}: cannot write in {target.parent} ({_reason(exc)})") from None
        fd, self.tmp_path = _temp
        with _LOCK:
            _PENDING.add(self.tmp_path)
        self.done = False
        try:
            if mode is None:
                os.close(fd)
                self.file: IO[Any] | None = None
            else:  # a buffer size given: no isatty() asked of a file just made (and a larger buffer)
                self.file = open(fd, mode, buffering=BUFFER_BYTES)  # noqa: SIM115 - closed by commit/discard
        except BaseException:
            self.discard()
            raise

    def commit(self, *, durable: bool = True) -> Path:
        """Close the file and rename it onto the target; returns the target.

        The rename alone makes the target all-or-nothing for any failure of the process (an
        error, Ctrl-C, SIGTERM, a crash): it is the old file or the complete new one.
        ``durable`` also flushes the file to the disk first (``fsync``), so that it survives a
        power cut or an operating-system crash in the seconds after the rename; that costs a
        disk flush (about 0.5 ms of CPU and 1 ms of waiting here) per file.
        """
        if self.done:
            raise RuntimeError(f"{self.target}: already committed or discarded")
        try:
            if self.file is not None and not self.file.closed:
                self.file.flush()
                if durable:
                    os.fsync(self.file.fileno())
                self.file.close()
            os.replace(self.tmp_path, self.target)
        except OSError as exc:
            self.discard()
            if exc.errno in (errno.EISDIR, errno.ENOTDIR, errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC):
                raise InputError(f"{self.what} {self.target}: cannot write ({_reason(exc)})") from None
            raise
        except BaseException:
            self.discard()
            raise
        self.done = True
        with _LOCK:
            _PENDING.discard(self.tmp_path)
        return self.target

    def discard(self) -> None:
        """Close and remove the temporary file; the target is left untouched."""
        self.done = True
        try:
            if self.file is not None and not self.file.closed:
                with contextlib.suppress(OSError):
                    self.file.close()
        finally:
            with contextlib.suppress(OSError):
                self.tmp_path.unlink(missing_ok=True)
            with _LOCK:
                _PENDING.discard(self.tmp_path)


def begin(path: Path | str, mode: str | None = "wb", *, what: str = "--out", check: bool = True) -> PendingFile:
    """Start writing ``path`` atomically (for writers whose lifetime spans several calls).

    ``mode=None`` creates the temporary file closed (for libraries that write to a path).
    With ``check`` the target is first checked as :func:`check_writable` checks it (the same
    :class:`InputError`; feedsim's own default folders are created).
    """
    path = path if isinstance(path, Path) else Path(path)
    if not check:
        return PendingFile(path, mode, what)
    # check_writable(probe=False)'s checks of the target, then the temporary file made at once: made,
    # it shows that the folder is one and can be written (what check_writable's stat of the folder
    # found); not made, check_writable says why (or creates feedsim's folder) and PendingFile tries again.
    _check_target(path, f"{what} {path}")
    try:
        temp = _create_temp(path)
    except (OSError, ValueError):
        check_writable(path, what=what, probe=False)
        return PendingFile(path, mode, what)
    return PendingFile(path, mode, what, _temp=temp)


@contextlib.contextmanager
def atomic_write(path: Path | str, mode: str = "wb", *, what: str = "--out") -> Iterator[IO[Any]]:
    """Context manager: a file object whose content replaces ``path`` when the block completes.

    On any exception (including KeyboardInterrupt and SIGTERM's
    :class:`~feedsim.errors.Terminated`) the temporary file is removed and ``path`` is
    unchanged.  ``mode`` is ``"wb"`` or ``"w"`` (text, UTF-8).
    """
    if "b" in mode:
        pending = begin(path, mode, what=what)
    else:
        pending = begin(path, None, what=what)
        pending.file = open(pending.tmp_path, mode, encoding="utf-8")  # noqa: SIM115 - closed by commit/discard
    try:
        yield pending.file
    except BaseException:
        pending.discard()
        raise
    pending.commit()


@contextlib.contextmanager
def atomic_path(path: Path | str, *, what: str = "--out") -> Iterator[Path]:
    """Context manager: a temporary path to write (by name) that replaces ``path`` when the block completes.

    For libraries that want a file name (Rerun's ``save``, matplotlib's ``savefig``: pass
    ``format=`` since the temporary name ends in ``.tmp``).  Removed on any error.
    """
    pending = begin(path, None, what=what)
    try:
        yield pending.tmp_path
    except BaseException:
        pending.discard()
        raise
    pending.commit()


def save_figure(fig: Any, path: Path | str, *, what: str = "--out", **savefig_kwargs: Any) -> Path:
    """``fig.savefig`` atomically (matplotlib figure); the format comes from ``path``'s suffix.

    Call :func:`check_writable` on ``path`` before computing the figure; this writes it.
    """
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or None
    with atomic_path(path, what=what) as tmp:
        fig.savefig(tmp, format=fmt, **savefig_kwargs)
    return path


def pending_files() -> list[Path]:
    """Temporary files currently being written by this process."""
    with _LOCK:
        return sorted(_PENDING)


def cleanup_pending() -> None:
    """Remove every temporary file still pending (the CLI's last resort on SIGTERM)."""
    with _LOCK:
        paths = list(_PENDING)
        _PENDING.clear()
    for p in paths:
        with contextlib.suppress(OSError):
            p.unlink(missing_ok=True)


def _raise_terminated(signum: int, frame: Any) -> None:
    import signal

    from feedsim.errors import Terminated

    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one orderly exit; a second SIGTERM must not cut the cleanups
    raise Terminated()


@contextlib.contextmanager
def _handlers(handlers: dict[int, Any]) -> Iterator[dict[int, Any] | None]:
    """Install the signal ``handlers`` ({signum: handler}) for the block and restore the previous
    ones after it; yields the previous handlers, or None outside the main thread (where Python
    cannot install handlers: nothing is installed)."""
    import signal

    try:
        previous = {signum: signal.signal(signum, h) for signum, h in handlers.items()}
    except ValueError:  # not the main thread
        yield None
        return
    try:
        yield previous
    finally:
        for signum, h in previous.items():
            signal.signal(signum, h)


@contextlib.contextmanager
def sigterm_unwinds() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`~feedsim.errors.Terminated` in the main thread.

    So ``with``-blocks and ``except BaseException`` cleanups run (temporary files are removed)
    instead of the process dying where it stands.  The previous handler is restored on exit;
    outside the main thread (where Python cannot install handlers) this does nothing.
    """
    import signal

    with _handlers({signal.SIGTERM: _raise_terminated}):
        yield


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM for the block; deliver them as it ends, to their own handlers.

    The CLI turns both signals into exceptions raised in the main thread (KeyboardInterrupt,
    :class:`~feedsim.errors.Terminated`).  Raised inside ``concurrent.futures``' ``wait()`` or
    ``Future.result()``, such an exception can land between a future's lock being taken and the
    ``with`` block that releases it; the pool's manager thread then blocks on that lock for ever and
    the interpreter hangs at exit (seen in CI: a SIGTERM'd sweep that printed its error and never
    exited).  Inside this block the handlers only note the signal; once the previous handlers are
    back, the first signal noted goes to its handler here, where no such lock is held.  Outside the
    main thread it does nothing.
    """
    import signal

    caught: list[int] = []

    def note(signum: int, frame: Any) -> None:
        caught.append(signum)

    previous = None
    try:
        with _handlers({signal.SIGINT: note, signal.SIGTERM: note}) as previous:
            yield
    finally:
        if previous is not None and caught:
            handler = previous[caught[0]]
            if callable(handler):
                handler(caught[0], None)  # raises KeyboardInterrupt / Terminated here
            else:
                signal.raise_signal(caught[0])  # SIG_DFL: the default action (SIG_IGN: nothing)
