"""``feedsim vtrap`` (V-trap design and check for 3-D parts) and ``feedsim bowl`` (conveying).

Conventions (``docs/cli.md``, section "Vibratory bowl feeder"): track frame with the wall on the x
axis, floor 0 <= y <= width, parts travel +x; trap apex (x0, 0), left edge along
(-cos alpha, sin alpha), right edge along (-cos beta, sin beta), 0 < alpha < beta < pi, radians.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from feedsim.cli import OneLineParser
from feedsim.cli.args import finite, integer, non_negative, numbers, pair, parse, positive, positive_int, real
from feedsim.cli.output import add_json_flag, emit
from feedsim.errors import InputError

MAX_ALPHA_STEP_RAD = math.radians(0.5)  # the contract: solutions sampled at least every 0.5 degrees
# largest --jump / --slide: a hop of a metre per cycle is beyond any bowl track (bowl convey's own limit,
# 50 g at 30 Hz, hops 0.16 m; the bowl's trap drive 0.5-4 mm)
MAX_HOP_M = 1.0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``feedsim vtrap {design,check}`` and ``feedsim bowl convey``."""
    vt = subparsers.add_parser("vtrap", help="V-traps for 3-D parts on a vibratory bowl track")
    subs = vt.add_subparsers(dest="vtrap_command", metavar="SUBCOMMAND", parser_class=OneLineParser)
    subs.required = True

    p = subs.add_parser(
        "design",
        help="every stable track pose and the V-traps (alpha, beta) that feed exactly one of them",
        description="Track poses of a polyhedral part and the solution set Sigma of V-traps that reject "
        "every pose but one (Goemans & van der Stappen), solved on an alpha grid and proven between "
        "its samples as alpha-intervals with a stated bound; optionally with hopping "
        "parts (--jump, --slide: section 4).",
    )
    p.add_argument("part", metavar="PART", help="built-in 3-D part name or a .stl/.obj/.ply file (metres)")
    _common(p)
    p.add_argument("--alpha-range", default=None, metavar="A0,A1", help="allowed alpha, radians (default 20-160 deg)")
    p.add_argument("--beta-range", default=None, metavar="B0,B1", help="allowed beta, radians (default 20-175 deg)")
    p.add_argument(
        "--alpha-step", default=None, metavar="RAD", help="alpha sample spacing, radians, <= 0.5 deg (default 0.25 deg)"
    )
    p.add_argument("--jump", default=None, metavar="DJ", help="effective jump distance d_j of a hopping part, m")
    p.add_argument("--slide", default=None, metavar="DS", help="slide distance d_s after landing, m (default 0)")
    import importlib.util

    if importlib.util.find_spec("mujoco") is not None:
        p.add_argument(
            "--sim-hop",
            action="store_true",
            help="measure every pose's d_j, d_s in MuJoCo at the trap drive and add a hop-aware robust trap",
        )
    p.add_argument(
        "--dynamic-alphas",
        default="18",
        metavar="N",
        help="alphas of Sigma scored by the dynamic topple criterion for dynamic_trap (0: skip; default 18)",
    )
    p.add_argument(
        "--fed-wall-gap",
        default=None,
        metavar="M",
        help="dynamic_trap: the fed pose must still pass this far off the wall, m (default 0.0005)",
    )
    p.add_argument(
        "--fed-yaw",
        default=None,
        metavar="RAD",
        help="dynamic_trap: ... and turned by +-RAD about its wall contact (default 1 deg = 0.01745)",
    )
    p.add_argument(
        "--fed-margin",
        default=None,
        metavar="M",
        help="dynamic_trap: keep the fed pose's centre of mass at least M inside its support, m (default 0)",
    )
    p.add_argument("--plot", default=None, type=Path, metavar="FIG.png", help="write the trap-space figure (Fig. 6)")
    p.add_argument(
        "--poses-plot",
        default=None,
        type=Path,
        metavar="FIG.png",
        help="write each fed pose over its best trap (the recommended trap's criterion on that pose's cells) "
        "and the poses no trap feeds over the recommended trap",
    )
    add_json_flag(p)
    p.set_defaults(func=cmd_design)

    p = subs.add_parser(
        "check",
        help="which stable poses pass the V-trap T(alpha, beta)",
        description="For every stable track pose: does T(alpha, beta) pass it (every placement safe), and "
        "where (apex positions x0) it is unsafe.  --sim also runs the MuJoCo straight-track rollouts.",
    )
    p.add_argument("part", metavar="PART", help="built-in 3-D part name or a .stl/.obj/.ply file (metres)")
    p.add_argument("--alpha", required=True, metavar="A", help="left edge angle, radians")
    p.add_argument("--beta", required=True, metavar="B", help="right edge angle, radians (alpha < beta < pi)")
    _common(p)
    _register_sim_flags(p)
    add_json_flag(p)
    p.set_defaults(func=cmd_check)

    _register_bowl(subparsers)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--width", default=None, metavar="W", help="track width, m (default: the bowl model's)")
    p.add_argument("--com", default=None, metavar="X,Y,Z", help="centre of mass in the part frame, m")
    p.add_argument(
        "--tilt", default=None, metavar="RAD", help="track tilt towards the wall, rad (default: the bowl model's 1 deg)"
    )
    p.add_argument(
        "--accel-g",
        default=None,
        metavar="A",
        help="trap drive amplitude along the vibration line, g (default 2.5: the straight track's trap drive)",
    )
    p.add_argument("--freq", default=None, metavar="HZ", help="trap drive frequency, Hz (default 20)")


def _register_sim_flags(p: argparse.ArgumentParser) -> None:
    import importlib.util

    if importlib.util.find_spec("mujoco") is None:  # the MuJoCo side
        return
    p.add_argument("--sim", action="store_true", help="also cross the trap in MuJoCo from every pose (feedsim sweep)")
    p.add_argument("--runs", default=None, metavar="N", help="--sim: seeded runs per pose (default 3)")
    p.add_argument("--workers", default=None, metavar="N", help="--sim: sweep worker processes (default 1)")
    p.add_argument(
        "--out", default=None, type=Path, metavar="RESULTS.parquet", help="--sim: keep the sweep's results table here"
    )


def _register_bowl(subparsers: argparse._SubParsersAction) -> None:
    import importlib.util

    bowl = subparsers.add_parser("bowl", help="vibratory bowl feeder: conveying on the vibrating track")
    subs = bowl.add_subparsers(dest="bowl_command", metavar="SUBCOMMAND", parser_class=OneLineParser)
    subs.required = True
    p = subs.add_parser(
        "convey",
        help="motion form, mean speed, jump and slide distances of a part on the vibrating track",
        description="Point part on a straight track vibrating along an inclined line (Boothroyd's "
        "sliding/hopping analysis): the closed-form regime boundaries and the periodic steady state.",
    )
    p.add_argument(
        "--accel-g", required=True, metavar="A", help="track acceleration amplitude along the vibration line, g"
    )
    p.add_argument("--freq", required=True, metavar="HZ", help="vibration frequency, Hz")
    p.add_argument("--angle-deg", required=True, metavar="PSI", help="vibration line angle above the track, degrees")
    p.add_argument("--slope-deg", required=True, metavar="THETA", help="track incline, degrees (positive: climbing)")
    p.add_argument("--mu", required=True, metavar="MU", help="Coulomb friction coefficient (static = kinetic)")
    if importlib.util.find_spec("mujoco") is not None:
        p.add_argument("--sim", action="store_true", help="also measure it on the MuJoCo straight track")
    add_json_flag(p)
    p.set_defaults(func=cmd_convey)
    if importlib.util.find_spec("mujoco") is None:
        return
    p = subs.add_parser(
        "convey-study",
        help="conveying theory against MuJoCo over 14 drive settings; measured d_j, d_s in the hopping model",
        description="Runs the straight-track MuJoCo model over 14 drive settings (30 Hz amplitude sweep, a "
        "sloped track, 60 Hz), compares speed, motion form, d_j and d_s with the point-mass theory, plots speed "
        "against amplitude, and feeds the measured d_j, d_s of the hopping settings to the hopping model for "
        "PART's designed trap at --alpha.",
    )
    p.add_argument("--out", required=True, type=Path, metavar="FIG.png", help="speed and d_j against amplitude")
    p.add_argument("--part", default="l-block", metavar="PART", help="part whose trap is checked for hopping")
    p.add_argument("--alpha", default="1.0", metavar="A", help="alpha of the designed trap, radians (default 1.0)")
    add_json_flag(p)
    p.set_defaults(func=cmd_convey_study)


def parse_drive(args: argparse.Namespace) -> tuple[float, float, float, float, float]:
    """Validated (accel_g, freq_hz, angle_rad, slope_rad, mu) of ``bowl convey``."""
    a = parse("--accel-g", args.accel_g, non_negative())
    if a > 50:
        raise InputError(f"--accel-g: {a:g} g is beyond any vibratory feeder (expected <= 50)")
    f = parse("--freq", args.freq, positive())
    if not 1.0 <= f <= 1000.0:
        raise InputError(f"--freq: expected 1..1000 Hz, got {f:g}")
    psi = parse("--angle-deg", args.angle_deg, finite())
    if not 0.0 <= psi < 90.0:
        raise InputError(f"--angle-deg: expected 0 <= PSI < 90 degrees, got {psi:g}")
    th = parse("--slope-deg", args.slope_deg, finite())
    if not -45.0 < th < 45.0:
        raise InputError(f"--slope-deg: expected -45 < THETA < 45 degrees, got {th:g}")
    mu = parse("--mu", args.mu, non_negative())
    if mu > 5:
        raise InputError(f"--mu: {mu:g} is not a Coulomb coefficient of a part on steel (expected <= 5)")
    return a, f, math.radians(psi), math.radians(th), mu


SIM_FIELDS = (
    "speed_m_s",
    "jump_m",
    "slide_m",
    "motion",
    "valid",
    "reason",
    "notes",
    "flight_fraction",
    "accel_g_measured",
    "speed_stderr_m_s",
    "steady",
    "max_tilt_rad",
    "timestep_s",
    "steps_per_period",
    "contact_timeconst_s",
    "cycles",
    "measure_cycles",
    "track_length_m",
)  # bowl convey --sim's "sim" object (docs/cli.md)


def cmd_convey(args: argparse.Namespace) -> int:
    from feedsim.bowl import conveying

    a, f, psi, th, mu = parse_drive(args)
    r = conveying.steady_state(a, f, psi, th, mu)
    t = conveying.thresholds_g(psi, th, mu)

    def num(x) -> float | None:  # NaN (no steady state) -> null
        return float(x) if np.isfinite(x) else None

    motion = str(r.motion)
    note = None
    if motion == "runaway":
        down = "back down the track (-x)" if th > 0 else "down the slope (+x, the track's direction)"
        note = (
            f"no steady speed: the slope ({math.degrees(abs(th)):.2f} deg) is steeper than the friction angle "
            f"atan(mu) = {math.degrees(math.atan(mu)):.2f} deg, so the part slides away {down} whatever the drive"
        )
    elif motion == "free":
        note = "no conveying: mu = 0 gives no tangential force, the part keeps its own speed whatever the drive"
    elif not bool(r.converged):
        note = f"the steady state did not converge in {80 * r.window_cycles} periods: the speed is the last window's"
    payload: dict[str, Any] = {
        "motion": motion,
        "form": str(r.form),
        "speed_m_s": num(r.speed_m_s),
        "jump_m": num(r.jump_m),
        "slide_m": num(r.slide_m),
        "flight_fraction": num(r.flight_fraction),
        "thresholds_g": {k: float(v) for k, v in t.items()},
        "converged": bool(r.converged),
        "window_cycles": int(r.window_cycles),
        "note": note,
        "sim": None,
    }
    if getattr(args, "sim", False):
        from feedsim.bowl import convey_sim

        # drives the straight segment cannot measure raise convey_sim.ConveyRefused (an InputError):
        # "error: <why>", exit 2
        m = convey_sim.measure_conveying([(a, f, psi, th, mu)])[0]
        payload["sim"] = {k: m[k] for k in SIM_FIELDS}

    def text(p: dict[str, Any]) -> str:
        if p["speed_m_s"] is None:
            lines = [f"motion {p['motion']}: {p['note']}"]
        else:
            lines = [
                f"motion {p['motion']} ({p['form']}): {p['speed_m_s'] * 1e3:.2f} mm/s up the track, "
                f"jump {p['jump_m'] * 1e3:.3f} mm, slide {p['slide_m'] * 1e3:.3f} mm, "
                f"{100 * p['flight_fraction']:.1f} % of the time in flight"
            ]
            if p["note"]:
                lines.append(p["note"])
        lines.append("thresholds (g): " + ", ".join(f"{k} {v:.3f}" for k, v in p["thresholds_g"].items()))
        if p["sim"] and not p["sim"]["valid"]:
            lines.append(f"MuJoCo: no valid measurement: {p['sim']['reason']}")
        elif p["sim"]:
            sim = p["sim"]
            lines.append(
                f"MuJoCo: {sim['motion']}, {sim['speed_m_s'] * 1e3:.2f} +- {sim['speed_stderr_m_s'] * 1e3:.2f} mm/s, "
                f"jump {sim['jump_m'] * 1e3:.3f} mm ({sim['steps_per_period']} steps per period, "
                f"{sim['track_length_m']:.2f} m track)"
            )
            lines.extend(f"MuJoCo: {n}" for n in sim["notes"])
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


# -- argument parsing -----------------------------------------------------------------------------------
def parse_pair(flag: str, text: str | None, default: tuple[float, float]) -> tuple[float, float]:
    """``A,B`` -> (A, B) with 0 < A < B < pi (radians)."""
    if text is None:
        return default
    return parse(flag, text, pair(0.0, math.pi, lo_open=True, hi_open=True, unit="rad"))


def parse_com(text: str | None) -> np.ndarray | None:
    """``X,Y,Z`` -> (3,) array (metres), or None."""
    if text is None:
        return None
    return np.array(parse("--com", text, numbers(3, "X,Y,Z")))


def parse_tilt(text: str | None) -> float:
    """``--tilt``: 0 <= tilt <= 0.2 rad (default the bowl track's)."""
    from feedsim.bowl.track import TRACK

    if text is None:
        return TRACK.tilt_rad
    return parse("--tilt", text, non_negative(0.2, unit="rad"))


def parse_trap_drive(args: argparse.Namespace) -> tuple[float, float, float]:
    """``--accel-g``, ``--freq`` of ``vtrap design/check``: the trap drive (accel_g, freq_hz, angle_rad).

    Defaults: the straight track's trap drive (2.5 g, 20 Hz, 20 degrees); the angle is fixed.  Bounds
    as the ``bowl-trap`` scenario's: 0.1 <= A <= 10 g, 5 <= HZ <= 200 Hz.
    """
    from feedsim.bowl.hopping import TRAP_DRIVE

    a = TRAP_DRIVE[0] if args.accel_g is None else parse("--accel-g", args.accel_g, real(0.1, 10.0, unit="g"))
    f = TRAP_DRIVE[1] if args.freq is None else parse("--freq", args.freq, real(5.0, 200.0, unit="Hz"))
    return float(a), float(f), TRAP_DRIVE[2]


def parse_width(text: str | None) -> float:
    from feedsim.bowl.track import DEFAULT_WIDTH_M

    if text is None:
        return DEFAULT_WIDTH_M
    w = parse("--width", text, positive())
    if w > 10.0:
        raise InputError(f"--width: {w:g} m is not a bowl track (expected <= 10 m)")
    return w


def load_poses(spec: str, com_text: str | None):
    from feedsim.bowl.poses import track_poses
    from feedsim.parts3d.library import load_part3d

    part = load_part3d(spec, com=parse_com(com_text))
    poses = track_poses(part)
    if not poses:
        raise InputError(f"part {spec!r}: no stable track pose (no hull face supports the centre of mass)")
    return part, poses


# -- design -----------------------------------------------------------------------------------------------
def cmd_design(args: argparse.Namespace) -> int:
    from feedsim.bowl import hopping, traps

    width = parse_width(args.width)
    tilt = parse_tilt(args.tilt)
    ar = parse_pair("--alpha-range", args.alpha_range, traps.DESIGN_ALPHA_RANGE_RAD)
    br = parse_pair("--beta-range", args.beta_range, traps.DESIGN_BETA_RANGE_RAD)
    if ar[0] < traps.MIN_ALPHA_RAD:
        raise InputError(
            f"--alpha-range: must start at >= {traps.MIN_ALPHA_RAD:g} rad (an unsafe stretch grows as 1/tan(alpha); "
            f"the bowl-trap scenario's bound), got {ar[0]:g}"
        )
    step = math.radians(0.25) if args.alpha_step is None else parse("--alpha-step", args.alpha_step, positive())
    if step > MAX_ALPHA_STEP_RAD + 1e-15:
        raise InputError(f"--alpha-step: must be <= 0.5 deg ({MAX_ALPHA_STEP_RAD:.6f} rad), got {step:g}")
    if step < 1e-5:
        raise InputError(f"--alpha-step: must be >= 1e-5 rad, got {step:g}")
    jump = None if args.jump is None else parse("--jump", args.jump, non_negative(MAX_HOP_M, unit="m"))
    slide = 0.0 if args.slide is None else parse("--slide", args.slide, non_negative(MAX_HOP_M, unit="m"))
    if args.slide is not None and jump is None:
        raise InputError("--slide: needs --jump (the hopping model uses both)")
    from feedsim.outputs import check_writable

    n_dyn = parse("--dynamic-alphas", args.dynamic_alphas, integer(0, 200))  # 0: skip
    drive = parse_trap_drive(args)
    # dynamic_trap's options, the same for the design, the hop trap and the poses figure
    dyn_opts = {
        "tilt": tilt,
        "drive": drive,
        "wall_gap": hopping.FED_WALL_GAP_M
        if args.fed_wall_gap is None
        else parse("--fed-wall-gap", args.fed_wall_gap, non_negative(0.01, unit="m")),
        "yaw": hopping.FED_YAW_RAD
        if args.fed_yaw is None
        else parse("--fed-yaw", args.fed_yaw, non_negative(0.2, unit="rad")),
        "fed_margin": 0.0
        if args.fed_margin is None
        else parse("--fed-margin", args.fed_margin, non_negative(0.1, unit="m")),
    }
    for flag, out in (("--plot", args.plot), ("--poses-plot", args.poses_plot)):
        if out is not None:
            check_writable(out, what=flag, suffixes=(".png",))
    part, poses = load_poses(args.part, args.com)
    d = traps.design(poses, width, ar, br, alpha_step_rad=step, all_curves=args.plot is not None)
    sols = [{"pose": s.pose, "alpha": s.alpha, "beta_min": s.beta_min, "beta_max": s.beta_max} for s in d.solutions]
    payload: dict[str, Any] = {
        "part": part.name,
        "width": width,
        "poses": [{**p.describe(), "on_track": pr.on_track} for p, pr in zip(poses, d.preps, strict=True)],
        "solutions": sols,
        "fed_poses": sorted({s.pose for s in d.solutions}),
        "alpha_range": list(ar),
        "beta_range": list(br),
        "alpha_step_rad": float(d.alphas[1] - d.alphas[0]) if len(d.alphas) > 1 else 0.0,
        "beta_tolerance_rad": traps.BETA_TOL_RAD,
        "exactness": "critical betas exact to beta_tolerance_rad at every solved alpha (event sweep over "
        "placements, bisection on beta); between solved alphas every F_i^c lies between its neighbours' "
        "values (non-decreasing in alpha), so sigma.cells are proven alpha-intervals whose ends are "
        "located to alpha_error_*_rad and Sigma's beta ends are known to sigma.beta_bracket_rad (except across "
        "the located sigma.jumps)",
        "sigma": _sigma_json(d.sigma),
        "translated_poses": [tp.as_dict() for tp in traps.translated_pairs(d.preps)],
        "hopping": None,
        "robust_trap": None,
    }
    robust = hopping.most_robust(d)
    if robust is not None:
        rs, rc = robust
        payload["robust_trap"] = {
            "pose": rs.pose,
            "alpha": rs.alpha,
            "beta": rc.beta,
            "min_unsafe_stretch_m": min(rc.longest_unsafe_m.values(), default=None),
            "unsafe_stretch_m": {str(k): v for k, v in rc.longest_unsafe_m.items()},
        }
    payload["dynamic_trap"] = None
    if n_dyn:
        payload["dynamic_trap"] = _dynamic_trap(d, part, n_dyn, **dyn_opts)
        _mark_translated(payload["dynamic_trap"], payload["translated_poses"])
    if getattr(args, "sim_hop", False):
        from feedsim.bowl import plant as bplant

        sim_drive = bplant.Drive(*drive)
        meas = bplant.measure_hop_distances(part, poses, drive=sim_drive)
        dj = {pid: m["jump_eff_m"] for pid, m in meas.items()}
        ds = {pid: m["slide_eff_m"] for pid, m in meas.items()}
        hop = hopping.most_robust(d, jump_m=dj, slide_m=ds)
        payload["hop_trap"] = {
            "drive": {"accel_g": sim_drive.accel_g, "freq_hz": sim_drive.freq_hz, "angle_rad": sim_drive.angle_rad},
            "measured": {
                str(pid): {k: m[k] for k in ("motion", "advance_m", "forward_m", "jump_m", "slide_m", "jump_eff_m")}
                for pid, m in meas.items()
            },
            "trap": None,
        }
        if hop is not None:
            hs, hc = hop
            payload["hop_trap"]["trap"] = {
                "pose": hs.pose,
                "alpha": hs.alpha,
                "beta": hc.beta,
                "min_margin_m": min((v - dj.get(k, 0.0) for k, v in hc.longest_unsafe_m.items()), default=None),
                "unsafe_stretch_m": {str(k): v for k, v in hc.longest_unsafe_m.items()},
            }
        if n_dyn:
            speeds = {pid: max(m["speed_m_s"], 1e-6) for pid, m in meas.items()}
            payload["hop_trap"]["dynamic_trap"] = _dynamic_trap(
                d, part, n_dyn, speed=speeds, jump=dj, slide=ds, **dyn_opts
            )
            _mark_translated(payload["hop_trap"]["dynamic_trap"], payload["translated_poses"])
    if jump is not None:
        jsols = hopping.jump_valid_set(d, jump, slide)
        jv = [j.as_dict() for j in jsols]
        payload["hopping"] = {
            "jump_m": jump,
            "slide_m": slide,
            "solutions_quasi_static": sols,
            "jump_valid_alphas": [j["alpha"] for j in jv],
            "beta_min_tolerance_rad": max((j.beta_tolerance_rad for j in jsols), default=0.0),
        }
        payload["solutions"] = jv
        payload["fed_poses"] = sorted({j["pose"] for j in jv})
    if args.plot is not None:
        from feedsim.bowl.plots import plot_trap_space

        dt = payload.get("dynamic_trap")
        marks = {} if not dt else {f"dynamic_trap (reliable: {dt['reliable']})": (dt["alpha"], dt["beta"])}
        title = f"{part.name}: critical trap functions and Sigma (width {width * 1e3:.0f} mm)"
        plot_trap_space(d, args.plot, title, marks)
        payload["plot"] = str(args.plot)
    if args.poses_plot is not None:
        from feedsim.bowl.plots import plot_poses_over_traps

        rec, name = payload.get("dynamic_trap"), "dynamic_trap"  # the recommended trap, as the text says
        if not rec:
            rec, name = payload.get("robust_trap"), "robust_trap"
        if rec:
            trap = (rec["pose"], rec["alpha"], rec["beta"], f"recommended trap ({name})")

            def choose(dd):  # the recommendation's own criterion, on one fed pose's cells
                return _dynamic_trap(dd, part, n_dyn, **dyn_opts)

            plot_poses_over_traps(
                d, args.poses_plot, f"{part.name}: each pose over its best trap", trap,
                choose=choose if name == "dynamic_trap" else None, criterion=name, trap_info=rec,
            )  # fmt: skip
        else:
            why = "each fed pose over its best trap (no recommended trap)" if d.solutions else "no trap feeds one pose"
            plot_poses_over_traps(d, args.poses_plot, f"{part.name}: {why}")
        payload["poses_plot"] = str(args.poses_plot)

    def text(p: dict[str, Any]) -> str:
        lines = [f"{p['part']}: {len(p['poses'])} stable track poses, width {p['width'] * 1e3:.1f} mm"]
        if not p["solutions"]:
            lines.append("no V-trap feeds this part" + (" with hopping" if p["hopping"] else ""))
        sg = p.get("sigma")
        if sg is not None and not p["hopping"]:
            for c in sg["cells"]:
                lines.append(
                    f"pose {c['pose']}: fed for every alpha in {c['alpha_from']:.6f}..{c['alpha_to']:.6f} rad "
                    f"({math.degrees(c['alpha_from']):.3f}..{math.degrees(c['alpha_to']):.3f} deg)"
                )
            err = max([max(c["alpha_error_from_rad"], c["alpha_error_to_rad"]) for c in sg["cells"]], default=0.0)
            und = sum(b - a for a, b in sg["undecided"])
            lines.append(
                f"bound: cell ends exact to {err:.1e} rad of alpha ({len(sg['undecided'])} undecided strips, "
                f"{und:.1e} rad in all); between solved alphas Sigma's beta ends known to "
                f"{sg['beta_bracket_rad']:.1e} rad, at solved alphas to {p['beta_tolerance_rad']:.0e} rad"
                + (
                    f"; {len(sg['jumps'])} jumps of a curve located to {sg['alpha_tolerance_rad']:.0e} rad of alpha"
                    if sg["jumps"]
                    else ""
                )
            )
        else:
            for pose in p["fed_poses"]:
                rows = [s for s in p["solutions"] if s["pose"] == pose]
                a = np.rad2deg([r["alpha"] for r in rows])
                lines.append(f"pose {pose}: fed for {len(rows)} sampled alphas in {a.min():.2f}..{a.max():.2f} deg")
        for tp in p.get("translated_poses") or []:
            i, j = tp["poses"]
            lines.append(
                f"poses {i} and {j}: the same floor features shifted {abs(tp['offset_m']) * 1e3:.3f} mm along the "
                f"track (seen from C): a trap that passes "
                + (" or ".join(f"pose {k}" for k in tp["bound_holds_when_fed"]) or "either (C off its floor)")
                + f" leaves the other at most {tp['overhang_bound_m'] * 1e3:.3f} mm outside its support"
            )
        rec = p.get("dynamic_trap")
        if rec:
            lines.append(
                f"recommended trap: T({rec['alpha']:.4f}, {rec['beta']:.4f}) rad feeds pose {rec['pose']} "
                f"(dynamic_trap; rejections {'all' if rec['reliable'] else 'not all'} reliable)"
            )
            for t in rec.get("translated_unreliable") or []:
                lines.append(
                    f"  pose {t['pose']} (unreliable, tip ratio {t['tip_ratio']:.2g}) is the fed pose shifted "
                    f"{abs(t['offset_m']) * 1e3:.3f} mm: no V-trap passing pose {rec['pose']} tips it over by more "
                    f"than {t['overhang_bound_m'] * 1e3:.3f} mm (here {t['overhang_m'] * 1e3:.3f} mm over a "
                    f"{t['stretch_m'] * 1e3:.3f} mm stretch; the fed pose's cap {rec['fed_wall_gap_m'] * 1e3:.2g} mm "
                    f"off the wall, turned {math.degrees(rec['fed_yaw_rad']):.2g} deg, takes the rest: a smaller "
                    "--fed-wall-gap/--fed-yaw trades the fed pose's margin for it, a slower --accel-g gives it time)"
                )
        elif p.get("robust_trap"):
            rec = p["robust_trap"]
            lines.append(
                f"recommended trap: T({rec['alpha']:.4f}, {rec['beta']:.4f}) rad feeds pose {rec['pose']} "
                "(robust_trap, quasi-static)"
            )
        ht = (p.get("hop_trap") or {}).get("trap")
        if p.get("hop_trap") is not None:
            if ht is None:
                lines.append("hop-aware trap (MuJoCo-measured d_j): none is jump-valid")
            else:
                lines.append(
                    f"hop-aware trap (MuJoCo-measured d_j): T({ht['alpha']:.4f}, {ht['beta']:.4f}) feeds pose "
                    f"{ht['pose']}, smallest stretch - d_j margin {ht['min_margin_m'] * 1e3:.2f} mm"
                )
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


def _mark_translated(rec: dict | None, pairs: list[dict]) -> None:
    """``dynamic_trap.translated_unreliable``: its unreliable rejected poses that are the fed pose shifted
    along the track (``translated_poses``), each with the proven bound on its overhang at any trap passing
    the fed pose and the overhang and stretch the trap leaves it."""
    if rec is None:
        return
    out = []
    for tp in pairs:
        if rec["pose"] not in tp["poses"] or rec["pose"] not in tp["bound_holds_when_fed"]:
            continue
        other = tp["poses"][1 - tp["poses"].index(rec["pose"])]
        if other not in rec["unreliable_poses"]:
            continue
        rj = rec["rejections"][str(other)]
        out.append(
            {
                "pose": other,
                "offset_m": tp["offset_m"],
                "overhang_bound_m": tp["overhang_bound_m"],
                "overhang_m": rj["overhang_m"],
                "stretch_m": rj["stretch_m"],
                "tip_ratio": rj["tip_ratio"],
            }
        )
    rec["translated_unreliable"] = out


def _sigma_json(s) -> dict | None:
    """``sigma``: the quasi-static Sigma as proven alpha-intervals (``traps.sigma_intervals``)."""
    if s is None:
        return None
    return {
        "cells": [
            {
                "pose": c.pose,
                "alpha_from": c.alpha_from,
                "alpha_to": c.alpha_to,
                "alpha_error_from_rad": c.alpha_error_from_rad,
                "alpha_error_to_rad": c.alpha_error_to_rad,
                "beta_common": None if c.beta_common is None else list(c.beta_common),
                "beta_bracket_rad": c.beta_bracket_rad,
            }
            for c in s.cells
        ],
        "undecided": [list(u) for u in s.undecided],
        "alpha_tolerance_rad": s.alpha_tol_rad,
        "beta_bracket_rad": s.beta_bracket_rad,
        "jumps": [{"alpha_from": a0, "alpha_to": a1, "beta_change_rad": h} for a0, a1, h in s.jumps],
        "refine_solves": s.solves,
    }


def _dynamic_trap(
    d,
    part,
    n_alphas: int,
    *,
    speed=None,
    jump=0.0,
    slide=0.0,
    tilt: float,
    drive: tuple[float, float, float] | None = None,
    wall_gap: float,
    yaw: float,
    fed_margin: float = 0.0,
) -> dict | None:
    """``dynamic_trap``: the trap of Sigma with the largest robustness margin (``hopping.robust_dynamic``)
    under ``drive`` ((accel_g, freq_hz, angle_rad); None: the straight track's trap drive), on the tilted
    track, the fed pose capped ``wall_gap`` m off the wall and turned +-``yaw`` rad and (``fed_margin`` > 0)
    its centre of mass kept that far inside its support; ``speed`` None: the conveying theory's at that drive."""
    from feedsim.bowl import conveying, hopping
    from feedsim.bowl.track import TRACK

    a_g, f_hz, ang = hopping.TRAP_DRIVE if drive is None else drive
    theory = float(conveying.steady_state(a_g, f_hz, ang, TRACK.slope_rad, TRACK.mu).speed_m_s)
    v = theory if speed is None else speed
    r = hopping.robust_dynamic(
        d,
        part,
        speed_m_s=v,
        drive=(a_g, f_hz, ang),
        wall_gap_m=wall_gap,
        yaw_rad=yaw,
        min_fed_stability_m=fed_margin,
        slope_rad=TRACK.slope_rad,
        tilt_rad=tilt,
        jump_m=jump,
        slide_m=slide,
        alphas=n_alphas,
    )
    if r is None:
        return None
    return {
        **r.as_dict(),
        "speed_m_s": v if speed is None else {str(k): x for k, x in sorted(v.items())},
        "drive": {"accel_g": a_g, "freq_hz": f_hz, "angle_rad": ang},
        "fed_wall_gap_m": wall_gap,
        "fed_yaw_rad": yaw,
        "fed_margin_m": fed_margin,
        "slope_rad": TRACK.slope_rad,
        "tilt_rad": tilt,
        "tip_angle_rad": hopping.TIP_ANGLE_RAD,
    }


def sim_counts(
    part_spec: str,
    n_poses: int,
    alpha: float,
    beta: float,
    *,
    runs: int,
    workers: int,
    out,
    tilt: float | None = None,
    drive: tuple[float, float] | None = None,
    width: float | None = None,
) -> dict:
    """``vtrap check --sim``: ``runs`` seeded ``bowl-trap`` crossings per pose through the sweep engine.

    ``tilt`` (rad), ``drive`` ((accel_g, freq_hz)) and ``width`` (m): the scenario's ``tilt_rad``,
    ``accel_g``/``freq_hz`` and ``width_m``; None keeps its default (the model's track, the trap drive).

    Returns per pose id the fate counts (passed, rejected, reoriented, stuck, errors) and the sweep's
    ``summary`` under key ``"sweep"``.
    """
    import tempfile

    from feedsim.validation import run_sweep
    from feedsim.validation.rows import decode

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(out) if out is not None else Path(tmp) / "vtrap-check.parquet"
        res = run_sweep(
            "bowl-trap",
            range(0, runs),
            out=path,
            sets={"part": part_spec, "alpha": repr(alpha), "beta": repr(beta)}
            | ({} if tilt is None else {"tilt_rad": repr(tilt)})
            | ({} if drive is None else {"accel_g": repr(float(drive[0])), "freq_hz": repr(float(drive[1]))})
            | ({} if width is None else {"width_m": repr(float(width))}),
            grid={"pose": [str(i) for i in range(n_poses)]},
            workers=workers,
            progress=False,
        )
    counts: dict[Any, Any] = {}
    for row in res.rows:
        pid = int(row["param.pose"])
        c = counts.setdefault(pid, {"runs": 0, "passed": 0, "rejected": 0, "reoriented": 0, "stuck": 0, "errors": 0})
        c["runs"] += 1
        if row.get("error") is not None:
            c["errors"] += 1
            continue
        fate = decode(row.get("check.fate.simulated"))
        c[fate] = c.get(fate, 0) + 1
        if fate in ("reoriented", "stuck"):  # the pose it stayed on the track in (-1: none; absent: older rows)
            final = row.get("metric.final_pose")
            key = "reoriented_into" if fate == "reoriented" else "stuck_in"
            into = c.setdefault(key, {})
            name = "unknown" if final is None else ("none" if int(final) < 0 else str(int(final)))
            into[name] = into.get(name, 0) + 1
    counts["sweep"] = {k: res.summary[k] for k in ("runs", "passed", "failed", "errors", "workers", "wall_time_s")}
    return counts


# -- check -----------------------------------------------------------------------------------------------
UNSAFE_KINDS = ("forward", "backward", "topple_a", "topple_b")  # docs/cli.md's order


def _unsafe_kinds(rows: list[dict], poses, width: float, alpha: float, beta: float) -> None:
    """Rewrite each ``unsafe`` interval's ``kind`` in place to one of :data:`UNSAFE_KINDS` and add ``kinds``.

    ``traps.check`` merges touching unsafe stretches of different kinds into one interval whose kind
    joins them ("backward+topple_b+forward").  ``kind`` becomes the kind at the interval's ``x0_to``
    end: the part travels +x, so the apex position x0 (C_i at x = 0) decreases as it meets the trap and
    that end is the placement that rejects first.  ``kinds``: every kind in the interval, each once, in
    :data:`UNSAFE_KINDS` order.
    """
    from feedsim.bowl import traps

    by_id = {p.id: p for p in poses}
    for r in rows:
        for u in r["unsafe"]:
            parts = u["kind"].split("+")
            u["kinds"] = [k for k in UNSAFE_KINDS if k in parts] or parts
            if len(set(parts)) == 1:
                u["kind"] = parts[0]
                continue
            a, b = u["x0_from"], u["x0_to"]
            state = traps.placement_state(traps.prepare(by_id[r["id"]], width), alpha, beta, b - 1e-6 * (b - a))
            u["kind"] = state if state in UNSAFE_KINDS else parts[-1]


def cmd_check(args: argparse.Namespace) -> int:
    from feedsim.bowl import traps

    width = parse_width(args.width)
    alpha = parse("--alpha", args.alpha, finite())
    beta = parse("--beta", args.beta, finite())
    tilt = parse_tilt(args.tilt)
    drive = parse_trap_drive(args)
    if not (0 < alpha < beta < math.pi):
        raise InputError(f"--alpha/--beta: need 0 < alpha < beta < pi (radians), got {alpha:g}, {beta:g}")
    if alpha < traps.MIN_ALPHA_RAD:
        raise InputError(
            f"--alpha: must be >= {traps.MIN_ALPHA_RAD:g} rad (an unsafe stretch grows as 1/tan(alpha); "
            f"the bowl-trap scenario's bound), got {alpha:g}"
        )
    sim = bool(getattr(args, "sim", False))
    for flag in ("runs", "workers", "out"):
        if not sim and getattr(args, flag, None) is not None:
            raise InputError(f"--{flag}: only with --sim (it sets the MuJoCo crossings)")
    runs = 0
    if sim:
        runs = parse("--runs", "3" if args.runs is None else args.runs, positive_int(200))
    workers = 1
    if sim:
        workers = parse("--workers", "1" if args.workers is None else args.workers, positive_int(64))
        if args.com is not None:
            raise InputError("--sim: the bowl-trap scenario takes the part's own centre of mass (drop --com)")
        if args.out is not None:
            from feedsim.outputs import check_writable

            check_writable(args.out, what="--out", suffixes=(".parquet",))
    part, poses = load_poses(args.part, args.com)
    rows = traps.check(poses, width, alpha, beta)
    _unsafe_kinds(rows, poses, width, alpha, beta)
    from feedsim.bowl.hopping import dynamic_check

    dyn = dynamic_check(part, poses, width, alpha, beta, tilt_rad=tilt, drive=drive)
    for r in rows:
        r.update(dyn[r["id"]])
    payload: dict[str, Any] = {
        "part": part.name,
        "alpha": alpha,
        "beta": beta,
        "width": width,
        "tilt_rad": tilt,
        "drive": {"accel_g": drive[0], "freq_hz": drive[1], "angle_rad": drive[2]},
        "poses": rows,
    }
    payload["fed_pose"] = (
        rows[[r["passes"] for r in rows].index(True)]["id"] if sum(r["passes"] for r in rows) == 1 else None
    )
    if sim:
        from feedsim.bowl.hopping import TRAP_DRIVE
        from feedsim.bowl.track import DEFAULT_WIDTH_M

        results = sim_counts(
            args.part,
            len(poses),
            alpha,
            beta,
            runs=runs,
            workers=workers,
            out=args.out,
            tilt=tilt,
            drive=None if drive == TRAP_DRIVE else drive[:2],
            width=None if abs(width - DEFAULT_WIDTH_M) <= 1e-12 else width,
        )
        payload["sweep"] = results.pop("sweep")
        for r in rows:
            r["sim"] = results.get(r["id"])

    def text(p: dict[str, Any]) -> str:
        lines = [f"{p['part']}: T(alpha={alpha:.4f}, beta={beta:.4f}) rad, width {width * 1e3:.1f} mm"]
        for r in p["poses"]:
            s = "passes" if r["passes"] else ("rejected" if r["on_track"] else "not stable on the track")
            extra = ""
            if r.get("tip_ratio") is not None and not r["passes"] and r["on_track"]:  # off the track: no tip
                extra += f"   tip ratio {r['tip_ratio']:.2f}" + ("" if r["rejection_reliable"] else " (unreliable)")
            if r.get("sim"):
                sm = r["sim"]
                extra += f"   sim: {sm['passed']}/{sm['runs']} passed, {sm['rejected']} rejected"
                if sm.get("reoriented"):
                    extra += f", {sm['reoriented']} stayed on the track reoriented"
                    into = sm.get("reoriented_into") or {}
                    if into:
                        extra += " (into " + ", ".join(f"pose {k}: {n}" for k, n in sorted(into.items())) + ")"
                if sm.get("stuck"):
                    extra += f", {sm['stuck']} stuck"
            lines.append(f"  pose {r['id']}: {s}{extra}")
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0


# -- convey-study -------------------------------------------------------------------------------------------
STUDY_PSI_RAD = math.radians(20.0)
STUDY_MU = 0.4
STUDY_GOAL_REL = 0.15  # issue 12 item 6: speed within 15 % where the theory's assumptions hold (no flight)


def study_settings() -> list[tuple[float, float, float, float, float]]:
    """The 14 drive settings of ``bowl convey-study``: (accel_g, freq_hz, angle_rad, slope_rad, mu)."""
    rows = [(a, 30.0, STUDY_PSI_RAD, 0.0, STUDY_MU) for a in (0.3, 0.6, 1.0, 1.5, 2.0, 2.5, 2.8, 3.2, 3.6, 4.5)]
    rows += [(a, 30.0, STUDY_PSI_RAD, math.radians(3.0), STUDY_MU) for a in (1.0, 2.0)]
    rows += [(a, 60.0, STUDY_PSI_RAD, 0.0, STUDY_MU) for a in (2.0, 3.5)]
    return rows


def cmd_convey_study(args: argparse.Namespace) -> int:
    from feedsim.bowl import convey_sim, conveying, hopping, traps
    from feedsim.bowl.plots import plot_conveying
    from feedsim.bowl.track import DEFAULT_WIDTH_M
    from feedsim.outputs import check_writable

    check_writable(args.out, suffixes=(".png",))
    alpha = parse("--alpha", args.alpha, real(0.0, math.pi, lo_open=True, hi_open=True, unit="rad"))
    _, poses = load_poses(args.part, None)
    design = traps.design(
        poses, DEFAULT_WIDTH_M, (alpha, alpha + 1e-6), traps.DESIGN_BETA_RANGE_RAD, alpha_step_rad=1e-6
    )
    sol = design.solutions[0] if design.solutions else None
    measured = convey_sim.measure_conveying(study_settings(), on_refused="mark")
    rows = []
    for m in measured:
        if not m["valid"] and m["speed_m_s"] is None:  # refused before running: no measurement at all
            rows.append(
                {
                    **{k: m[k] for k in ("accel_g", "freq_hz", "angle_rad", "slope_rad", "mu")},
                    "valid": False,
                    "reason": m["reason"],
                    "sim": None,
                    "theory": None,
                    "speed_error_rel": None,
                    "assumptions_hold": None,
                }
            )
            continue
        a_r, f, psi, th, mu = m["accel_g_measured"], m["freq_hz"], m["angle_rad"], m["slope_rad"], m["mu"]
        c = conveying.steady_state(a_r, f, psi, th, mu)
        s = conveying.steady_state(a_r, f, psi, th, mu, impact="smooth")
        v_c = float(c.speed_m_s)
        row = {
            **{k: m[k] for k in ("accel_g", "accel_g_measured", "freq_hz", "angle_rad", "slope_rad", "mu")},
            "valid": m["valid"],
            "reason": m["reason"],
            "sim": {
                k: m[k]
                for k in (
                    "motion",
                    "speed_m_s",
                    "jump_m",
                    "slide_m",
                    "flight_fraction",
                    "max_rise_m",
                    "speed_stderr_m_s",
                    "steady",
                    "max_tilt_rad",
                    "notes",
                )
            },
            "theory": {
                "motion": str(c.motion),
                "speed_m_s": v_c,
                "jump_m": float(c.jump_m),
                "slide_m": float(c.slide_m),
                "speed_smooth_landing_m_s": float(s.speed_m_s),
            },
            "speed_error_rel": (m["speed_m_s"] - v_c) / v_c if (abs(v_c) > 1e-6 and m["valid"]) else None,
            "assumptions_hold": str(c.motion) != "hop",
        }
        if sol is not None and m["valid"] and m["motion"] == "hop":
            for key, dj, ds in (
                ("hopping_sim", m["jump_m"], m["slide_m"]),
                ("hopping_theory", float(c.jump_m), float(c.slide_m)),
            ):
                chk = hopping.check_solution(design, sol, max(dj, 0.0), max(ds, 0.0))
                row[key] = {
                    "jump_m": dj,
                    "slide_m": ds,
                    "trap_still_feeds": chk.jump_valid,
                    "escapes": list(chk.escapes),
                }
        rows.append(row)
    ok = [r for r in rows if r["assumptions_hold"] and r["speed_error_rel"] is not None]
    held = [r for r in rows if r["assumptions_hold"]]
    within = [r for r in held if r["speed_error_rel"] is None or abs(r["speed_error_rel"]) <= STUDY_GOAL_REL]
    a_dense = np.linspace(0.05, 4.8, 90)
    cc = conveying.steady_state(a_dense, 30.0, STUDY_PSI_RAD, 0.0, STUDY_MU, steps_per_cycle=1000)
    cs = conveying.steady_state(a_dense, 30.0, STUDY_PSI_RAD, 0.0, STUDY_MU, steps_per_cycle=1000, impact="smooth")
    curve = {
        "accel_g": a_dense,
        "speed_coulomb": cc.speed_m_s,
        "speed_smooth": cs.speed_m_s,
        "jump_coulomb": cc.jump_m,
        "thresholds": {k: float(v) for k, v in conveying.thresholds_g(STUDY_PSI_RAD, 0.0, STUDY_MU).items()},
    }
    plot_rows = [m for m in measured if m["freq_hz"] == 30.0 and m["slope_rad"] == 0.0]
    plot_conveying(plot_rows, curve, args.out, "straight track, psi 20 deg, mu 0.4: theory vs MuJoCo", settings=rows)
    payload = {
        "out": str(args.out),
        "settings": rows,
        "max_speed_error_rel_where_theory_holds": max((abs(r["speed_error_rel"]) for r in ok), default=None),
        "goal_rel": STUDY_GOAL_REL,
        "settings_where_theory_holds": len(held),
        "settings_within_goal_where_theory_holds": sum(1 for r in within if r["valid"]),
        "invalid_settings": sum(1 for r in rows if not r["valid"]),
        "trap": None
        if sol is None
        else {"part": args.part, "alpha": sol.alpha, "beta": sol.beta_max, "pose": sol.pose},
    }

    def text(p: dict[str, Any]) -> str:
        lines = [
            f"{'A (g)':>6} {'f':>4} {'slope':>5}  {'sim':>6} {'theory':>6}  {'v sim':>7} {'v th':>7} {'err':>6}  "
            f"{'dj sim':>7} {'dj th':>7}"
        ]
        for r in p["settings"]:
            if r["sim"] is None or not r["valid"]:
                lines.append(
                    f"{r['accel_g']:6.3f} {r['freq_hz']:4.0f} {math.degrees(r['slope_rad']):5.1f}  "
                    f"invalid: {r['reason']}"
                )
                continue
            e = "" if r["speed_error_rel"] is None else f"{100 * r['speed_error_rel']:+.1f}%"
            lines.append(
                f"{r['accel_g_measured']:6.3f} {r['freq_hz']:4.0f} {math.degrees(r['slope_rad']):5.1f}  "
                f"{r['sim']['motion']:>6} {r['theory']['motion']:>6}  {r['sim']['speed_m_s'] * 1e3:7.2f} "
                f"{r['theory']['speed_m_s'] * 1e3:7.2f} {e:>6}  "
                f"{r['sim']['jump_m'] * 1e3:7.3f} {r['theory']['jump_m'] * 1e3:7.3f}"
            )
        lines.append(
            f"goal ({100 * p['goal_rel']:.0f} %) met on {p['settings_within_goal_where_theory_holds']} of "
            f"{p['settings_where_theory_holds']} settings where the theory's assumptions hold (no flight)"
        )
        lines.append(f"wrote {p['out']}")
        return "\n".join(lines)

    emit(payload, as_json=args.json, text=text)
    return 0
