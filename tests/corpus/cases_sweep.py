"""Bad-input cases for ``feedsim sweep`` and ``feedsim sweep report`` (rows: see README.md beside this file).

Every case exits with status 2 and one line on stderr naming what is wrong, no traceback; no
results table or journal is created, and the existing tables written by :func:`make_files` (corrupt,
empty, another scenario's, not a sweep table) are left byte-for-byte as they were.
"""

from __future__ import annotations

from pathlib import Path

from corpus_case import Case

OUT = ["--out", "{tmp}/r.parquet"]


def _sweep(*args: str, out: list[str] | None = None) -> list[str]:
    return ["sweep", "drop-test", *args, *(OUT if out is None else out)]


EXISTING = ("corrupt.parquet", "empty.parquet", "other.parquet", "plain.parquet")


def _bad(case_id: str, argv: list[str], fragment: str) -> Case:
    """Exit 2 with ``fragment``; nothing created, the existing tables untouched."""
    return Case(
        id=case_id,
        argv=tuple(argv),
        exit=2,
        stderr=fragment,
        unchanged=EXISTING,
        absent=("r.parquet", "r.parquet.journal", "r.recordings", "x.png") + tuple(f"{t}.journal" for t in EXISTING),
    )


_ROWS: list[tuple[str, list[str], str]] = [
    ("unknown-scenario", ["sweep", "nope", "--seeds", "0:2", *OUT], "unknown scenario 'nope'"),
    ("seeds-reversed", _sweep("--seeds", "5:2"), "B must be greater than A"),
    ("seeds-empty", _sweep("--seeds", "3:3"), "B must be greater than A"),
    ("seeds-letters", _sweep("--seeds", "a:b"), "expected A:B"),
    ("seeds-negative", _sweep("--seeds=-1:3"), "expected A:B"),
    # Without "=", argparse takes -1:3 for an option: still one line, exit 2.
    ("seeds-negative-spaced", _sweep("--seeds", "-1:3"), "argument --seeds"),
    ("seeds-one-number", _sweep("--seeds", "7"), "expected A:B"),
    ("seeds-fraction", _sweep("--seeds", "0:2.5"), "expected A:B"),
    ("seeds-missing", _sweep(), "--seeds A:B is required"),
    ("out-missing", ["sweep", "drop-test", "--seeds", "0:2"], "--out RESULTS.parquet is required"),
    ("grid-unknown-key", _sweep("--seeds", "0:2", "--grid", "nope=1,2"), "unknown parameter 'nope'"),
    ("set-unknown-key", _sweep("--seeds", "0:2", "--set", "nope=1"), "unknown parameter 'nope'"),
    ("set-no-equals", _sweep("--seeds", "0:2", "--set", "friction"), "expected KEY=VALUE"),
    ("set-negative", _sweep("--seeds", "0:2", "--set", "friction=-1"), "must be >= 0"),
    ("set-nan", _sweep("--seeds", "0:2", "--set", "friction=nan"), "must be finite"),
    ("set-too-large", _sweep("--seeds", "0:2", "--set", "drop_height_m=5"), "must be <= 1"),
    ("grid-not-a-number", _sweep("--seeds", "0:2", "--grid", "friction=0.5,abc"), "expected float"),
    ("grid-empty-value", _sweep("--seeds", "0:2", "--grid", "friction=0.5,"), "empty value"),
    ("grid-no-equals", _sweep("--seeds", "0:2", "--grid", "friction"), "expected KEY=V1,V2"),
    ("grid-duplicate-value", _sweep("--seeds", "0:2", "--grid", "part=box,box"), "listed twice"),
    ("grid-key-twice", _sweep("--seeds", "0:2", "--grid", "friction=0.1", "--grid", "friction=0.2"), "given twice"),
    ("grid-unknown-part", _sweep("--seeds", "0:2", "--grid", "part=box,nopart"), "--grid part=nopart"),
    (
        "set-and-grid",
        _sweep("--seeds", "0:2", "--set", "part=box", "--grid", "part=box,l-block"),
        "--set and --grid both give part",
    ),
    ("workers-zero", _sweep("--seeds", "0:2", "--workers", "0"), "--workers: must be >= 1, got 0"),
    ("workers-text", _sweep("--seeds", "0:2", "--workers", "two"), "--workers: expected an integer, got 'two'"),
    ("address-without-ray", _sweep("--seeds", "0:2", "--address", "x:1"), "only used with --executor ray"),
    ("bad-executor", _sweep("--seeds", "0:2", "--executor", "dask"), "invalid choice"),
    ("bad-record", _sweep("--seeds", "0:2", "--record", "some"), "invalid choice"),
    ("out-wrong-suffix", _sweep("--seeds", "0:2", out=["--out", "{tmp}/r.csv"]), "expected a .parquet file"),
    ("out-missing-folder", _sweep("--seeds", "0:2", out=["--out", "{tmp}/no/r.parquet"]), "does not exist"),
    ("out-is-a-folder", _sweep("--seeds", "0:2", out=["--out", "{tmp}/folder.parquet"]), "is a directory"),
    ("out-in-proc", _sweep("--seeds", "0:2", out=["--out", "/proc/r.parquet"]), "/proc/r.parquet"),
    (
        "out-corrupt-table",
        _sweep("--seeds", "0:2", out=["--out", "{tmp}/corrupt.parquet"]),
        "not a readable Parquet file",
    ),
    ("out-empty-file", _sweep("--seeds", "0:2", out=["--out", "{tmp}/empty.parquet"]), "not a readable Parquet file"),
    (
        "out-other-scenario",
        _sweep("--seeds", "0:2", out=["--out", "{tmp}/other.parquet"]),
        "holds a sweep of scenario 'other'",
    ),
    (
        "out-not-a-sweep-table",
        _sweep("--seeds", "0:2", out=["--out", "{tmp}/plain.parquet"]),
        "not a feedsim sweep table",
    ),
    ("report-missing-file", ["sweep", "report", "{tmp}/missing.parquet", "--out", "{tmp}/x.png"], "no such file"),
    (
        "report-corrupt-file",
        ["sweep", "report", "{tmp}/corrupt.parquet", "--out", "{tmp}/x.png"],
        "not a readable Parquet file",
    ),
    (
        "report-bad-suffix",
        ["sweep", "report", "{tmp}/corrupt.parquet", "--out", "{tmp}/x.txt"],
        "expected a .png or .svg or .pdf file",
    ),
    ("report-no-out", ["sweep", "report", "{tmp}/corrupt.parquet"], "--out REPORT.png is required"),
    ("report-no-results", ["sweep", "report", "--out", "{tmp}/x.png"], "expected RESULTS.parquet"),
    (
        "report-with-seeds",
        ["sweep", "report", "{tmp}/corrupt.parquet", "--out", "{tmp}/x.png", "--seeds", "0:2"],
        "only apply to a sweep",
    ),
]


CASES = [_bad(*row) for row in _ROWS]


def make_files(tmp: Path) -> None:
    """Write the corrupt, empty, foreign and plain tables and the folder the cases refer to."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    (tmp / "corrupt.parquet").write_bytes(b"PAR1 this is not a parquet file")
    (tmp / "empty.parquet").write_bytes(b"")
    pq.write_table(
        pa.table({"scenario": ["other"], "seed": [0], "passed": [True], "error": [None]}), tmp / "other.parquet"
    )
    pq.write_table(pa.table({"x": [1.0]}), tmp / "plain.parquet")
    (tmp / "folder.parquet").mkdir()
