"""Bad-input cases for ``feedsim grammar plan``: each row is (case id, argv, a fragment of the
one-line error).  Every case must exit with status 2, one line on stderr, no traceback.

``{tmp}`` in an argument is replaced by a fresh temporary folder (the malformed FIELDS.json files
are written there by :func:`make_files`).
"""

from __future__ import annotations

import json
from pathlib import Path

PLAN = ["grammar", "plan"]

CASES: list[tuple[str, list[str], str]] = [
    ("unknown-part", [*PLAN, "no-such-part", "--fields", "{tmp}/good.json"], "unknown part"),
    ("missing-part-file", [*PLAN, "{tmp}/missing.json", "--fields", "{tmp}/good.json"], "no such file"),
    ("missing-fields-flag", [*PLAN, "R20"], "--fields"),
    ("missing-fields-file", [*PLAN, "R20", "--fields", "{tmp}/nope.json"], "no such file"),
    ("fields-is-directory", [*PLAN, "R20", "--fields", "{tmp}"], "directory"),
    ("malformed-json", [*PLAN, "R20", "--fields", "{tmp}/malformed.json"], "invalid JSON"),
    ("not-utf8", [*PLAN, "R20", "--fields", "{tmp}/binary.json"], "UTF-8"),
    ("no-fields-key", [*PLAN, "R20", "--fields", "{tmp}/nokey.json"], '"fields"'),
    ("empty-fields", [*PLAN, "R20", "--fields", "{tmp}/empty.json"], "non-empty"),
    ("nan-angle", [*PLAN, "R20", "--fields", "{tmp}/nan_angle.json"], "angle must be finite"),
    ("inf-point", [*PLAN, "R20", "--fields", "{tmp}/inf_point.json"], "point x must be finite"),
    ("string-angle", [*PLAN, "R20", "--fields", "{tmp}/string_angle.json"], "angle must be a number"),
    ("unknown-type", [*PLAN, "R20", "--fields", "{tmp}/unknown_type.json"], "unknown field type"),
    ("missing-angle", [*PLAN, "R20", "--fields", "{tmp}/missing_angle.json"], "missing key 'angle'"),
    ("missing-name", [*PLAN, "R20", "--fields", "{tmp}/missing_name.json"], "missing key 'name'"),
    ("bad-point", [*PLAN, "R20", "--fields", "{tmp}/bad_point.json"], "point must be [x, y]"),
    ("duplicate-name", [*PLAN, "R20", "--fields", "{tmp}/duplicate.json"], "duplicate field name"),
    ("negative-magnitude", [*PLAN, "R20", "--fields", "{tmp}/neg_mag.json"], "magnitude must be positive"),
    ("no-orthogonal-pair", [*PLAN, "R20", "--fields", "{tmp}/parallel.json"], "no orthogonal pair"),
    (
        "samples-too-few",
        [*PLAN, "R20", "--fields", "{tmp}/good.json", "--samples", "2"],
        "--samples: must be in [5, 401], got 2",
    ),
    ("unwritable-png", [*PLAN, "R20", "--fields", "{tmp}/good.json", "--png", "/nonexistent-dir/g.png"], "--png"),
    ("png-bad-suffix", [*PLAN, "R20", "--fields", "{tmp}/good.json", "--png", "{tmp}/g.txt"], "--png"),
    ("unwritable-dot", [*PLAN, "R20", "--fields", "{tmp}/good.json", "--dot", "/nonexistent-dir/g.dot"], "--dot"),
]

_GOOD = [
    {"name": "A", "type": "squeeze", "angle": 0.0, "point": [0.0, 0.04]},
    {"name": "B", "type": "squeeze", "angle": 1.5707963267948966, "point": [0.06, 0.0]},
]


def _one(**over) -> dict:
    f = dict(_GOOD[0])
    f.update(over)
    return {"fields": [f, _GOOD[1]]}


def make_files(tmp: Path) -> None:
    """Write the malformed inputs the cases refer to."""
    (tmp / "good.json").write_text(json.dumps({"fields": _GOOD}))
    (tmp / "malformed.json").write_text('{"fields": [ {"name": "A", ')
    (tmp / "binary.json").write_bytes(b"\xff\xfe\x00garbage")
    (tmp / "nokey.json").write_text(json.dumps({"vocabulary": _GOOD}))
    (tmp / "empty.json").write_text(json.dumps({"fields": []}))
    (tmp / "nan_angle.json").write_text('{"fields": [{"name": "A", "type": "squeeze", "angle": NaN, "point": [0, 0]}]}')
    (tmp / "inf_point.json").write_text(
        '{"fields": [{"name": "A", "type": "squeeze", "angle": 0, "point": [Infinity, 0]}]}'
    )
    (tmp / "string_angle.json").write_text(json.dumps(_one(angle="90deg")))
    (tmp / "unknown_type.json").write_text(json.dumps(_one(type="modal")))
    f = dict(_GOOD[0])
    del f["angle"]
    (tmp / "missing_angle.json").write_text(json.dumps({"fields": [f]}))
    f = dict(_GOOD[0])
    del f["name"]
    (tmp / "missing_name.json").write_text(json.dumps({"fields": [f]}))
    (tmp / "bad_point.json").write_text(json.dumps(_one(point=[0.0])))
    (tmp / "duplicate.json").write_text(json.dumps({"fields": [_GOOD[0], _GOOD[0]]}))
    (tmp / "neg_mag.json").write_text(json.dumps(_one(magnitude=-1.0)))
    (tmp / "parallel.json").write_text(
        json.dumps({"fields": [_GOOD[0], {"name": "G", "type": "squeeze", "angle": 0.0, "point": [0.0, -0.04]}]})
    )
