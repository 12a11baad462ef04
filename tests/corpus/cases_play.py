"""Bad-input cases for ``feedsim play``: each row is (case id, argv, a fragment of the one-line error).

Every case must exit with status 2, one line on stderr, no traceback.  ``{tmp}`` is replaced by
the case's temporary folder, where :func:`make_files` writes a file that is not an MCAP recording.
"""

from __future__ import annotations

from pathlib import Path

CASES: list[tuple[str, list[str], str]] = [
    ("missing-recording", ["play", "{tmp}/missing.mcap", "--save", "{tmp}/out.rrd"], "no such file"),
    ("not-mcap", ["play", "{tmp}/junk.mcap", "--save", "{tmp}/out.rrd"], "not a readable MCAP file"),
    ("no-output", ["play", "{tmp}/junk.mcap"], "give --save OUT.rrd or --spawn"),
    ("save-not-rrd", ["play", "{tmp}/junk.mcap", "--save", "{tmp}/out.txt"], ".rrd"),
    ("save-unwritable", ["play", "{tmp}/junk.mcap", "--save", "/nonexistent-dir/out.rrd"], "--save"),
    ("layout-unwritable", ["play", "{tmp}/junk.mcap", "--foxglove-layout", "/nonexistent-dir/l.json"],
     "--foxglove-layout"),
    ("layout-not-json", ["play", "{tmp}/junk.mcap", "--foxglove-layout", "{tmp}/l.txt"], "layouts are .json files"),
    ("layout-of-junk", ["play", "{tmp}/junk.mcap", "--foxglove-layout", "{tmp}/l.json"], "not a readable MCAP file"),
]


def make_files(tmp: Path) -> None:
    (tmp / "junk.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 40)
