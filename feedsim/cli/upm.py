"""``feedsim upm``: the Universal Planar Manipulator's feeding-force theory and its MuJoCo gauge.

Sub-commands here: ``force`` (eq. 7 for two sinusoids: Theorem 1, the exact numeric mean and
the MuJoCo force gauge) and ``jet-map`` (Fig. 2: the gauge-measured jet force map beside
eq. 2).  Machine commands (the voice-coil model, manipulation) live in
``feedsim.upm.cli_machine`` and are added by :func:`_register_machine` when that module exists.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from typing import Any

from feedsim import validate
from feedsim.cli import OneLineParser
from feedsim.cli.output import add_json_flag, emit
from feedsim.errors import InputError

MAX_HARMONIC = 50  # CLI bound on n1, n2 (the exact integrator's polynomial has degree 2 max(n1, n2))


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``feedsim upm`` and its nested sub-commands."""
    upm = subparsers.add_parser("upm", help="Universal Planar Manipulator: feeding forces, jets")
    subs = upm.add_subparsers(dest="upm_command", metavar="SUBCOMMAND", parser_class=OneLineParser)
    subs.required = True

    p = subs.add_parser(
        "force",
        help="mean friction on a part at rest for v(t) = cos(n1 t) - b cos(n2 (t - psi))",
        description="Mean Coulomb force (units of mu m g) on a part at rest relative to the world, for "
        "the plate velocity v(t) = cos(n1 t) - b cos(n2 (t - psi)): Theorem 1 where it applies, the exact "
        "mean of sign(v) and, with --sim, the MuJoCo force gauge.",
    )
    p.add_argument("--n1", required=True, metavar="N1", help="first harmonic (positive integer)")
    p.add_argument("--n2", required=True, metavar="N2", help="second harmonic (positive integer)")
    p.add_argument("--psi", required=True, metavar="PSI", help="phase of the second harmonic, radians")
    p.add_argument("--b", default="1", metavar="B", help="amplitude ratio of the second harmonic, >= 0 (default 1)")
    p.add_argument("--sim", action="store_true", help="also measure it with the MuJoCo force gauge")
    p.add_argument(
        "--cycles", default="10", metavar="N", help="gauge: whole periods averaged (integer >= 10, default 10)"
    )
    add_json_flag(p)
    p.set_defaults(func=cmd_force)

    p = subs.add_parser(
        "jet-map",
        help="Fig. 2: the jet force map measured in MuJoCo beside eq. 2",
        description="Measure the jet's mean force (eq. 4 plate motion) with the MuJoCo force gauge on a "
        "grid of points around the jet centre, and plot it beside the averaged force map of eq. 2.",
    )
    p.add_argument("--out", required=True, type=Path, metavar="F.png", help="output image (PNG)")
    p.add_argument("--rho", default="0.05", metavar="RHO", help="jet focus scale rho, metres (default 0.05)")
    p.add_argument(
        "--grid", default="5", metavar="K", help="K x K measurement points (K >= 5, so at least 25; default 5)"
    )
    p.add_argument(
        "--extent", default="1", metavar="E", help="grid half-width in units of rho (default 1)"
    )
    add_json_flag(p)
    p.set_defaults(func=cmd_jet_map)

    _register_machine(subs)


def _register_machine(subs: argparse._SubParsersAction) -> None:
    """Let ``feedsim.upm.cli_machine`` (voice-coil model commands) add its sub-commands, if built."""
    name = "feedsim.upm.cli_machine"
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name == name:
            return
        raise
    module.register(subs)


# -- argument checks ------------------------------------------------------------------
def _positive_int(name: str, text: str, *, maximum: int | None = None) -> int:
    try:
        value = int(text, 10)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a positive integer, got {text!r}") from None
    if value < 1:
        raise InputError(f"{name}: must be a positive integer, got {value}")
    if maximum is not None and value > maximum:
        raise InputError(f"{name}: must be <= {maximum}, got {value}")
    return value


# -- force ------------------------------------------------------------------------------
def cmd_force(args: argparse.Namespace) -> int:
    from feedsim.upm import theory

    n1 = _positive_int("--n1", args.n1, maximum=MAX_HARMONIC)
    n2 = _positive_int("--n2", args.n2, maximum=MAX_HARMONIC)
    psi = validate.finite("--psi", args.psi)
    b = validate.non_negative("--b", args.b)
    cycles = _positive_int("--cycles", args.cycles, maximum=1000)
    if cycles < 10:
        raise InputError(f"--cycles: must be >= 10, got {cycles}")
    payload: dict[str, Any] = {
        "theory": theory.theory_force(n1, n2, psi, b),
        "numeric": theory.mean_force_two_sinusoid(n1, n2, psi, b),
        "sim": None,
    }
    if args.sim:
        from feedsim.upm import gauge

        config = gauge.GaugeConfig(n_cycles=cycles)
        payload["sim"] = float(gauge.measure_two_sinusoid([(n1, n2, psi, b)], config)[0])

    def text(p: dict[str, Any]) -> str:
        def fmt(x: float | None) -> str:
            return "n/a" if x is None else f"{x:+.6f}"

        return (
            f"v(t) = cos({n1} t) - {b:g} cos({n2} (t - {psi:g}))   [mean force, units of mu m g]\n"
            f"theory:  {fmt(p['theory'])}\nnumeric: {fmt(p['numeric'])}\nsim:     {fmt(p['sim'])}"
        )

    emit(payload, as_json=args.json, text=text)
    return 0


# -- jet-map ------------------------------------------------------------------------------
def cmd_jet_map(args: argparse.Namespace) -> int:
    rho = validate.positive("--rho", args.rho)
    k = _positive_int("--grid", args.grid, maximum=15)
    if k < 5:
        raise InputError(f"--grid: must be >= 5 (at least 25 points), got {k}")
    extent = validate.positive("--extent", args.extent)
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise InputError(f"--out {out}: expected a .png file name")
    if not out.parent.exists():
        raise InputError(f"--out {out}: folder {out.parent} does not exist")

    import numpy as np

    from feedsim.upm import gauge, jets

    half = extent * rho
    spacing = 2.0 * half / (k - 1)
    min_spacing = 2.0 * gauge.PARTS["penny"].radius_m * 1.05
    if spacing < min_spacing:
        raise InputError(
            f"--grid/--extent/--rho: points {spacing * 1e3:.1f} mm apart, pennies need {min_spacing * 1e3:.1f} mm"
        )
    if half + gauge.PARTS["penny"].radius_m > gauge.PLATE_HALF_SIZE_M * 0.9:
        raise InputError(f"--extent {extent:g} x --rho {rho:g} m: grid does not fit on the 0.406 m plate")
    ax = np.linspace(-half, half, k)
    pts = np.array([[x, y] for y in ax for x in ax])
    direction = (0.0, 1.0)  # Fig. 2: feeding along +y
    result = gauge.measure_jet_map(pts, direction_xy=direction, rho_m=rho, config=gauge.GaugeConfig(contact="point"))
    model = jets.jet_force_map(pts, center_xy=(0.0, 0.0), direction_xy=direction, rho_m=rho)
    err = np.linalg.norm(result.force - model, axis=1)
    _plot_jet_map(out, pts, result.force, model, rho, direction, half, spacing)
    payload = {
        "out": str(out),
        "rho_m": rho,
        "points": pts.tolist(),
        "sim": result.force.tolist(),
        "theory": model.tolist(),
        "max_error": float(err.max()),
        "mean_error": float(err.mean()),
        "focus_radius_m": jets.jet_focus_radius_m(rho),
    }

    def text(p: dict[str, Any]) -> str:
        return (
            f"wrote {p['out']}: {len(p['points'])} points, |sim - eq. 2| max {p['max_error']:.4f}, "
            f"mean {p['mean_error']:.4f} mu m g (rho = {rho:g} m)"
        )

    emit(payload, as_json=args.json, text=text)
    return 0


def _plot_jet_map(
    out: Path, pts: Any, sim: Any, theory_at_pts: Any, rho: float, direction: tuple[float, float], half: float,
    spacing: float,
) -> None:
    """Fig. 2 side by side: gauge arrows (with eq. 2 at the same points, red) | dense eq. 2 map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from feedsim.upm import jets

    dense_ax = np.linspace(-half, half, 17)
    dense = np.array([[x, y] for y in dense_ax for x in dense_ax])
    field = jets.jet_force_map(dense, center_xy=(0.0, 0.0), direction_xy=direction, rho_m=rho, n_samples=6000)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.4), sharex=True, sharey=True)
    scale = 0.25 / (spacing * 1e3)  # 0.25 mu m g spans one measurement-grid cell, in both panels
    dense_scale = 0.25 / ((dense_ax[1] - dense_ax[0]) * 1e3)
    for a, title, p, f, sc in (
        (axes[0], "MuJoCo force gauge (penny, point contact)", pts, sim, scale),
        (axes[1], "eq. 2 (Coulomb, part at rest; finer grid)", dense, field, dense_scale),
    ):
        a.quiver(p[:, 0] * 1e3, p[:, 1] * 1e3, f[:, 0], f[:, 1], angles="xy", scale_units="xy", scale=sc)
        a.add_patch(plt.Circle((0, 0), 2 * rho * 1e3, fill=False, ls=":", color="tab:blue"))
        a.set_title(title)
        a.set_xlabel("x (mm)")
        a.set_aspect("equal")
    axes[0].quiver(
        pts[:, 0] * 1e3, pts[:, 1] * 1e3, theory_at_pts[:, 0], theory_at_pts[:, 1],
        angles="xy", scale_units="xy", scale=scale, color="tab:red", width=0.003, label="eq. 2",
    )
    axes[0].legend(loc="lower right")
    axes[0].set_ylabel("y (mm)")
    fig.suptitle(
        f"Jet force field, feeding along +y, rho = {rho * 1e3:g} mm (dotted: 2 rho); "
        "arrows: mean friction, 0.25 mu m g = one grid cell"
    )
    lim = 1.1 * max(half, 2 * rho) * 1e3
    axes[0].set_xlim(-lim, lim)
    axes[0].set_ylim(-lim, lim)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
