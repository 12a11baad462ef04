"""``feedsim squeeze equilibria|plan|plot``: squeeze-field analysis of planar parts.

Conventions (``docs/cli.md``): squeeze line x = 0, unit field (-sign x, 0);
theta is the CCW rotation of the part from its own frame, rad in ``[0, 2 pi)``; plan angles are
squeeze-line directions, rad CCW from the x axis.  See ``docs/squeeze.md`` for every field.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from feedsim.cli.args import command, family
from feedsim.cli.output import emit
from feedsim.errors import InputError

MODEL_CHOICES = ("field", "gripper")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``squeeze`` command family to the root parser's ``subparsers``."""
    sub = family(
        subparsers,
        "squeeze",
        help="squeeze-field equilibria, orienting plans and plots for planar parts",
        description="Equilibrium analysis and orienting plans in unit squeeze fields (or a parallel-jaw gripper).",
    )

    with command(
        sub,
        "equilibria",
        cmd_equilibria,
        help="stable and unstable orientations in the squeeze field x = 0",
        description="Orientation equilibria theta (rad CCW from the part's own frame, [0, 2 pi)) in the unit "
        "squeeze field (-sign x, 0), with the offset x (m) of the centre of area from the squeeze line.",
    ) as p:
        _part_and_model(p)

    with command(
        sub,
        "plan",
        cmd_plan,
        help="shortest squeeze plan that orients the part (Goldberg's algorithm)",
        description="Squeeze-line angles (rad CCW from the x axis, applied in order) that bring every initial "
        "orientation to one orientation up to part and field symmetry, each with its angular margin (rad).",
    ) as p:
        _part_and_model(p)

    with command(
        sub,
        "plot",
        cmd_plot,
        help="moment, turn and squeeze functions and the stable poses, to PNG or SVG",
        description="Plot the moment (or diameter), turn and squeeze functions over [0, 2 pi) and the part in "
        "each stable equilibrium.",
    ) as p:
        _part_and_model(p)
        p.add_argument("--out", required=True, type=Path, metavar="FILE.png|svg", help="output image")


def _part_and_model(p: argparse.ArgumentParser) -> None:
    p.add_argument("part", metavar="PART", help="built-in planar part name or JSON part file")
    p.add_argument("--model", choices=MODEL_CHOICES, default="field", help="field (default) or gripper")


def _load(spec: str):
    from feedsim.planar import load_part
    from feedsim.planar.limits import SQUEEZE_MAX_VERTICES

    return load_part(spec, max_vertices=SQUEEZE_MAX_VERTICES, command="squeeze")  # size envelope: docs/cli.md


def _round(xs, nd: int = 12) -> list[float]:
    return [round(float(x), nd) for x in xs]


def cmd_equilibria(args: argparse.Namespace) -> int:
    from feedsim.chladni import models

    part = _load(args.part)
    eq = models.equilibria(part, args.model)
    payload: dict[str, Any] = {
        "part": part.name,
        "model": args.model,
        "stable": _round(eq.stable),
        "unstable": _round(eq.unstable),
        "symmetry_order": part.symmetry_order,
        "stable_details": [
            {"theta": float(t), "x": float(x), "moment_slope": None if math.isnan(d) else float(d)}
            for t, x, d in zip(eq.stable, eq.stable_offset, eq.stable_slope, strict=True)
        ],
        "unstable_details": [
            {"theta": float(t), "x": float(x), "moment_slope": None if math.isnan(d) else float(d)}
            for t, x, d in zip(eq.unstable, eq.unstable_offset, eq.unstable_slope, strict=True)
        ],
        "events": int(len(eq.events)),
    }

    def text(p: dict[str, Any]) -> str:
        lines = [f"part {p['part']} ({p['model']} model), symmetry order {p['symmetry_order']}"]
        lines.append("stable   theta (rad): " + ", ".join(f"{t:.6f}" for t in p["stable"]))
        lines.append("unstable theta (rad): " + ", ".join(f"{t:.6f}" for t in p["unstable"]))
        lines.append(
            "relaxed 2PHASE (x m, theta rad) stable pairs: "
            + ", ".join(f"({d['x']:+.6f}, {d['theta']:.6f})" for d in p["stable_details"])
        )
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    from feedsim.chladni import models

    part = _load(args.part)
    try:
        plan = models.plan(part, args.model)
    except ValueError as exc:  # no plan: report as a property of the input part
        raise InputError(f"part {part.name!r}: {exc}") from None
    payload = {
        "part": part.name,
        "model": args.model,
        "angles": _round(plan.angles),
        "final_orientations": _round(plan.final_orientations, 9),
        "margins": [None if math.isinf(m) else float(m) for m in plan.margins],
        "period": plan.period,
        "symmetry_order": part.symmetry_order,
        "verified_samples": plan.verified_samples,
    }

    def text(p: dict[str, Any]) -> str:
        lines = [
            f"part {p['part']} ({p['model']} model): {len(p['angles'])} squeeze(s), verified on "
            f"{p['verified_samples']} initial orientations"
        ]
        for i, (a, m) in enumerate(zip(p["angles"], p["margins"], strict=True), 1):
            margin = "any angle" if m is None else f"margin +-{m:.4f} rad"
            lines.append(f"  {i}. squeeze line at {a:.6f} rad ({math.degrees(a):.2f} deg), {margin}")
        lines.append(
            "final orientations (rad): "
            + ", ".join(f"{t:.6f}" for t in p["final_orientations"])
            + f"  (one orientation modulo {p['period']:.6f} rad)"
        )
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    suffix = args.out.suffix.lower()
    if suffix not in (".png", ".svg"):
        raise InputError(f"--out {args.out}: expected a .png or .svg file name")
    from feedsim.outputs import check_writable

    check_writable(args.out, what="--out")  # before any work: exit 2 naming the path
    part = _load(args.part)
    from feedsim.chladni.plots import plot_squeeze

    try:
        out = plot_squeeze(part, args.out, model=args.model)
    except OSError as exc:
        raise InputError(f"--out {args.out}: cannot write ({exc.strerror or exc})") from None
    emit(
        {"part": part.name, "model": args.model, "out": str(out)}, as_json=args.json, text=lambda p: f"wrote {p['out']}"
    )
    return 0
