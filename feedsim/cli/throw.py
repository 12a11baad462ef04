"""``feedsim throw cycle|map|design``: the 1JAG throwing arm (see ``docs/cli.md``, ``docs/throw.md``).

Conventions: edge i joins hull vertices i and i+1, counter-clockwise from the part's first hull
vertex as given; R is the throwing radius (m, centre of mass x from the pivot with the arm
horizontal); ``--h`` the arm-surface offset (m), ``--theta-dot`` the release rate (rad/s),
``--g`` the gravity along the tilted table (m/s^2, < 0).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from feedsim.cli.args import finite, integer, pair, seed, within
from feedsim.cli.output import add_json_flag, emit
from feedsim.errors import InputError

FLIP_SEARCH_MAX_M = 5.0  # throw map: R_flip is searched up to this R (m); a slower throw reports no flip


def _common(p: argparse.ArgumentParser, *, g_mu: bool = True) -> None:
    from feedsim.throw.throwmap import DEFAULT_MU, PAPER_G, PAPER_H_M, PAPER_THETA_DOT

    p.add_argument("part", metavar="PART", help="built-in planar part name or JSON part file")
    p.add_argument(
        "--h",
        type=finite(),
        default=PAPER_H_M,
        metavar="H",
        help=f"arm surface offset from the pivot, m (default {PAPER_H_M})",
    )
    p.add_argument(
        "--theta-dot",
        type=finite(),
        default=PAPER_THETA_DOT,
        metavar="TD",
        help=f"release angular rate, rad/s (default 80 deg/s = {PAPER_THETA_DOT:.6f})",
    )
    if g_mu:
        p.add_argument(
            "--g",
            type=finite(),
            default=PAPER_G,
            metavar="G",
            help=f"gravity along the table, m/s^2, < 0 (default {PAPER_G})",
        )
        p.add_argument(
            "--mu",
            type=finite(),
            default=DEFAULT_MU,
            metavar="MU",
            help=f"arm-part friction coefficient (default {DEFAULT_MU})",
        )


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``throw`` command family to the root parser's ``subparsers``."""
    parser = subparsers.add_parser(
        "throw",
        help="1JAG throwing arm: throw map, limit cycles, throw design",
        description="Repeated impulsive throws and sticking catches of a planar part on a one-joint arm.",
    )
    sub = parser.add_subparsers(dest="throw_command", metavar="SUBCOMMAND", parser_class=type(parser))
    sub.required = True

    p = sub.add_parser(
        "cycle",
        help="the limit cycle reached from a grid of initial states",
        description="Iterate the throw map from every stable edge and a grid of radii; report the "
        "common cycle (edge sequence), its throws per cycle and the fraction of states that reach it.",
    )
    _common(p)
    p.add_argument("--grid", type=integer(), default=20, metavar="N", help="initial radii per stable edge (default 20)")
    p.add_argument("--sim", action="store_true", help="also throw the part on the MuJoCo arm")
    p.add_argument(
        "--sim-states",
        type=integer(),
        default=4,
        metavar="N",
        help="initial states thrown on the MuJoCo arm with --sim (default 4)",
    )
    p.add_argument(
        "--sim-throws",
        type=integer(),
        default=100,
        metavar="N",
        help="throws per initial state on the MuJoCo arm with --sim (default 100)",
    )
    p.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="write Fig. 5 (R against throw number, coloured by edge) and the basin",
    )
    add_json_flag(p)
    p.set_defaults(func=cmd_cycle)

    p = sub.add_parser(
        "map",
        help="the throw map R -> R1 per stable edge with R_grasp, R_flip, R_max",
        description="Sample f(i, R) on every stable edge between max(R_grasp, R_clear) and R_max.",
    )
    _common(p)
    p.add_argument("--samples", type=integer(), default=40, metavar="N", help="radii sampled per edge (default 40)")
    p.add_argument("--plot", type=Path, default=None, metavar="FILE.png", help="write the jog/flip map plot")
    add_json_flag(p)
    p.set_defaults(func=cmd_map)

    p = sub.add_parser(
        "design",
        help="search (theta_dot, h) so every initial state ends on a chosen edge",
        description="Search release rate and offset within bounds for a limit set that brings "
        "every initial state of a grid to rest on edge I after a known number of throws; where no "
        "fixed setting can, search a release-rate schedule (one rate per throw, no sensing) that does.",
    )
    p.add_argument("part", metavar="PART", help="built-in planar part name or JSON part file")
    p.add_argument("--edge", type=integer(), required=True, metavar="I", help="wanted final (stable) edge")
    p.add_argument(
        "--theta-dot-range",
        type=pair(),
        default=None,
        metavar="A,B",
        help="release-rate bounds, rad/s (default 0.35,2.8: 20-160 deg/s)",
    )
    p.add_argument(
        "--h-range",
        type=pair(),
        default=None,
        metavar="A,B",
        help="offset bounds, m (default -0.005,0.02)",
    )
    p.add_argument("--g", type=finite(), default=None, metavar="G", help="gravity, m/s^2 (default -2.2)")
    p.add_argument("--mu", type=finite(), default=None, metavar="MU", help="friction (default 1.0)")
    p.add_argument("--sim", action="store_true", help="confirm the design on the MuJoCo arm")
    p.add_argument(
        "--sim-states",
        type=integer(),
        default=50,
        metavar="N",
        help="random initial states for the MuJoCo confirmation (default 50)",
    )
    p.add_argument(
        "--sim-seed", type=seed(2**31 - 1), default=0, metavar="S", help="seed of the random initial states (default 0)"
    )
    p.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="write the design map over (theta_dot, h) and R against throw number for the design",
    )
    add_json_flag(p)
    p.set_defaults(func=cmd_design)


def _count(name: str, v: int, lo: int, hi: int) -> int:
    return within(name, v, lo, hi)


def _settings(args: argparse.Namespace):
    from feedsim.throw.throwmap import ThrowSettings

    return ThrowSettings(h=args.h, theta_dot=args.theta_dot, g=args.g, mu=args.mu).check()


def _part(spec: str):
    from feedsim.throw.part import load_throw_part

    part = load_throw_part(spec)
    if not part.stable_edges:
        raise InputError(f"part {part.name}: no stable edge")
    return part


def _check_plot(path: Path | None) -> Path | None:
    if path is None:
        return None
    from feedsim.outputs import check_writable

    return check_writable(path, what="--plot", suffixes=(".png",))


def _check_h(part, h: float) -> None:
    if h + part.d_min <= 0:
        raise InputError(
            f"--h {h}: the arm surface must lie below the centre of mass on every stable edge "
            f"(h > -d_min = {-part.d_min:.6g} m)"
        )


def cmd_cycle(args: argparse.Namespace) -> int:
    import numpy as np

    from feedsim.throw.grasp import friction_need
    from feedsim.throw.throwmap import limit_set, r_clear_all, r_grasp_all

    s = _settings(args)
    _count("--grid", args.grid, 2, 500)
    _count("--sim-states", args.sim_states, 1, 1000)
    _count("--sim-throws", args.sim_throws, 1, 2000)
    plot = _check_plot(args.plot)
    part = _part(args.part)
    _check_h(part, s.h)
    ls = limit_set(part, s, n_r=args.grid)
    rg, rc = r_grasp_all(part, s), r_clear_all(part)
    need = friction_need(part, h=s.h)
    payload: dict[str, Any] = {
        "part": part.name,
        "stable_edges": part.stable_edges,
        "r_grasp": {str(i): float(rg[i]) for i in part.stable_edges},
        "cycle": list(ls.cycle),
        "throws_per_cycle": None if not ls.cycle else int(round(ls.throws_per_cycle)),
        "converged_fraction": ls.converged_fraction,
        "throws_per_cycle_mean": None if not ls.cycle else ls.throws_per_cycle,
        "thickness": {str(e): list(b) for e, b in sorted(ls.thickness_m.items())},
        "r_clear": {str(i): float(rc[i]) for i in part.stable_edges},
        "mu_min": need.mu_min,
        "r_grasp_all": need.r_all_m,
        "initial_states": int(len(ls.r0_m)),
        "h": s.h,
        "theta_dot": s.theta_dot,
        "g": s.g,
        "mu": s.mu,
        "sim": None,
    }
    if args.sim:
        from feedsim.throw.plant import compare_cycle

        sim = compare_cycle(part, s, ls, n_states=args.sim_states, n_throws=args.sim_throws)
        arrays = sim.pop("_arrays")
        payload["sim"] = sim
    if plot is not None:
        from feedsim.throw.plots import plot_cycle

        # the run drawn, with or without --sim: the first state --sim throws (compare_cycle throws states
        # spread over the grid's upper half in R, starting with its first), so the title's start is the same
        state = int(np.flatnonzero(ls.r0_m >= np.median(ls.r0_m))[0])
        overlay = {"edges": arrays["edges"][:, 0], "radii": arrays["radii"][:, 0]} if args.sim else None
        plot_cycle(part, s, ls, plot, state=state, sim=overlay)
        payload["plot"] = str(plot)

    def text(p: dict[str, Any]) -> str:
        lines = [
            f"part {p['part']}: stable edges {p['stable_edges']}, R_grasp (m) "
            + ", ".join(f"{k}: {v:.4f}" for k, v in p["r_grasp"].items())
        ]
        if p["cycle"]:
            lines.append(
                f"cycle {' -> '.join(map(str, p['cycle']))} ({p['throws_per_cycle_mean']:.1f} throws), "
                f"reached from {100 * p['converged_fraction']:.0f} % of {p['initial_states']} states"
            )
        else:
            esc = int(ls.trajectory.escaped.sum())
            lines.append(
                f"no cycle found from {p['initial_states']} states within {int(ls.throws.max())} throws"
                + (f" ({esc} left the map's domain: a throw it leaves undefined)" if esc else "")
            )
        if p["sim"] is not None:
            sim = p["sim"]
            cyc = (
                f"cycle {' -> '.join(map(str, sim['cycle']))} ({sim['throws_per_cycle']:.1f} throws)"
                if sim["cycle"]
                else f"no cycle within {sim['throws_per_state']} throws"
            )
            lines.append(
                f"MuJoCo: {cyc}, "
                f"same landing edge {100 * sim['same_edge_fraction']:.0f} %, "
                f"median |dR1| {1000 * sim['median_abs_dr1_m']:.2f} mm"
            )
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    import numpy as np

    from feedsim.throw.throwmap import GRID_MARGIN_M, edge_ranges, r_min_all, throw_map

    s = _settings(args)
    _count("--samples", args.samples, 2, 5000)
    plot = _check_plot(args.plot)
    part = _part(args.part)
    _check_h(part, s.h)
    ranges = edge_ranges(part, s, r_search_max=FLIP_SEARCH_MAX_M)
    rmin = r_min_all(part, s)
    edges = []
    for i, er in ranges.items():
        hi = er.r_max if math.isfinite(er.r_max) else 2.0 * rmin[i]
        rs = np.linspace(rmin[i] + GRID_MARGIN_M, hi, args.samples)  # at R_clear a vertex sits on the pivot
        res = throw_map(part, np.full(len(rs), i), rs, s)
        samples = [
            # an undefined throw (it fails to settle or leaves the map's domain): edge1, r1, kind null
            {
                "r": float(r),
                "edge1": int(e) if v else None,
                "r1": float(r1) if v else None,
                "kind": str(k) if v else None,
            }
            for r, e, r1, k, v in zip(rs, res.edge1, res.r1_m, res.kind, res.valid, strict=True)
        ]
        edges.append(
            {
                "edge": i,
                "r_grasp": er.r_grasp,
                "r_flip": er.r_flip,
                "r_max": er.r_max,
                "r_min": er.r_min,
                "samples": samples,
            }
        )
    payload = {"part": part.name, "h": s.h, "theta_dot": s.theta_dot, "g": s.g, "mu": s.mu, "edges": edges}
    if plot is not None:
        from feedsim.throw.plots import plot_map

        plot_map(part, s, payload, plot)
        payload["plot"] = str(plot)

    def text(p: dict[str, Any]) -> str:
        lines = [f"part {p['part']}"]
        for e in p["edges"]:
            n_jog = sum(1 for q in e["samples"] if q["kind"] == "jog")
            n_bad = sum(1 for q in e["samples"] if q["kind"] is None)
            head = f"edge {e['edge']}: R_grasp {e['r_grasp']:.4f} m, R_min {e['r_min']:.4f} m, "
            if e["r_flip"] is None or not math.isfinite(e["r_flip"]):
                head += (
                    f"no flip at this release rate (none up to R = {FLIP_SEARCH_MAX_M:g} m), so no R_max; "
                    f"samples up to 2 R_min"
                )
            else:
                head += f"R_flip {e['r_flip']:.4f} m, R_max {e['r_max']:.4f} m"
            tail = f"; {n_jog}/{len(e['samples'])} samples jog"
            if n_bad:
                tail += f", {n_bad} undefined (the map finds no settled landing)"
            lines.append(head + tail)
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


def _json_safe(x: Any) -> Any:
    """numpy scalars and tuples in a search record as plain JSON values."""
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items() if k != "prefix"}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if hasattr(x, "item"):
        return x.item()
    return x


def cmd_design(args: argparse.Namespace) -> int:
    import numpy as np

    from feedsim.throw.design import DEFAULT_H_RANGE_M, DEFAULT_THETA_DOT_RANGE, design_throw, search_schedule
    from feedsim.throw.throwmap import DEFAULT_MU, PAPER_G, ThrowSettings

    g = PAPER_G if args.g is None else args.g
    mu = DEFAULT_MU if args.mu is None else args.mu
    ThrowSettings(g=g, mu=mu).check()
    td_range = args.theta_dot_range or DEFAULT_THETA_DOT_RANGE
    h_range = args.h_range or DEFAULT_H_RANGE_M
    if td_range[0] <= 0:
        raise InputError(f"--theta-dot-range: rates must be > 0 rad/s, got {td_range[0]}")
    _count("--sim-states", args.sim_states, 1, 1000)
    plot = _check_plot(args.plot)
    part = _part(args.part)
    part.check_edge(args.edge)
    result = design_throw(part, args.edge, theta_dot_range=td_range, h_range=h_range, g=g, mu=mu)
    payload = result.as_payload()
    sched = None
    if result.theta_dot is not None:
        payload["kind"] = "fixed"
        h, rates = result.h, np.full(int(result.throws), result.theta_dot)
    else:
        sched, attempts = search_schedule(part, args.edge, theta_dot_range=td_range, h_range=h_range, g=g, mu=mu)
        payload["schedule_search"] = [_json_safe(a) for a in attempts]
        if sched is None:
            payload["kind"] = "none"
            rank = {"verification": 4, "belief_search": 3, "funnel": 2, "flip_order": 1}
            last = max(attempts, key=lambda a: rank.get(a.get("stage"), 0), default={})  # the furthest attempt
            payload["reason"] += (
                "; no rate schedule found in the bounds brings every state of the grid "
                f"to edge {args.edge} either (furthest attempt: {last.get('stage')}: {last.get('why')})"
            )
            two = [a["two_band"] for a in attempts if "two_band" in a]
            if two:
                tb = max(two, key=lambda t: t["ratio"] - t["r_flip_ratio_min"])  # the closest to merging
                payload["obstruction"] = tb
                x, hub = tb["other_edge"], tb["hub_edge"]
                payload["reason"] += (
                    f"; every greedy funnel that gets to two edges stalls with edge {x}'s states behind edge "
                    f"{hub}'s: for them to flip while edge {hub} jogs, min R_{x} / max R_{hub} must reach "
                    f"R_flip^{x} / R_flip^{hub} = {tb['r_flip_ratio_min']:.3f}-{tb['r_flip_ratio_max']:.3f} at the "
                    f"funnel's rates; at best it is {tb['ratio']:.3f} ({len(two)} attempts)"
                )
            h, rates = None, None
        else:
            payload["kind"] = "rate_schedule"
            payload["reason"] += (
                f"; a release-rate schedule does: every initial state rests on edge {args.edge} "
                f"after {sched.throws} throws (see schedule)"
            )
            payload["h"] = sched.schedule.h
            payload["throws"] = sched.throws
            payload["converged_fraction"] = sched.converged_fraction
            payload["schedule"] = sched.as_payload()
            h, rates = sched.schedule.h, sched.schedule.rates()
    payload["sim_success_rate"] = None
    payload["sim"] = None
    sim_arrays = None
    if args.sim and rates is not None:
        from feedsim.throw.plant import confirm_design

        sim = confirm_design(part, args.edge, h, rates, n_states=args.sim_states, seed=args.sim_seed, mu=mu, g=g)
        sim_arrays = sim.pop("_arrays")
        payload["sim"] = sim
        payload["sim_success_rate"] = sim["success_rate"]
    if plot is not None:
        from feedsim.throw.plots import plot_design

        plot_design(part, args.edge, result, h, rates, plot, g=g, mu=mu, sim=sim_arrays)
        payload["plot"] = str(plot)

    def text(p: dict[str, Any]) -> str:
        head = f"part {p['part']}, edge {p['edge']}: "
        if p["kind"] == "none":
            lines = [head + f"no design in the bounds ({p['reason']})", "schedule attempts:"]
            for a in p.get("schedule_search", []):
                td = a.get("gather_theta_dot")
                where = f"h {a['h']:.4f} m" if "h" in a else ""
                if td is not None:
                    where += f", gather {td:.3f} rad/s, slow {a['slow_theta_dot']:.3f} rad/s"
                lines.append(f"  {where}: stopped at {a.get('stage')}: {a.get('why')}")
        elif p["kind"] == "fixed":
            lines = [
                head + f"fixed setting theta_dot {p['theta_dot']:.4f} rad/s, h {p['h']:.5f} m: every initial "
                f"state rests on edge {p['edge']} after {p['throws']} throws "
                f"({100 * p['converged_fraction']:.0f} % of the grid)"
            ]
        else:
            sc = p["schedule"]
            lines = [
                head + "no fixed (theta_dot, h) works (every limit set also visits other edges); "
                f"a release-rate schedule at h {sc['h']:.4f} m ends every initial state on edge {p['edge']} "
                f"after {sc['throws']} throws ({100 * sc['converged_fraction']:.0f} % of the verification grid, "
                f"{100 * sc['robust_fraction']:.0f} % with +-{1000 * sc['noise_m']:.1f} mm landing errors; "
                f"funnel rates may be off by {100 * sc['rate_margin']:.2f} %):"
            ]
            for ph in sc["phases"]:
                if ph["throws"] == 1:
                    w = ph["window"]
                    lines.append(
                        f"  {ph['purpose']}: 1 throw at {ph['theta_dot_start']:.4f} rad/s "
                        f"(works from {w[0]:.4f} to {w[1]:.4f})"
                    )
                elif ph["theta_dot_start"] == ph["theta_dot_end"]:
                    lines.append(f"  {ph['purpose']}: {ph['throws']} throws at {ph['theta_dot_start']:.4f} rad/s")
                else:
                    lines.append(
                        f"  {ph['purpose']}: {ph['throws']} throws, rate falling linearly from "
                        f"{ph['theta_dot_start']:.4f} to {ph['theta_dot_end']:.4f} rad/s"
                    )
        if p["sim"] is not None:
            s = p["sim"]
            lines.append(
                f"MuJoCo: {round(s['success_rate'] * s['states'])}/{s['states']} random initial states rest on "
                f"edge {p['edge']} after {s['throws']} throws (map: {round(s['predicted_success_rate'] * s['states'])}"
                f"/{s['states']}); ended on {s['ended_on']}; same landing edge in "
                f"{100 * s['same_edge_fraction']:.2f} % of the throws"
            )
            for d in s["disagreements"]:
                f = d["first_disagreeing_throw"]
                where = (
                    "no throw disagreed with the map"
                    if f is None
                    else f"first disagreement at throw {f['throw']} from ({f['edge']}, {f['r']:.4f} m) at "
                    f"{f['theta_dot']:.4f} rad/s: MuJoCo {f['sim']}, map {f['pred']}"
                )
                lines.append(
                    f"  state {d['state']} ({d['edge0']}, {d['r0']:.4f} m) ended on {d['sim_final_edge']} "
                    f"(map: {d['pred_final_edge']}): {where}"
                )
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0
