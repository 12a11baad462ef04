"""Resuming: the same command skips finished rows; a killed sweep loses only the runs in flight."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import pyarrow.parquet as pq
import pytest

from feedsim.validation import run_sweep
from feedsim.validation.store import journal_path


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_rerun_skips_rows_and_extends_the_seed_range(tmp_path):
    out = tmp_path / "r.parquet"
    first = run_sweep("drop-test", range(0, 3), out=out, workers=1)
    assert (first.summary["runs"], first.summary["skipped"]) == (3, 0)
    again = run_sweep("drop-test", range(0, 3), out=out, workers=1)
    assert (again.summary["runs"], again.summary["skipped"]) == (3, 3)
    assert again.rows == first.rows  # not re-run: the stored rows, wall times included
    more = run_sweep("drop-test", range(0, 5), out=out, workers=1)
    assert (more.summary["runs"], more.summary["skipped"]) == (5, 3)
    assert [r["seed"] for r in pq.read_table(out).to_pylist()] == [0, 1, 2, 3, 4]
    assert not journal_path(out).exists()  # folded into the table once the sweep completed


def test_killed_sweep_loses_only_runs_in_flight(tmp_path, feedsim_cmd):
    out = tmp_path / "k.parquet"
    # 1 s of settling window per run (~1000 more steps) so the sweep is still running when killed.
    sets = ["--set", "settle_window_s=1.0"]
    cmd = [*feedsim_cmd, "sweep", "drop-test", "--seeds", "0:12", *sets, "--workers", "1", "--out", str(out), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    journal = journal_path(out)
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline:  # wait until a few runs have finished
            if journal.exists() and journal.read_text().count("\n") >= 3:
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        else:
            raise AssertionError("no rows after 240 s")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its workers, no chance to clean up
        proc.wait(timeout=30)
    done_at_kill = journal.read_text().count("\n")
    assert 3 <= done_at_kill < 12
    resumed = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    s = json.loads(resumed.stdout)
    # Every run that finished before the kill is kept (at least the journal's lines; one more may
    # have landed between the read and the kill); nothing is run twice.
    assert s["runs"] == 12 and s["skipped"] >= done_at_kill
    rows = pq.read_table(out).to_pylist()
    assert sorted(r["seed"] for r in rows) == list(range(12))
    assert not journal.exists()
    # The resumed table equals an uninterrupted sweep of the same seeds (a sample, to keep it short).
    ref = run_sweep("drop-test", range(0, 5), out=tmp_path / "ref.parquet", sets={"settle_window_s": "1.0"}, workers=1)
    assert _strip([r for r in rows if r["seed"] < 5]) == _strip(ref.rows)


def test_sigterm_stops_cleanly_and_keeps_finished_rows(tmp_path, feedsim_cmd):
    out = tmp_path / "t.parquet"
    cmd = [
        *feedsim_cmd,
        "sweep",
        "drop-test",
        "--seeds",
        "0:12",
        "--set",
        "settle_window_s=1.0",
        "--workers",
        "1",
        "--out",
        str(out),
        "--json",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    journal = journal_path(out)
    deadline = time.monotonic() + 240
    try:
        while not (journal.exists() and journal.read_text().count("\n") >= 2):
            assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)  # the sweep process only, as `kill PID` does
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    assert proc.returncode == 143, stderr
    assert stdout == "" and stderr.strip().splitlines() == ["error: terminated (SIGTERM)"]
    done = pq.read_table(out).to_pylist()  # flushed on the way out: a complete table
    assert len(done) >= 2
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]  # no temporary files left
    resumed = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads(resumed.stdout)["skipped"] >= len(done)


def test_signals_arriving_while_the_pool_is_waited_on_are_raised_after_the_wait():
    """A SIGTERM or Ctrl-C inside ``signals_held`` is only noted, then raised as it leaves the block.

    Raised inside ``concurrent.futures.wait`` it could leave a future's lock taken and hang the
    interpreter at exit (a CI failure of the test above); the block must therefore finish first.
    """
    from feedsim.errors import Terminated
    from feedsim.outputs import signals_held, sigterm_unwinds

    for signum, raised in ((signal.SIGTERM, Terminated), (signal.SIGINT, KeyboardInterrupt)):
        finished = False
        with sigterm_unwinds(), pytest.raises(raised):
            with signals_held():
                os.kill(os.getpid(), signum)
                time.sleep(0.05)  # Python runs signal handlers between bytecodes: it has run by now
                finished = True
        assert finished, f"signal {signum} was raised inside the held block"
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handlers restored
