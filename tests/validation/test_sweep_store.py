"""The results file: journal merge after a kill, torn last line, column types, report figure."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest

from feedsim.errors import InputError
from feedsim.validation import run_sweep
from feedsim.validation.report import write_report
from feedsim.validation.store import ResultsStore, journal_path, to_table

TYPES = {"x": float, "name": str}


def _row(seed, **extra):
    return {
        "scenario": "s",
        "seed": seed,
        "passed": True,
        "error": None,
        "wall_time_s": 0.1,
        "param.x": 1.0,
        "param.name": "a",
        **extra,
    }


def test_journal_rows_survive_and_a_torn_line_is_ignored(tmp_path):
    out = tmp_path / "t.parquet"
    store = ResultsStore(out, "s", TYPES, flush_interval_s=3600)
    store.add(_row(0, **{"metric.n": 1}))
    store.add(_row(1, **{"metric.n": 2}))
    # Simulated kill: no flush, no close; the process's journal file (and its lock) just goes away,
    # and a third row was half written.
    store._fh.close()
    with open(journal_path(out), "a") as f:
        f.write(json.dumps(_row(2))[:20])
    again = ResultsStore(out, "s", TYPES)
    assert [r["seed"] for r in again.rows] == [0, 1]
    again.close()
    assert not journal_path(out).exists()
    assert [r["seed"] for r in pq.read_table(out).to_pylist()] == [0, 1]


def test_a_bad_line_inside_the_journal_is_reported(tmp_path):
    out = tmp_path / "t.parquet"
    journal_path(out).write_text("{not json\n" + json.dumps(_row(0)) + "\n")
    with pytest.raises(InputError, match="line 1 is not JSON"):
        ResultsStore(out, "s", TYPES)


def test_rows_of_other_parameters_are_refused(tmp_path):
    out = tmp_path / "t.parquet"
    s = ResultsStore(out, "s", TYPES)
    s.add(_row(0))
    s.close()
    with pytest.raises(InputError, match="other parameters"):
        ResultsStore(out, "s", {"x": float})


def test_column_types():
    t = to_table(
        [
            _row(0, **{"metric.i": 1, "metric.f": 1, "metric.l": "[1,2]", "check.c.predicted": 1.0}),
            _row(1, **{"metric.i": 2, "metric.f": 2.5, "metric.l": "[3]", "check.c.predicted": '"text"'}),
        ],
        TYPES,
    )
    types = {f.name: str(f.type) for f in t.schema}
    assert types["metric.i"] == "int64" and types["metric.f"] == "double" and types["metric.l"] == "string"
    assert types["param.x"] == "double" and types["param.name"] == "string" and types["seed"] == "int64"
    # A check numeric in one run and text in another is text throughout (JSON: 1.0 stays 1.0).
    assert types["check.c.predicted"] == "string" and t.column("check.c.predicted").to_pylist() == ["1.0", '"text"']


def test_report_png(tmp_path):
    out = tmp_path / "r.parquet"
    run_sweep("drop-test", range(0, 3), out=out, workers=1, flush_interval_s=0)
    summary = write_report(out, tmp_path / "report.png")
    png = (tmp_path / "report.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert summary["runs"] == 3 and set(summary["checks"]) >= {"settled", "rest_com_height_m"}


def test_a_second_sweep_on_the_same_file_is_refused(tmp_path):
    out = tmp_path / "t.parquet"
    first = ResultsStore(out, "s", TYPES)
    try:
        with pytest.raises(InputError, match="another sweep is writing it"):
            ResultsStore(out, "s", TYPES)
    finally:
        first.add(_row(0))
        first.close()
    assert not journal_path(out).exists()
    ResultsStore(out, "s", TYPES).close()  # free again once the first one closed
