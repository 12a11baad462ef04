"""Bad input to ``feedsim sweep``: one line on stderr, exit 2, no traceback, nothing written or lost.

The rows are tests/corpus/cases_sweep.py's (the bad-input corpus); here they run in-process
(fast) and every file in the case's folder must be byte-for-byte unchanged afterwards.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from feedsim.cli import main

_spec = importlib.util.spec_from_file_location(
    "cases_sweep", Path(__file__).resolve().parent.parent / "corpus" / "cases_sweep.py"
)
corpus = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(corpus)


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    return {p.name: (p.read_bytes() if p.is_file() else None) for p in sorted(folder.iterdir())}


@pytest.mark.parametrize(("argv", "fragment"), [c[1:] for c in corpus.CASES], ids=[c[0] for c in corpus.CASES])
def test_bad_input_is_one_line_exit_2_and_nothing_changes(tmp_path, capsys, argv, fragment):
    corpus.make_files(tmp_path)
    before = _snapshot(tmp_path)
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(args) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], cap.err
    assert "Traceback" not in cap.err
    assert _snapshot(tmp_path) == before  # no table, journal or figure written; existing files intact
