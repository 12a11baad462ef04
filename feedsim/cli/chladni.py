"""``feedsim chladni modes|figure|notes``: the vibrating plate's modes, Chladni figures and note control.

Plate frame (``docs/cli.md``, "Vibrating plate, modes and notes"): x along the length, y along the
width, origin at a corner, z up, metres; set-up 1 clamps the edge x = 0, set-up 2 hinges the plate
about y = width / 2.  Defaults: the plate of :mod:`feedsim.chladni.plate` (the ``models/chladni`` plate).
"""

from __future__ import annotations

import argparse
from typing import Any

from feedsim.cli.args import REQUIRED, add_numbers, command, family, finite, integer, numbers, one_of, parse
from feedsim.cli.output import emit
from feedsim.errors import InputError

_PLATE_OPTS = (
    ("--length", "length_m", "plate length along x (m)"),
    ("--width", "width_m", "plate width along y (m)"),
    ("--thickness", "thickness_m", "plate thickness (m)"),
    ("--youngs", "youngs_modulus_pa", "Young's modulus (Pa)"),
    ("--poisson", "poisson_ratio", "Poisson's ratio"),
    ("--density", "density_kg_m3", "density (kg/m^3)"),
)


def _add_plate_options(p: argparse.ArgumentParser) -> None:
    setup = one_of({1: "clamped-free", 2: "hinged"})
    add_numbers(
        p,
        ("--setup", setup, REQUIRED, "1|2", "1: edge x = 0 clamped, three free; 2: hinged about y = width/2"),
        *(
            (flag, finite(), None, "X", f"{help_} (default: the models/chladni plate)")
            for flag, _, help_ in _PLATE_OPTS
        ),
        ("--basis", integer(4, 20), None, "N", "beam functions per direction in the Ritz basis (4..20, default 12)"),
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``chladni`` command family to the root parser's ``subparsers``."""
    sub = family(
        subparsers,
        "chladni",
        help="vibrating plate: free modes, Chladni figures, multi-part note control",
        description="Transverse modes of the vibrating plate (Rayleigh-Ritz), its forced response's node lines "
        "and averaged force field, and note sequences that move several parts at once.",
    )

    with command(
        sub,
        "modes",
        cmd_modes,
        help="free vibration modes: frequencies (Hz) and node lines (m, plate frame)",
        description="Free transverse vibration modes of the plate in ascending frequency (Rayleigh-Ritz with beam "
        "functions), each with its node lines as polylines [[x, y], ...] in metres.",
    ) as p:
        _add_plate_options(p)
        add_numbers(p, ("--count", integer(1, 40), 10, "K", "number of modes (1..40, default 10)"))

    with command(
        sub,
        "figure",
        cmd_figure,
        help="Chladni figure: the forced response's node lines and averaged force field, to PNG or SVG",
        description="Draw the forced response at --freq: deflection, node lines and the averaged force "
        "f = -kappa nu grad|W|^2 over the plate.",
    ) as p:
        _add_plate_options(p)
        add_numbers(p, ("--freq", finite(), REQUIRED, "HZ", "drive frequency (Hz, 0 < HZ <= 2000)"))
        p.add_argument("--out", required=True, metavar="FIG.png|svg", help="output image")

    _register_notes(sub)


def _register_notes(sub) -> None:
    with command(
        sub,
        "notes",
        cmd_notes,
        help="note sequence that moves N parts to N targets (path tracker, 256-note library of set-up 2)",
        description="Plan a sequence of notes (drive frequency, duration) from a library of 256 averaged fields of "
        "set-up 2 (8..800 Hz, each at unit peak force density) that moves every part's centre along the straight "
        "line from its start to its target: the closed-loop path tracker of the chladni-notes scenario, run on the "
        "first-order motion model (positions in the plate frame, m).  Set-up 2's hinge line y = width/2 is a node "
        "of every note (each field vanishes on it and pulls towards it), so a part reaches the hinge but is never "
        "taken across: a path that crosses it ends with stop_reason 'stalled' (the summed distance to the targets "
        "has not shrunk by 0.5 mm over 50 notes), not after --max-notes.",
    ) as p:
        p.add_argument(
            "--parts", required=True, metavar="P1,P2,...", help="built-in planar part names or JSON part files"
        )
        p.add_argument(
            "--starts", required=True, metavar="x,y;x,y;...", help="start positions of the parts' centres (m)"
        )
        p.add_argument("--targets", required=True, metavar="x,y;x,y;...", help="target positions (m)")
        add_numbers(p, ("--max-notes", integer(1, 2000), 400, "N", "most notes to play (1..2000, default 400)"))


def _plate(args: argparse.Namespace):
    from feedsim.chladni.plate import DEFAULT_PLATE, Plate

    values = {attr: getattr(args, flag.lstrip("-")) for flag, attr, _ in _PLATE_OPTS}
    if all(v is None for v in values.values()):
        return DEFAULT_PLATE
    base = DEFAULT_PLATE.__dict__.copy()
    base.update({k: v for k, v in values.items() if v is not None})
    return Plate(**base)


def _basis(args: argparse.Namespace) -> int:
    from feedsim.chladni.plate_modes import DEFAULT_BASIS

    return DEFAULT_BASIS if args.basis is None else args.basis


def _lines(lines, nd: int = 5) -> list[list[list[float]]]:
    return [[[round(float(x), nd), round(float(y), nd)] for x, y in ln] for ln in lines]


def cmd_modes(args: argparse.Namespace) -> int:
    from feedsim.chladni.modal_field import mode_node_lines
    from feedsim.chladni.plate_modes import plate_modes

    plate = _plate(args)
    modes = plate_modes(args.setup, plate, _basis(args))
    count = min(args.count, modes.count)
    payload: dict[str, Any] = {
        "setup": args.setup,
        "plate": plate.as_contract(),
        "basis": [modes.bx.size, modes.by.size],
        "modes": [
            {
                "index": k + 1,
                "freq_hz": round(float(modes.freq_hz[k]), 6),
                "node_lines": _lines(mode_node_lines(modes, k, 101)),
            }
            for k in range(count)
        ],
    }

    def text(p: dict[str, Any]) -> str:
        pl = p["plate"]
        out = [
            f"set-up {p['setup']}: {pl['length_m']} m x {pl['width_m']} m x {pl['thickness_m']} m, "
            f"E {pl['youngs_modulus_pa']:.4g} Pa, nu {pl['poisson_ratio']}, rho {pl['density_kg_m3']} kg/m^3 "
            f"({p['basis'][0]} x {p['basis'][1]} beam functions)"
        ]
        for m in p["modes"]:
            out.append(f"  mode {m['index']:2d}: {m['freq_hz']:10.3f} Hz, {len(m['node_lines'])} node line(s)")
        return "\n".join(out)

    emit(payload, as_json=args.json, text=text)
    return 0


def cmd_figure(args: argparse.Namespace) -> int:
    from feedsim.outputs import check_writable

    out = check_writable(args.out, suffixes=(".png", ".svg"))
    from feedsim.chladni.figure import plot_response
    from feedsim.chladni.modal_field import check_freq, modal_field, response_node_lines

    freq = check_freq(args.freq)
    plate = _plate(args)
    field = modal_field(args.setup, freq, plate, basis=_basis(args))
    plot_response(field, out)
    payload = {
        "setup": args.setup,
        "freq_hz": freq,
        "out": str(out),
        "node_lines": _lines(response_node_lines(field.response, 101)),
    }
    emit(payload, as_json=args.json, text=lambda p: f"wrote {p['out']} ({len(p['node_lines'])} node line(s))")
    return 0


def _points(text: str, what: str) -> list[tuple[float, float]]:
    xy = numbers(2, "x,y")
    return [parse(f"{what}: point {i + 1}", item, xy) for i, item in enumerate(text.split(";"))]


def cmd_notes(args: argparse.Namespace) -> int:
    import numpy as np

    from feedsim.chladni import notes as notes_mod
    from feedsim.chladni.plate import DEFAULT_PLATE
    from feedsim.planar import load_part

    names = [s.strip() for s in args.parts.split(",") if s.strip()]
    if not names:
        raise InputError("--parts: expected at least one part")
    starts = _points(args.starts, "--starts")
    targets = _points(args.targets, "--targets")
    if not len(names) == len(starts) == len(targets):
        raise InputError(
            f"--parts, --starts, --targets: expected the same count, got {len(names)}, {len(starts)}, {len(targets)}"
        )
    parts = [load_part(n) for n in names]
    plate = DEFAULT_PLATE
    for what, pts in (("--starts", starts), ("--targets", targets)):
        for i, (x, y) in enumerate(pts):
            if not (0.0 <= x <= plate.length_m and 0.0 <= y <= plate.width_m):
                raise InputError(
                    f"{what}: point {i + 1} ({x}, {y}) lies off the plate "
                    f"[0, {plate.length_m}] x [0, {plate.width_m}] m"
                )
    library = notes_mod.default_library()
    # the tracker works in the models/chladni frame (origin at the plate centre)
    offset = np.array([0.5 * plate.length_m, 0.5 * plate.width_m])
    paths = [np.array([s_, t_]) - offset for s_, t_ in zip(starts, targets, strict=True)]
    tracker = notes_mod.PathTracker(library, parts)
    predictor = notes_mod.NotePredictor(library, parts, model=tracker.model)
    plan = notes_mod.track_paths(tracker, predictor, paths, max_notes=args.max_notes)
    final = plan.poses[-1, :, :2] + offset
    ends = np.hypot(*(plan.poses[-1, :, :2] - np.array([p[-1] for p in paths])).T)
    payload = {
        "notes": [{"freq_hz": n.freq_hz, "duration_s": n.duration_s} for n in plan.notes],
        "predicted_final": [[round(float(x), 6), round(float(y), 6)] for x, y in final],
        "stop_reason": plan.stop_reason,
        "predicted_distance_to_target_m": [round(float(d), 9) for d in ends],
        "predicted_tracking_error_rms_m": round(plan.rms_m, 9),
        "predicted_tracking_error_max_m": round(plan.max_m, 9),
        "library_notes": len(library),
    }

    def text(p: dict[str, Any]) -> str:
        out = [
            f"{len(p['notes'])} note(s) ({p['stop_reason']}); predicted distance to the targets "
            + ", ".join(f"{d * 1e3:.2f}" for d in p["predicted_distance_to_target_m"])
            + f" mm; off the straight paths RMS {p['predicted_tracking_error_rms_m'] * 1e3:.2f} mm, "
            f"max {p['predicted_tracking_error_max_m'] * 1e3:.2f} mm"
        ]
        for n in p["notes"]:
            out.append(f"  {n['freq_hz']:8.2f} Hz for {n['duration_s']:.3f} s")
        out.append("predicted final: " + "; ".join(f"({x:.4f}, {y:.4f})" for x, y in p["predicted_final"]))
        return "\n".join(out)

    emit(payload, as_json=args.json, text=text)
    return 0
