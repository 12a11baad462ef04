"""``feedsim grammar plan``: optimal posing plans from a vocabulary of squeeze fields (paper section 6).

Frame: the plate-centred frame of ``models/chladni`` (x, y in metres).  Field angles are squeeze-line
directions, rad CCW from the x axis; theta is the part's rotation from its own frame, rad, given
modulo its symmetry 2 pi / k.  See ``docs/cli.md`` ("Manipulation grammars") for every field.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from feedsim.cli.args import add_numbers, command, family, integer
from feedsim.cli.output import emit
from feedsim.errors import InputError

MAX_FIELDS = 16  # the search is exponential in the equilibria per operator (Proposition 13)
MAX_EQUILIBRIA = 64  # total equilibria over all operators: 2^E states per operator at most
MAX_FIELDS_FILE_BYTES = 1 << 20


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``grammar`` command family."""
    sub = family(
        subparsers,
        "grammar",
        help="manipulation-grammar plans: pose a part uniquely with a finite vocabulary of squeeze fields",
        description="Finite field operators from orthogonal pairs of squeeze fields, their equilibria, the "
        "transition table by first-order simulation and the breadth-first search for an optimal plan.",
    )
    with command(
        sub,
        "plan",
        cmd_plan,
        help="optimal plan that poses PART uniquely, or the proof that none exists",
        description='FIELDS.json: {"fields": [{"name": "A", "type": "squeeze", "angle": RAD, '
        '"point": [X, Y]}, ...]} in metres and radians (angle: squeeze-line direction CCW from x).',
    ) as p:
        p.add_argument("part", metavar="PART", help="built-in planar part name or JSON part file")
        p.add_argument("--fields", required=True, type=Path, metavar="FIELDS.json", help="the field vocabulary")
        p.add_argument("--dot", type=Path, metavar="OUT.dot", help="write the state graph (Fig. 20) as Graphviz DOT")
        p.add_argument("--png", type=Path, metavar="OUT.png", help="draw the state graph (Fig. 20) to PNG or SVG")
        samples_help = "start positions across the second field's line per first-field equilibrium (default 41, 5..401)"
        add_numbers(p, ("--samples", integer(5, 401), 41, "N", samples_help))


def _round(x: float, nd: int = 9) -> float:
    return round(float(x), nd) + 0.0  # no negative zero


def cmd_plan(args: argparse.Namespace) -> int:
    from feedsim.chladni.fields import load_fields
    from feedsim.outputs import check_writable
    from feedsim.planar import load_part
    from feedsim.planar.limits import SQUEEZE_MAX_VERTICES

    dot = check_writable(args.dot, what="--dot") if args.dot is not None else None
    png = check_writable(args.png, what="--png", suffixes=(".png", ".svg")) if args.png is not None else None
    part = load_part(args.part, max_vertices=SQUEEZE_MAX_VERTICES, command="grammar plan")
    try:
        size = args.fields.stat().st_size
    except FileNotFoundError:
        raise InputError(f"fields file {args.fields}: no such file") from None
    except OSError as exc:
        raise InputError(f"fields file {args.fields}: cannot read ({exc.strerror or exc})") from None
    if args.fields.is_dir():
        raise InputError(f"fields file {args.fields}: is a directory")
    if size > MAX_FIELDS_FILE_BYTES:
        raise InputError(f"fields file {args.fields}: {size} bytes; at most {MAX_FIELDS_FILE_BYTES}")
    fields = load_fields(args.fields)
    if len(fields) > MAX_FIELDS:
        raise InputError(f"fields file {args.fields}: {len(fields)} fields; at most {MAX_FIELDS}")

    from feedsim.chladni.grammar import GrammarPlanner

    try:
        planner = GrammarPlanner(part, fields, samples=args.samples)
    except ValueError as exc:
        raise InputError(f"fields file {args.fields}: {exc}") from None
    res = planner.plan(max_equilibria=MAX_EQUILIBRIA)
    payload = result_payload(res)
    if dot is not None:
        from feedsim.chladni.grammar_graph import to_dot
        from feedsim.outputs import atomic_write

        with atomic_write(dot, "w", what="--dot") as fh:
            fh.write(to_dot(res))
        payload["dot"] = str(dot)
    if png is not None:
        from feedsim.chladni.grammar_graph import plot_state_graph

        plot_state_graph(res, png)
        payload["png"] = str(png)
    emit(payload, as_json=args.json, text=_text)
    return 0


def result_payload(res) -> dict[str, Any]:
    """The ``grammar plan --json`` object of a :class:`~feedsim.chladni.grammar.GrammarResult`."""
    eqs = [
        {
            "index": e.index,
            "operator": e.operator,
            "x": _round(e.pose[0]),
            "y": _round(e.pose[1]),
            "theta": _round(e.pose[2]),
        }
        for e in res.equilibria
    ]
    final = None
    if res.final is not None:
        e = res.equilibria[res.final - 1]
        final = {"index": e.index, "x": _round(e.pose[0]), "y": _round(e.pose[1]), "theta": _round(e.pose[2])}
    return {
        "part": res.part,
        "plan": res.plan_fields,
        "equilibria": eqs,
        "plan_operators": res.plan,
        "operators": res.operators,
        "final": final,
        "theta_period": _round(res.period, 12),
        "table": [[sorted(int(i) for i in cell) for cell in row] for row in res.table],
        "reachable_states": len(res.states) - 1,
        "max_claim11_error": {"position_m": res.max_claim11_error[0], "theta_rad": res.max_claim11_error[1]},
        "proof": None
        if res.plan is not None
        else (f"all {len(res.states) - 1} states reachable from any pose hold 2 or more equilibria"),
    }


def _f(v: float) -> str:
    return f"{round(v, 4) + 0.0:+.4f}"  # no "-0.0000"


def _text(p: dict[str, Any]) -> str:
    lines = [f"part {p['part']}: operators {' '.join(p['operators'])}"]
    for e in p["equilibria"]:
        lines.append(
            f"  e{e['index']:<3d} {e['operator']:>4}  x {e['x']:+.4f} m  y {e['y']:+.4f} m  "
            f"theta {e['theta']:.4f} rad ({math.degrees(e['theta']):.1f} deg)"
        )
    if p["plan"] is None:
        lines.append(f"no plan exists: {p['proof']}")
    else:
        f = p["final"]
        lines.append(
            f"plan: {' '.join(p['plan_operators'])} = {''.join(p['plan'])} -> e{f['index']} "
            f"({f['x']:+.4f}, {f['y']:+.4f}, {f['theta']:.4f})"
        )
    return "\n".join(lines)
