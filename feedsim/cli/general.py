"""``feedsim list``, ``run``, ``play`` and ``parts``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from feedsim.cli.args import command, real, seed
from feedsim.cli.output import emit
from feedsim.errors import InputError
from feedsim.sim.defaults import DEFAULT_TF_RATE_HZ

STRICT_EXIT = 3  # ``run --strict``: exit status when a prediction-vs-simulation check failed
MIN_TF_RATE_HZ, MAX_TF_RATE_HZ = 0.1, 10_000.0  # ``run --tf-rate`` bounds, frames per simulated second (docs/cli.md)


def register(sub: argparse._SubParsersAction) -> None:
    with command(sub, "list", cmd_list, help="list the scenarios"):
        pass

    with command(sub, "run", cmd_run, help="run a scenario, write its MCAP recording, print its summary") as p:
        p.add_argument("scenario", metavar="SCENARIO")
        p.add_argument("--seed", type=seed(), default=0,
                       help="random seed in [0, 2^63) (default 0); same seed, same recording")
        p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                       help="override a scenario parameter (repeatable); `feedsim list` shows them")
        p.add_argument("--out", type=Path, default=None, metavar="PATH.mcap",
                       help="recording path (default recordings/<scenario>-seed<N>.mcap)")
        p.add_argument("--no-record", action="store_true", help="run without writing a recording")
        tf_rate = real(MIN_TF_RATE_HZ, MAX_TF_RATE_HZ, unit="Hz")
        p.add_argument("--tf-rate", type=tf_rate, default=DEFAULT_TF_RATE_HZ, metavar="HZ",
                       help=f"/tf frame rate in simulated time, {MIN_TF_RATE_HZ:g} to {MAX_TF_RATE_HZ:g} Hz "
                       f"(default {DEFAULT_TF_RATE_HZ:g} Hz)")
        p.add_argument("--strict", action="store_true", help=f"exit {STRICT_EXIT} if any check failed")

    play_help = "replay a recording in Rerun (save an .rrd or spawn the viewer)"
    with command(sub, "play", cmd_play, help=play_help, json=False) as p:
        p.add_argument("recording", type=Path, metavar="RECORDING.mcap")
        g = p.add_mutually_exclusive_group()
        g.add_argument("--save", type=Path, metavar="OUT.rrd", help="write a Rerun .rrd file (headless)")
        g.add_argument("--spawn", action="store_true", help="open the Rerun viewer")
        p.add_argument("--foxglove-layout", type=Path, metavar="OUT.json",
                       help="also (or only) write a Foxglove layout for this recording")

    with command(
        sub,
        "parts",
        cmd_parts,
        help="list the built-in parts, or validate and describe one part",
        description="List the built-in parts, or validate and describe one part (built-in name, planar JSON "
        "part file, or .stl/.obj/.ply mesh).",
        epilog=_limits_epilog(),
    ) as p:
        p.add_argument("part", nargs="?", metavar="PART", help="a built-in name or a part file to describe")


def _limits_epilog() -> str:
    from feedsim.parts3d.limits import COACD_MAX_FACES, MAX_FACES, MIN_PRINCIPAL_INERTIA_KG_M2
    from feedsim.planar.limits import MAX_VERTICES, SQUEEZE_MAX_VERTICES

    return (
        f"Limits (docs/cli.md): planar parts up to {MAX_VERTICES} vertices ({SQUEEZE_MAX_VERTICES} for squeeze); "
        f"meshes up to {MAX_FACES} triangles, non-convex ones above {COACD_MAX_FACES} collide through their "
        f"convex hull; parts whose principal moments of inertia are below {MIN_PRINCIPAL_INERTIA_KG_M2:g} kg m^2 "
        "(MuJoCo's floor; an 0402 chip is above it) are refused."
    )


# -- list -------------------------------------------------------------------------
def cmd_list(args: argparse.Namespace) -> int:
    from feedsim.registry import all_scenarios

    rows = [
        {
            "name": s.name,
            "device": s.device,
            "description": s.description,
            "params": [p.describe() for p in s.params],
        }
        for s in all_scenarios().values()
    ]

    def text(payload: dict[str, Any]) -> str:
        out = []
        for r in payload["scenarios"]:
            out.append(f"{r['name']:<28} [{r['device']}] {r['description']}")
            for p in r["params"]:
                unit = f" {p['unit']}" if p["unit"] else ""
                out.append(f"    {p['name']} = {p['default']!r}{unit}  ({p['type']}{_range(p)}) {p['help']}")
        return "\n".join(out)

    emit({"scenarios": rows}, as_json=args.json, text=text)
    return 0


def _range(p: dict[str, Any]) -> str:
    """``, 0 to 5 m`` for a bounded number, ``, one of a, b`` for choices, else empty."""
    if p.get("choices"):
        return ", one of " + ", ".join(map(str, p["choices"]))
    lo, hi = p.get("minimum"), p.get("maximum")
    if lo is None and hi is None:
        return ""
    unit = f" {p['unit']}" if p.get("unit") else ""
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f", {lo_s} to {hi_s}{unit}"


# -- run --------------------------------------------------------------------------
def _parse_sets(items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--set {item!r}: expected KEY=VALUE")
        out[key.strip()] = value
    return out


def _run_text(s: dict[str, Any]) -> str:
    lines = [
        f"scenario {s['scenario']} (seed {s['seed']}): {'all checks passed' if s['passed'] else 'SOME CHECKS FAILED'}",
        f"  simulated {s['sim_time_s']:.4g} s in {s['wall_time_s']:.3g} s wall time",
        f"  recording: {s['recording']}",
        "  checks:",
    ]
    for c in s["checks"]:
        mark = "ok  " if c["passed"] else "FAIL"
        lines.append(f"    [{mark}] {c['name']}: predicted {c['predicted']}, simulated {c['simulated']}, "
                     f"tolerance {c['tolerance']}")
    lines.append("  metrics:")
    for k, v in s["metrics"].items():
        lines.append(f"    {k} = {v:.6g}" if isinstance(v, float) else f"    {k} = {v}")
    for n in s["notes"]:
        lines.append(f"  note: {n}")
    return "\n".join(lines)


def cmd_run(args: argparse.Namespace) -> int:
    from feedsim.runner import run_scenario

    summary = run_scenario(
        args.scenario,
        seed=args.seed,
        overrides=_parse_sets(args.sets),
        out=args.out,
        record=not args.no_record,
        tf_rate_hz=args.tf_rate,
    )
    emit(summary, as_json=args.json, text=_run_text)
    return STRICT_EXIT if args.strict and not summary["passed"] else 0


# -- play -------------------------------------------------------------------------
def cmd_play(args: argparse.Namespace) -> int:
    from feedsim.playback.rerun_play import play

    if args.recording.is_dir():
        raise InputError(f"recording {args.recording}: is a directory, not an .mcap file")
    if args.foxglove_layout is not None:
        from feedsim.playback.rerun_play import write_foxglove_layout

        print(f"wrote {write_foxglove_layout(args.recording, args.foxglove_layout)}")
        if args.save is None and not args.spawn:
            return 0
    saved = play(args.recording, save=args.save, spawn=args.spawn)
    if saved is not None:
        print(f"wrote {saved}")
    return 0


# -- parts ------------------------------------------------------------------------
def _planar_module():
    try:
        import feedsim.planar as planar
    except ModuleNotFoundError:
        return None
    return planar


def _describe_part(spec: str) -> dict[str, Any]:
    from feedsim.parts3d import load_part3d
    from feedsim.parts3d.library import MESH_SUFFIXES

    planar = _planar_module()
    is_mesh = Path(spec).suffix.lower() in MESH_SUFFIXES
    if planar is not None and not is_mesh and (spec in planar.builtin_names() or spec.endswith(".json")):
        return {"kind": "planar", **planar.load_part(spec).describe()}
    return load_part3d(spec).describe()


def cmd_parts(args: argparse.Namespace) -> int:
    from feedsim.parts3d import builtin_names as names3d
    from feedsim.parts3d.library import builtin_description

    if args.part:
        emit(_describe_part(args.part), as_json=args.json)
        return 0
    rows = []
    planar = _planar_module()
    if planar is not None:
        for name in planar.builtin_names():
            rows.append({"name": name, "kind": "planar", **_strip(planar.load_part(name).describe())})
    for name in names3d():
        rows.append({"name": name, "kind": "3d", "description": builtin_description(name)})

    def text(payload: dict[str, Any]) -> str:
        return "\n".join(f"{r['name']:<16} {r['kind']:<7} {r.get('description', '')}" for r in payload["parts"])

    emit({"parts": rows}, as_json=args.json, text=text)
    return 0


def _strip(d: dict[str, Any]) -> dict[str, Any]:
    """Drop the bulky vertex lists from a planar part description for the listing."""
    return {k: v for k, v in d.items() if k not in ("vertices", "holes", "name", "kind")}
