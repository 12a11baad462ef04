"""Bad-input cases for ``feedsim vtrap`` and ``feedsim bowl``: each row is (case id, argv, a fragment
of the one-line error).  Every case must exit with status 2, one line on stderr, no traceback.

``{tmp}`` in an argument is replaced by a fresh temporary folder (unreadable / malformed files are
written there by :func:`make_files`).
"""

from __future__ import annotations

from pathlib import Path

DESIGN = ["vtrap", "design"]
CHECK = ["vtrap", "check"]
CONVEY = ["bowl", "convey", "--accel-g", "3", "--freq", "60", "--angle-deg", "20", "--slope-deg", "3", "--mu", "0.4"]


def _convey(**over: str) -> list[str]:
    args = list(CONVEY)
    for k, v in over.items():
        args[args.index("--" + k.replace("_", "-")) + 1] = v
    return args


CASES: list[tuple[str, list[str], str]] = [
    ("design-unknown-part", [*DESIGN, "no-such-part"], "unknown part"),
    ("design-missing-mesh", [*DESIGN, "{tmp}/missing.stl"], "no such file"),
    ("design-malformed-mesh", [*DESIGN, "{tmp}/garbage.stl"], "part file"),
    ("design-open-mesh", [*DESIGN, "{tmp}/open.stl"], "not closed"),
    ("design-tilt-too-steep", [*DESIGN, "box", "--tilt", "0.5"], "--tilt: must be in [0, 0.2] rad, got 0.5"),
    ("design-negative-width", [*DESIGN, "box", "--width", "-0.04"], "--width: must be > 0, got -0.04"),
    ("design-nan-width", [*DESIGN, "box", "--width", "nan"], "--width: must be finite, got 'nan'"),
    (
        "design-alpha-range-reversed",
        [*DESIGN, "box", "--alpha-range", "2.0,1.0"],
        "--alpha-range: need A < B, got '2.0,1.0'",
    ),
    (
        "design-alpha-range-beyond-pi",
        [*DESIGN, "box", "--alpha-range", "0.5,3.5"],
        "--alpha-range: must be in (0, pi) rad, got 3.5",
    ),
    ("design-beta-range-one-number", [*DESIGN, "box", "--beta-range", "1.0"], "--beta-range: expected two numbers A,B"),
    ("design-beta-range-nan", [*DESIGN, "box", "--beta-range", "nan,2"], "--beta-range: must be finite"),
    ("design-alpha-step-too-coarse", [*DESIGN, "box", "--alpha-step", "0.1"], "--alpha-step"),
    ("design-negative-jump", [*DESIGN, "box", "--jump", "-0.001"], "--jump: must be in [0, 1] m, got -0.001"),
    ("design-jump-beyond-any-hop", [*DESIGN, "box", "--jump", "1e9"], "--jump: must be in [0, 1] m, got 1e+09"),
    (
        "design-slide-beyond-any-hop",
        [*DESIGN, "box", "--jump", "0.001", "--slide", "2"],
        "--slide: must be in [0, 1] m",
    ),
    ("design-slide-without-jump", [*DESIGN, "box", "--slide", "0.001"], "--slide"),
    ("design-bad-com", [*DESIGN, "box", "--com", "0,0"], "--com: expected three numbers X,Y,Z"),
    ("design-com-outside", [*DESIGN, "box", "--com", "1,0,0"], "outside"),
    ("design-unwritable-plot", [*DESIGN, "box", "--plot", "/nonexistent-dir/x.png"], "--plot"),
    ("design-accel-g-nan", [*DESIGN, "box", "--accel-g", "nan"], "--accel-g: must be finite, got 'nan'"),
    ("design-accel-g-negative", [*DESIGN, "box", "--accel-g", "-1"], "--accel-g: must be in [0.1, 10] g, got -1"),
    (
        "check-accel-g-too-high",
        [*CHECK, "box", "--alpha", "1", "--beta", "2", "--accel-g", "11"],
        "--accel-g: must be in [0.1, 10] g, got 11",
    ),
    ("design-freq-nan", [*DESIGN, "box", "--freq", "nan"], "--freq: must be finite, got 'nan'"),
    (
        "check-freq-negative",
        [*CHECK, "box", "--alpha", "1", "--beta", "2", "--freq", "-5"],
        "--freq: must be in [5, 200] Hz, got -5",
    ),
    ("design-freq-too-high", [*DESIGN, "box", "--freq", "300"], "--freq: must be in [5, 200] Hz, got 300"),
    ("design-fed-wall-gap-nan", [*DESIGN, "box", "--fed-wall-gap", "nan"], "--fed-wall-gap: must be finite, got 'nan'"),
    (
        "design-fed-wall-gap-negative",
        [*DESIGN, "box", "--fed-wall-gap", "-0.001"],
        "--fed-wall-gap: must be in [0, 0.01] m, got -0.001",
    ),
    (
        "design-fed-wall-gap-too-wide",
        [*DESIGN, "box", "--fed-wall-gap", "0.02"],
        "--fed-wall-gap: must be in [0, 0.01] m, got 0.02",
    ),
    ("design-fed-yaw-nan", [*DESIGN, "box", "--fed-yaw", "nan"], "--fed-yaw: must be finite, got 'nan'"),
    ("design-fed-yaw-negative", [*DESIGN, "box", "--fed-yaw", "-0.1"], "--fed-yaw: must be in [0, 0.2] rad, got -0.1"),
    ("design-fed-yaw-too-large", [*DESIGN, "box", "--fed-yaw", "0.3"], "--fed-yaw: must be in [0, 0.2] rad, got 0.3"),
    ("design-fed-margin-nan", [*DESIGN, "box", "--fed-margin", "nan"], "--fed-margin: must be finite, got 'nan'"),
    (
        "design-fed-margin-negative",
        [*DESIGN, "box", "--fed-margin", "-1"],
        "--fed-margin: must be in [0, 0.1] m, got -1",
    ),
    (
        "design-fed-margin-too-large",
        [*DESIGN, "box", "--fed-margin", "0.2"],
        "--fed-margin: must be in [0, 0.1] m, got 0.2",
    ),
    ("check-alpha-below-min", [*CHECK, "box", "--alpha", "1e-300", "--beta", "2.0"], "--alpha: must be >= 0.05 rad"),
    (
        "design-alpha-range-below-min",
        [*DESIGN, "box", "--alpha-range", "0.001,1"],
        "--alpha-range: must start at >= 0.05 rad",
    ),
    ("check-alpha-ge-beta", [*CHECK, "box", "--alpha", "2.0", "--beta", "1.0"], "alpha < beta"),
    ("check-alpha-eq-beta", [*CHECK, "box", "--alpha", "1.0", "--beta", "1.0"], "alpha < beta"),
    ("check-beta-ge-pi", [*CHECK, "box", "--alpha", "1.0", "--beta", "3.2"], "alpha < beta < pi"),
    ("check-nan-alpha", [*CHECK, "box", "--alpha", "nan", "--beta", "2.0"], "--alpha: must be finite"),
    ("check-missing-beta", [*CHECK, "box", "--alpha", "1.0"], "--beta"),
    ("check-unknown-part", [*CHECK, "nope", "--alpha", "1.0", "--beta", "2.0"], "unknown part"),
    ("convey-nan-accel", _convey(accel_g="nan"), "--accel-g: must be finite"),
    ("convey-negative-accel", _convey(accel_g="-1"), "--accel-g: must be >= 0, got -1"),
    ("convey-zero-freq", _convey(freq="0"), "--freq: must be > 0, got 0"),
    ("convey-negative-mu", _convey(mu="-0.1"), "--mu: must be >= 0, got -0.1"),
    ("convey-angle-90", _convey(angle_deg="90"), "--angle-deg"),
    ("convey-slope-inf", _convey(slope_deg="inf"), "--slope-deg: must be finite"),
    ("convey-text-mu", _convey(mu="abc"), "--mu: expected a number, got 'abc'"),
    ("convey-study-unwritable-out", ["bowl", "convey-study", "--out", "/nonexistent-dir/x.png"], "--out"),
    (
        "convey-study-alpha-nan",
        ["bowl", "convey-study", "--out", "{tmp}/x.png", "--alpha", "nan"],
        "--alpha: must be finite",
    ),
    (
        "check-sim-runs-zero",
        [*CHECK, "box", "--alpha", "1", "--beta", "2", "--sim", "--runs", "0"],
        "--runs: must be in [1, 200], got 0",
    ),
    (
        "run-bowl-trap-alpha-ge-beta",
        ["run", "bowl-trap", "--no-record", "--set", "alpha=2.0", "--set", "beta=1.0"],
        "alpha < beta",
    ),
    ("run-bowl-trap-pose-out-of-range", ["run", "bowl-trap", "--no-record", "--set", "pose=50"], "out of range"),
    ("run-bowl-trap-unknown-part", ["run", "bowl-trap", "--no-record", "--set", "part=nope"], "unknown part"),
    (
        "design-dynamic-alphas-negative",
        [*DESIGN, "box", "--dynamic-alphas", "-3"],
        "--dynamic-alphas: must be in [0, 200], got -3",
    ),
    (
        "design-dynamic-alphas-text",
        [*DESIGN, "box", "--dynamic-alphas", "many"],
        "--dynamic-alphas: expected an integer",
    ),
    (
        "check-sim-workers-zero",
        [*CHECK, "box", "--alpha", "1", "--beta", "2.6", "--sim", "--workers", "0"],
        "--workers: must be in [1, 64], got 0",
    ),
    (
        "check-sim-out-not-parquet",
        [*CHECK, "box", "--alpha", "1", "--beta", "2.6", "--sim", "--out", "{tmp}/r.csv"],
        "--out",
    ),
    (
        "check-runs-without-sim",
        [*CHECK, "box", "--alpha", "1", "--beta", "2.6", "--runs", "5"],
        "--runs: only with --sim",
    ),
    (
        "check-out-without-sim",
        [*CHECK, "box", "--alpha", "1", "--beta", "2.6", "--out", "{tmp}/r.parquet"],
        "--out: only",
    ),
    ("check-sim-with-com", [*CHECK, "box", "--alpha", "1", "--beta", "2.6", "--sim", "--com", "0,0,0"], "--com"),
    ("run-bowl-convey-mu-nan", ["run", "bowl-convey", "--no-record", "--set", "mu=nan"], "mu"),
    ("run-bowl-feed-no-parts", ["run", "bowl-feed", "--no-record", "--set", "n_parts=0"], "n_parts"),
]


def make_files(tmp: Path) -> None:
    """Write the malformed inputs the cases refer to."""
    (tmp / "garbage.stl").write_bytes(b"\x00\x01 this is not a mesh \xff" * 10)
    # an open mesh: a box with its top face removed
    import trimesh

    box = trimesh.creation.box(extents=(0.02, 0.02, 0.02))
    keep = box.face_normals[:, 2] < 0.5
    trimesh.Trimesh(box.vertices, box.faces[keep], process=False).export(tmp / "open.stl")
