"""Bad input to ``feedsim sweep``: one line on stderr, exit 2, no traceback, nothing written or lost."""

from __future__ import annotations

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from feedsim.cli import main

# (id, arguments after "sweep", a fragment the one-line message must contain)
CASES = [
    ("unknown-scenario", ["nope", "--seeds", "0:2"], "unknown scenario 'nope'"),
    ("seeds-reversed", ["drop-test", "--seeds", "5:2"], "B must be greater than A"),
    ("seeds-empty", ["drop-test", "--seeds", "3:3"], "B must be greater than A"),
    ("seeds-letters", ["drop-test", "--seeds", "a:b"], "expected A:B"),
    ("seeds-negative", ["drop-test", "--seeds=-1:3"], "expected A:B"),
    # Without "=", argparse takes -1:3 for an option; still one line, exit 2.
    ("seeds-negative-spaced", ["drop-test", "--seeds", "-1:3"], "argument --seeds"),
    ("seeds-one-number", ["drop-test", "--seeds", "7"], "expected A:B"),
    ("seeds-missing", ["drop-test"], "--seeds A:B is required"),
    ("grid-unknown-key", ["drop-test", "--seeds", "0:2", "--grid", "nope=1,2"], "unknown parameter 'nope'"),
    ("set-unknown-key", ["drop-test", "--seeds", "0:2", "--set", "nope=1"], "unknown parameter 'nope'"),
    ("set-no-equals", ["drop-test", "--seeds", "0:2", "--set", "friction"], "expected KEY=VALUE"),
    ("set-negative", ["drop-test", "--seeds", "0:2", "--set", "friction=-1"], "must be >= 0"),
    ("set-nan", ["drop-test", "--seeds", "0:2", "--set", "friction=nan"], "must be finite"),
    ("grid-not-a-number", ["drop-test", "--seeds", "0:2", "--grid", "friction=0.5,abc"], "expected float"),
    ("grid-empty-value", ["drop-test", "--seeds", "0:2", "--grid", "friction=0.5,"], "empty value"),
    ("grid-duplicate-value", ["drop-test", "--seeds", "0:2", "--grid", "part=box,box"], "listed twice"),
    ("grid-unknown-part", ["drop-test", "--seeds", "0:2", "--grid", "part=box,nopart"], "--grid part=nopart"),
    (
        "set-and-grid",
        ["drop-test", "--seeds", "0:2", "--set", "part=box", "--grid", "part=box,l-block"],
        "--set and --grid both give part",
    ),
    ("workers-zero", ["drop-test", "--seeds", "0:2", "--workers", "0"], "--workers must be >= 1"),
    ("address-without-ray", ["drop-test", "--seeds", "0:2", "--address", "x:1"], "only used with --executor ray"),
    ("bad-executor", ["drop-test", "--seeds", "0:2", "--executor", "dask"], "invalid choice"),
]


@pytest.mark.parametrize(("args", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_arguments(tmp_path, capsys, args, fragment):
    out = tmp_path / "r.parquet"
    assert main(["sweep", *args, "--out", str(out)]) == 2
    err = capsys.readouterr()
    assert err.out == ""
    lines = err.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], err.err
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("missing-folder/r.parquet", "does not exist"),
        ("r.csv", "expected a .parquet file"),
        ("adir.parquet", "is a directory"),
    ],
)
def test_unwritable_out(tmp_path, capsys, name, fragment):
    (tmp_path / "adir.parquet").mkdir()
    assert main(["sweep", "drop-test", "--seeds", "0:2", "--out", str(tmp_path / name)]) == 2
    line = capsys.readouterr().err.strip()
    assert "\n" not in line and fragment in line, line


def test_out_in_proc_is_refused(capsys):
    assert main(["sweep", "drop-test", "--seeds", "0:2", "--out", "/proc/r.parquet"]) == 2
    assert "/proc/r.parquet" in capsys.readouterr().err


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def test_corrupt_existing_table_is_refused_and_kept(tmp_path, capsys):
    out = tmp_path / "r.parquet"
    out.write_bytes(b"PAR1 this is not a parquet file")
    before = _snapshot(tmp_path)
    assert main(["sweep", "drop-test", "--seeds", "0:2", "--out", str(out)]) == 2
    line = capsys.readouterr().err.strip()
    assert "\n" not in line and "not a readable Parquet file" in line, line
    assert _snapshot(tmp_path) == before  # nothing lost, nothing added


def test_table_of_another_scenario_is_refused_and_kept(tmp_path, capsys):
    out = tmp_path / "r.parquet"
    pq.write_table(pa.table({"scenario": ["other"], "seed": [0], "passed": [True], "error": [None]}), out)
    before = _snapshot(tmp_path)
    assert main(["sweep", "drop-test", "--seeds", "0:2", "--out", str(out)]) == 2
    line = capsys.readouterr().err.strip()
    assert "holds a sweep of scenario 'other'" in line, line
    assert _snapshot(tmp_path) == before


def test_table_without_sweep_columns_is_refused(tmp_path, capsys):
    out = tmp_path / "r.parquet"
    pq.write_table(pa.table({"x": [1.0]}), out)
    assert main(["sweep", "drop-test", "--seeds", "0:2", "--out", str(out)]) == 2
    assert "not a feedsim sweep table" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["missing.parquet", "--out", "x.png"], "no such file"),
        (["bad.parquet", "--out", "x.png"], "not a readable Parquet file"),
        (["bad.parquet", "--out", "x.txt"], "expected a .png or .svg or .pdf file"),
        (["bad.parquet"], "--out REPORT.png is required"),
        ([], "expected RESULTS.parquet"),
    ],
)
def test_report_bad_inputs(tmp_path, capsys, monkeypatch, args, fragment):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.parquet").write_bytes(b"garbage")
    assert main(["sweep", "report", *args]) == 2
    line = capsys.readouterr().err.strip()
    assert "\n" not in line and fragment in line, line
    assert not (tmp_path / "x.png").exists()
