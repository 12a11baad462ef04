"""``benchmarks/bench_runner.py`` end to end, in a short run: every recording candidate is measured
and writes the same channels, and the same bytes for the same seed; the forking candidate's
copy-on-write aftermath does not reach the default recorder's runs.  (No timing is asserted:
the cost figures are the benchmark's business, not a unit test's.)"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_runner.py"
CANDIDATES = ("thread", "process", "sdk", "bulk-sdk", "bulk")
# Page faults per default recording: 137 (median) when it followed the process candidate's fork in
# each repeat, 0-2 since; 40 is well clear of both.
MAX_DEFAULT_FAULTS = 40


def test_bench_runner_measures_every_candidate_and_isolates_the_fork():
    cmd = [sys.executable, str(BENCH), "--repeats", "2", "--duration", "0.1", "--no-pin"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    lines = out.stdout.splitlines()
    faults = {}
    for name in CANDIDATES:
        phase = [ln for ln in lines if re.match(rf"\s+{re.escape(name)}\s+setup ", ln)]
        assert len(phase) == 1, f"no per-phase line for {name}"
        faults[name] = int(re.search(r"page faults (\d+)", phase[0]).group(1))
        same = [ln for ln in lines if re.match(rf"\s+{re.escape(name)}\s+\d+ KiB \|", ln)]
        assert len(same) == 1 and "same channels+payloads as thread: True, same bytes per seed: True" in same[0]
    assert faults["bulk"] <= MAX_DEFAULT_FAULTS, faults
    assert faults["process"] > MAX_DEFAULT_FAULTS, faults  # its own run does pay for its fork
    assert lines[-1].startswith("RESULT recorded / runner (default Recorder")
