"""A sweep row holds exactly what ``feedsim run SCENARIO --seed S --set ... --json`` prints."""

from __future__ import annotations

import json
import math
import subprocess

import pyarrow.parquet as pq

from feedsim.validation import rows as R

SWEEP_SET = "drop_height_m=0.01"


def _assert_row_equals_summary(row: dict, summary: dict) -> None:
    assert row["scenario"] == summary["scenario"] and row["seed"] == summary["seed"]
    assert R.row_params(row) == summary["parameters"]
    assert row["passed"] == summary["passed"] and row["error"] is None
    assert row["sim_time_s"] == summary["sim_time_s"]
    for k, v in summary["metrics"].items():
        assert R.same_number(row[R.METRIC + k], v), (k, row[R.METRIC + k], v)
    assert R.check_names(row) == [c["name"] for c in summary["checks"]]
    for c in summary["checks"]:
        assert row[f"check.{c['name']}.passed"] == c["passed"]
        for f in ("predicted", "simulated", "tolerance"):
            assert R.same_number(R.decode(row[f"check.{c['name']}.{f}"]), c[f]), (c["name"], f)
    assert json.loads(row["notes"]) == summary["notes"]


def test_sweep_rows_equal_feedsim_run_json(tmp_path, feedsim_cmd):
    out = tmp_path / "rows.parquet"
    proc = subprocess.run(
        [
            *feedsim_cmd,
            "sweep",
            "drop-test",
            "--seeds",
            "3:5",
            "--set",
            SWEEP_SET,
            "--grid",
            "part=box,l-block",
            "--workers",
            "2",
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no progress bar when stderr is not a terminal
    summary = json.loads(proc.stdout)  # exactly one JSON object on stdout
    assert set(summary) == {
        "scenario",
        "out",
        "runs",
        "passed",
        "failed",
        "errors",
        "skipped",
        "pass_rate",
        "pass_rate_ci95",
        "checks",
        "executor",
        "workers",
        "wall_time_s",
    }
    assert (summary["runs"], summary["skipped"], summary["executor"], summary["workers"]) == (4, 0, "local", 2)
    rows = pq.read_table(out).to_pylist()
    # Plan order: grid point by grid point, seeds ascending.
    assert [(r["param.part"], r["seed"]) for r in rows] == [("box", 3), ("box", 4), ("l-block", 3), ("l-block", 4)]
    assert all(r["param.drop_height_m"] == 0.01 for r in rows)
    for part, seed in (("box", 4), ("l-block", 3)):
        run = subprocess.run(
            [
                *feedsim_cmd,
                "run",
                "drop-test",
                "--seed",
                str(seed),
                "--set",
                SWEEP_SET,
                "--set",
                f"part={part}",
                "--no-record",
                "--json",
            ],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert run.returncode == 0, run.stderr
        row = next(r for r in rows if r["param.part"] == part and r["seed"] == seed)
        _assert_row_equals_summary(row, json.loads(run.stdout))
    # The column types the contract names: numbers where the check is numeric, else JSON text.
    table = pq.read_table(out)
    assert str(table.schema.field("check.rest_com_height_m.predicted").type) == "double"
    assert str(table.schema.field("check.settled.simulated").type) == "string"
    assert all(math.isfinite(r["wall_time_s"]) and r["wall_time_s"] > 0 for r in rows)


def test_progress_bar_on_a_terminal(tmp_path, feedsim_cmd):
    import fcntl
    import os
    import pty
    import struct
    import termios

    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal has a size
    try:
        proc = subprocess.run(
            [
                *feedsim_cmd,
                "sweep",
                "drop-test",
                "--seeds",
                "0:3",
                "--workers",
                "1",
                "--out",
                str(tmp_path / "p.parquet"),
                "--json",
            ],
            stdout=subprocess.PIPE,
            stderr=follower,
            timeout=300,
        )
        os.close(follower)
        follower = -1
        shown = b""
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:
                break
            if not chunk:
                break
            shown += chunk
    finally:
        if follower != -1:
            os.close(follower)
        os.close(leader)
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["runs"] == 3  # stdout still exactly one JSON object
    assert b"sweep drop-test" in shown and b"3/3" in shown  # tqdm's bar, on the terminal (stderr)
