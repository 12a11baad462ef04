"""The results file of a sweep: Parquet, written as runs finish, resumable after a kill.

Each finished row is appended at once to a journal beside the table
(``RESULTS.parquet.journal``, one JSON object a line), and the Parquet file is rewritten
atomically (temporary file, then rename) from all rows at most every
``flush_interval_s`` (or ten times the last rewrite's duration, for big tables) and when the
sweep ends, so the Parquet file is always a complete,
readable table and a killed sweep loses only the runs that were in flight.  Opening the
store again reads the table and the journal (a torn last line is ignored) and knows which
runs are done; the journal is removed once its rows are in the table.  The journal is
locked (``flock``) while a sweep writes, so a second sweep on the same file is refused.
"""

from __future__ import annotations

import fcntl
import json
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from feedsim import outputs
from feedsim.errors import InputError
from feedsim.validation import rows as R
from feedsim.validation.plan import run_key

_PARAM_TYPES = {bool: pa.bool_(), int: pa.int64(), float: pa.float64(), str: pa.string()}


def journal_path(out: Path) -> Path:
    """The journal beside ``out``: ``<out>.journal``."""
    return out.with_name(out.name + ".journal")


def _column_type(values: Sequence[Any]) -> pa.DataType:
    kinds = {type(v) for v in values if v is not None}
    if not kinds:
        return pa.string()
    if kinds == {bool}:
        return pa.bool_()
    if kinds == {int}:
        return pa.int64()
    if kinds <= {int, float}:
        return pa.float64()
    return pa.string()


def _as_column(values: list[Any], typ: pa.DataType) -> pa.Array:
    if typ == pa.string():
        values = [v if (v is None or isinstance(v, str)) else R.json_text(v) for v in values]
    elif typ == pa.float64():
        values = [None if v is None else float(v) for v in values]
    return pa.array(values, type=typ)


def to_table(rows: Sequence[Mapping[str, Any]], param_types: Mapping[str, type]) -> pa.Table:
    """Rows as an Arrow table (column types inferred per column; parameters by their declared type)."""
    names = R.column_order(rows, list(param_types))
    arrays = []
    for name in names:
        values = [r.get(name) for r in rows]
        if name == "seed":
            typ = pa.int64()
        elif name.startswith(R.PARAM):
            typ = _PARAM_TYPES.get(param_types[name[len(R.PARAM) :]], pa.string())
        elif name in ("scenario", "error", "recording", "notes"):
            typ = pa.string()
        elif name in ("passed",) or (name.startswith(R.CHECK) and name.endswith(".passed")):
            typ = pa.bool_()
        else:
            typ = _column_type(values)
        arrays.append(_as_column(values, typ))
    return pa.table(arrays, names=names)


def read_table(path: Path | str, *, what: str = "--out") -> pa.Table:
    """Read a results file; InputError (one line) if it is not a feedsim sweep table."""
    path = Path(path)
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{what} {path}: not a readable Parquet file ({first})") from None
    missing = [c for c in ("scenario", "seed", "passed", "error") if c not in table.column_names]
    if missing:
        raise InputError(f"{what} {path}: not a feedsim sweep table (no {', '.join(missing)} column)")
    return table


def _write_table(table: pa.Table, path: Path) -> None:
    """The one place the table is written (atomically, via feedsim.outputs)."""
    with outputs.atomic_write(path, "wb") as f:
        pq.write_table(table, f)


class ResultsStore:
    """The rows of one scenario's sweep file.

    Args:
        out: the ``.parquet`` file (created if missing).
        scenario: the scenario every row must belong to.
        param_types: parameter name -> declared type, in declaration order.
        flush_interval_s: rewrite the Parquet file at most this often while running.

    Raises:
        InputError: ``out`` is not writable, not a readable sweep table, holds another
            scenario's rows, or rows with other parameters.
    """

    def __init__(
        self, out: Path | str, scenario: str, param_types: Mapping[str, type], *, flush_interval_s: float = 2.0
    ) -> None:
        self.out = Path(out)
        self.scenario = scenario
        self.param_types = dict(param_types)
        self.flush_interval_s = float(flush_interval_s)
        outputs.check_writable(self.out, suffixes=(".parquet",))
        self.journal = journal_path(self.out)
        outputs.check_writable(self.journal, what="journal")
        self.rows: list[dict[str, Any]] = []
        self._by_key: dict[tuple, int] = {}
        self._fh = self._lock()
        try:
            if self.out.exists() and self.out.stat().st_size > 0:
                for row in read_table(self.out).to_pylist():
                    self._check_row(row, str(self.out))
                    self._put(row)
            elif self.out.exists():
                raise InputError(f"--out {self.out}: not a readable Parquet file (empty file)")
            self._journal_rows = 0
            for row in self._read_journal():
                self._check_row(row, str(self.journal))
                if self._put(row):
                    self._journal_rows += 1
        except BaseException:
            self._release(remove=not self._journal_existed)
            raise
        self._dirty = self._journal_rows > 0
        self._written = 0
        self._last_flush = time.monotonic()
        self._last_write_s = 0.0

    def _lock(self):
        """Open the journal for appending and lock it: one sweep at a time writes ``out``."""
        self._journal_existed = self.journal.exists()
        fh = open(self.journal, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()/abandon()
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise InputError(
                f"--out {self.out}: another sweep is writing it (its journal {self.journal} is locked)"
            ) from None
        return fh

    def _release(self, *, remove: bool) -> None:
        if self._fh is None:
            return
        if remove:
            self.journal.unlink(missing_ok=True)  # still holding the lock: no other sweep sees it half-gone
        self._fh.close()
        self._fh = None

    # -- reading ------------------------------------------------------------------
    def _read_journal(self) -> Iterable[dict[str, Any]]:
        if not self.journal.exists():
            return
        lines = self.journal.read_text(encoding="utf-8", errors="replace").splitlines()
        for i, line in enumerate(lines):
            try:
                row = json.loads(line)
            except ValueError:
                if i == len(lines) - 1:  # torn by a kill while it was being written
                    return
                raise InputError(
                    f"journal {self.journal}: line {i + 1} is not JSON (remove the file to start over)"
                ) from None
            if not isinstance(row, dict):
                raise InputError(f"journal {self.journal}: line {i + 1} is not a row")
            yield row

    def _check_row(self, row: Mapping[str, Any], where: str) -> None:
        if row.get("scenario") != self.scenario:
            raise InputError(
                f"--out {self.out}: holds a sweep of scenario {row.get('scenario')!r}, not {self.scenario!r} "
                f"(found in {where}; choose another --out)"
            )
        have = set(R.row_params(row))
        if have != set(self.param_types):
            extra = sorted(have - set(self.param_types))
            lack = sorted(set(self.param_types) - have)
            raise InputError(
                f"--out {self.out}: its rows have other parameters than {self.scenario} has now "
                f"(extra: {', '.join(extra) or 'none'}; missing: {', '.join(lack) or 'none'}); choose another --out"
            )

    def _put(self, row: dict[str, Any]) -> bool:
        key = run_key(row["seed"], R.row_params(row))
        if key in self._by_key:
            return False
        self._by_key[key] = len(self.rows)
        self.rows.append(row)
        return True

    def has(self, key: tuple) -> bool:
        """Whether the run with this :func:`~feedsim.validation.plan.run_key` is done."""
        return key in self._by_key

    def get(self, key: tuple) -> dict[str, Any] | None:
        i = self._by_key.get(key)
        return None if i is None else self.rows[i]

    # -- writing ------------------------------------------------------------------
    def add(self, row: dict[str, Any]) -> None:
        """Record a finished run: journal line now, Parquet file at the next flush."""
        if not self._put(row):
            return
        if self._fh is None:
            raise RuntimeError("the results store is closed")
        self._fh.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._fh.flush()
        self._written += 1
        self._dirty = True
        # Rewriting grows with the table: never spend more than ~10 % of the time on it.
        if time.monotonic() - self._last_flush >= max(self.flush_interval_s, 10 * self._last_write_s):
            self.flush()

    def flush(self) -> None:
        """Rewrite the Parquet file with every row so far (atomic)."""
        if not self._dirty:
            return
        t0 = time.monotonic()
        _write_table(to_table(self.rows, self.param_types), self.out)
        self._dirty = False
        self._last_flush = time.monotonic()
        self._last_write_s = self._last_flush - t0

    def sort(self, order: Sequence[tuple]) -> None:
        """Put the rows whose keys are in ``order`` into that order, after the others."""
        rank = {k: i for i, k in enumerate(order)}
        indexed = [(rank.get(run_key(r["seed"], R.row_params(r)), -1), i, r) for i, r in enumerate(self.rows)]
        indexed.sort(key=lambda t: (t[0], t[1]))
        new_rows = [r for _, _, r in indexed]
        if new_rows != self.rows:
            self.rows = new_rows
            self._by_key = {run_key(r["seed"], R.row_params(r)): i for i, r in enumerate(self.rows)}
            self._dirty = True

    def close(self) -> None:
        """Final flush; the journal is removed once the table holds its rows."""
        self.flush()
        self._release(remove=self.out.exists())

    def abandon(self) -> None:
        """Stop after an interruption: flush what is done, keep the journal (it is merged next time)."""
        try:
            self.flush()
        finally:
            # A journal this sweep created and never wrote to goes; any other is merged next time.
            self._release(remove=not self._journal_existed and self._written == 0)
