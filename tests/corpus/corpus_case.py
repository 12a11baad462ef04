"""The row type of the bad-input and fault corpus (see README.md beside this file).

A case file ``cases_<family>.py`` defines ``CASES``: a list whose rows are either

- the short form ``(case_id, argv, fragment)``: exit status 2 and ``fragment`` in the one
  stderr line, run in-process; or
- a :class:`Case`, for everything else (other exit statuses, files to create first, disk
  state after, subprocess runs with a memory cap, signals, slow cases).

and optionally ``make_files(tmp: Path) -> None``, called once per case before it runs, in the
case's own temporary folder (the short-form rows' inputs are written there).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

DIR = object()
"""A ``files`` value: create a directory at that path."""

FileSpec = bytes | str | Callable[[Path], None] | object
"""A ``files`` value: bytes or text to write, :data:`DIR`, or ``fn(path)`` that writes ``path``."""


@dataclass(frozen=True)
class Case:
    """One corpus row.

    Attributes:
        id: unique within its family (the pytest id is ``<family>:<id>``).
        argv: arguments after ``feedsim``; ``{tmp}`` is replaced by the case's temporary folder.
        exit: expected exit status (2 bad input, 0 success, 143 SIGTERM, 130 SIGINT...).
        stderr: a fragment that must appear in stderr (case-sensitive); on a non-zero exit
            stderr must be exactly one line and never a traceback, whatever this is.
        stdout: a fragment that must appear in stdout (None: on failure stdout must be empty).
        files: paths relative to the temporary folder, created before the run (parents too).
        unchanged: paths (relative) whose bytes must be identical after the run.
        absent: paths (relative) that must not exist after the run.
        present: paths (relative) that must exist after the run.
        check: extra ``fn(tmp: Path) -> None`` asserting the disk state after the run.
        subprocess: run ``python -m feedsim`` in a child (needed for memory caps, signals,
            environment variables read at import, C-level stderr).
        memory_mb: address-space cap of the child (``RLIMIT_AS``), so a regression to
            unbounded memory fails the case instead of the machine.
        timeout_s: wall-clock limit of the child.
        env: extra environment (the child's, or set for the in-process call); ``{tmp}`` is replaced.
        signal: ``(signum, glob)``: send ``signum`` to the child once a file matching ``glob``
            (relative to the temporary folder) exists, i.e. while it is writing.
        cache: in-process runs use ``{tmp}/cache`` as feedsim's cache folder.
        slow: marked ``slow`` (excluded from the default test run).
        xfail: reason, when the fix belongs to another helper and has not landed (strict).
    """

    id: str
    argv: tuple[str, ...] | list[str]
    exit: int = 2
    stderr: str | None = None
    stdout: str | None = None
    files: dict[str, FileSpec] = field(default_factory=dict)
    unchanged: tuple[str, ...] = ()
    absent: tuple[str, ...] = ()
    present: tuple[str, ...] = ()
    check: Callable[[Path], None] | None = None
    subprocess: bool = False
    memory_mb: int | None = None
    timeout_s: float = 120.0
    env: dict[str, str] = field(default_factory=dict)
    signal: tuple[int, str] | None = None
    cache: bool = False
    slow: bool = False
    xfail: str | None = None

    def __post_init__(self) -> None:
        if (self.memory_mb is not None or self.signal is not None) and not self.subprocess:
            raise ValueError(f"case {self.id}: memory_mb and signal need subprocess=True")


def as_case(row: Case | tuple) -> Case:
    """A row in either form as a :class:`Case`."""
    if isinstance(row, Case):
        return row
    case_id, argv, fragment = row
    return Case(id=case_id, argv=tuple(argv), exit=2, stderr=fragment)
