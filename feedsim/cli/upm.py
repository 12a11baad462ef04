"""``feedsim upm``: the Universal Planar Manipulator's feeding-force theory and its MuJoCo gauge.

Sub-commands: ``force`` (eq. 7 for two sinusoids: Theorem 1, the exact numeric mean and the
MuJoCo force gauge), ``jet-map`` (Fig. 2: the gauge-measured jet force map beside eq. 2),
``calibrate`` (the accelerometer calibration of §3 on seeded coil variation) and ``crosstalk``
(one jet pulse on free discs: MuJoCo against the Coulomb references).  The handlers parse,
call :mod:`feedsim.upm` and print.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from feedsim.cli.args import (
    REQUIRED,
    add_numbers,
    command,
    family,
    integer,
    non_negative,
    one_of,
    positive,
    real,
    seed,
    within,
)
from feedsim.cli.output import emit

MAX_HARMONIC = 50  # CLI bound on n1, n2 (the exact integrator's polynomial has degree 2 max(n1, n2))
CONDIMS = (3, 4, 6)  # part contact dimensionality: sliding; + torsional; + rolling (1 has no friction)
MAX_AMPLITUDE_M_S = 1.0  # jet |d|: 2 |d| peak plate speed, beyond any coil-feasible jet on the UPM
MAX_LOAD_FACTOR = 100.0  # normal-load scaling lambda: measured up to 40 (docs/upm.md); larger is untested
MAX_ABS_PSI_RAD = 1e6  # phases are 2 pi periodic; at 1e6 rad a float still resolves 1e-10 rad
MAX_CYCLES = 1000  # gauge periods averaged: the default 10 give <= 0.0023 mu m g (docs/upm-theory.md)
MAX_ACCEL_NOISE_M_S2 = 100.0  # ~10 g of accelerometer noise: beyond, the calibration measures noise only


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``feedsim upm`` and its nested sub-commands."""
    subs = family(subparsers, "upm", help="Universal Planar Manipulator: feeding forces, jets")

    with command(
        subs,
        "force",
        cmd_force,
        help="mean friction on a part at rest for v(t) = cos(n1 t) - b cos(n2 (t - psi))",
        description="Mean Coulomb force (units of mu m g) on a part at rest relative to the world, for "
        "the plate velocity v(t) = cos(n1 t) - b cos(n2 (t - psi)): Theorem 1 where it applies, the exact "
        "mean of sign(v) and, with --sim, the MuJoCo force gauge.",
    ) as p:
        harmonic, psi = integer(1, MAX_HARMONIC), real(-MAX_ABS_PSI_RAD, MAX_ABS_PSI_RAD, unit="rad")
        add_numbers(
            p,
            ("--n1", harmonic, REQUIRED, "N1", f"first harmonic (1..{MAX_HARMONIC})"),
            ("--n2", harmonic, REQUIRED, "N2", f"second harmonic (1..{MAX_HARMONIC})"),
            ("--psi", psi, REQUIRED, "PSI", "phase of the second harmonic, radians"),
            ("--b", non_negative(), 1.0, "B", "amplitude ratio of the second harmonic, >= 0 (default 1)"),
            (
                "--cycles",
                integer(10, MAX_CYCLES),
                10,
                "N",
                f"gauge: whole periods averaged (10..{MAX_CYCLES}, default 10)",
            ),
        )
        p.add_argument("--sim", action="store_true", help="also measure it with the MuJoCo force gauge")

    with command(
        subs,
        "jet-map",
        cmd_jet_map,
        help="Fig. 2: the jet force map measured in MuJoCo beside eq. 2",
        description="Measure the jet's mean force (eq. 4 plate motion) with the MuJoCo force gauge on a "
        "grid of points around the jet centre, and plot it beside the averaged force map of eq. 2.",
    ) as p:
        p.add_argument("--out", required=True, type=Path, metavar="F.png", help="output image (PNG)")
        add_numbers(
            p,
            ("--rho", positive(unit="m"), 0.05, "RHO", "jet focus scale rho, metres (default 0.05)"),
            ("--grid", integer(), 5, "K", "K x K measurement points (K >= 5, so at least 25; default 5)"),
            ("--extent", positive(), 1.0, "E", "grid half-width in units of rho (default 1)"),
        )

    _register_machine_commands(subs)


# -- force ------------------------------------------------------------------------------
def cmd_force(args: argparse.Namespace) -> int:
    from feedsim.upm import theory

    n1, n2, psi, b, cycles = args.n1, args.n2, args.psi, args.b, args.cycles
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
    """``feedsim upm jet-map``: the gauge-measured jet force map beside eq. 2 (Fig. 2)."""
    from feedsim.outputs import check_writable
    from feedsim.upm import jet_map

    rho, extent = args.rho, args.extent
    k = within("--grid", args.grid, jet_map.MIN_GRID, jet_map.MAX_GRID)
    out = check_writable(args.out, what="--out", suffixes=(".png",))
    payload = jet_map.measure_and_plot(out, rho_m=rho, grid=k, extent=extent)

    def text(p: dict[str, Any]) -> str:
        return (
            f"wrote {p['out']}: {len(p['points'])} points, |sim - eq. 2| max {p['max_error']:.4f}, "
            f"mean {p['mean_error']:.4f} mu m g (rho = {rho:g} m)"
        )

    emit(payload, as_json=args.json, text=text)
    return 0


# -- calibrate, crosstalk -------------------------------------------------------------------
def _register_machine_commands(subs: argparse._SubParsersAction) -> None:
    """``calibrate`` and ``crosstalk``: the voice-coil model's commands."""
    from feedsim.upm.discs import DISCS

    with command(
        subs,
        "calibrate",
        cmd_calibrate,
        help="fit the four coils' gains and lags from the corner accelerometers (paper §3)",
        description="Give the simulated coils seeded unit-to-unit variation, drive each alone with sinusoids "
        "inside MuJoCo, and fit its gain and current time constant from the two accelerometers.",
    ) as p:
        noise = non_negative(MAX_ACCEL_NOISE_M_S2, unit="m/s^2")
        add_numbers(
            p,
            ("--seed", seed(), 0, "S", "seed of the coil variation and sensor noise (>= 0)"),
            ("--spread", non_negative(), 0.15, "X", "coil gain/lag variation, +-fraction (default 0.15)"),
            ("--noise", noise, 0.2, "A", "accelerometer noise std, m/s^2 (default 0.2)"),
        )

    with command(
        subs,
        "crosstalk",
        cmd_crosstalk,
        help="one jet pulse on free discs: MuJoCo vs flat-disc Coulomb, point Coulomb and eq. 2",
        description="Free discs at 0-12 cm from a jet centre; displacement per pulse in MuJoCo beside the "
        "flat-face Coulomb integration, the point-part model and the at-rest map (docs/upm.md).",
    ) as p:
        p.add_argument("--part", default="penny", choices=sorted(DISCS), help="disc kind (default penny)")
        # --load-factor None: feedsim.contact.upm.NORMAL_LOAD, read in the handler (that module imports MuJoCo)
        load = real(1.0, MAX_LOAD_FACTOR)
        add_numbers(
            p,
            ("--amplitude", positive(MAX_AMPLITUDE_M_S, unit="m/s"), 0.15, "D", "jet |d|, m/s (default 0.15)"),
            ("--load-factor", load, None, "L", "normal-load scaling, 1 = none (default: the UPM contact model's)"),
            ("--condim", one_of(CONDIMS), 3, "C", "part contact condim: 3, 4 or 6 (default 3)"),
        )
        p.add_argument("--no-multiccd", action="store_true", help="one contact per disc instead of multi-point")


def cmd_calibrate(args: argparse.Namespace) -> int:
    """``feedsim upm calibrate``: fit coil gains and lags from the accelerometers (§3)."""
    from feedsim.upm import calibration

    spread = within("--spread", args.spread, 0.0, calibration.MAX_COIL_SPREAD)
    emit(calibration.calibrate_seeded_unit(args.seed, spread, args.noise), as_json=args.json)
    return 0


def cmd_crosstalk(args: argparse.Namespace) -> int:
    """``feedsim upm crosstalk``: :func:`feedsim.upm.crosstalk_study.pulse_study` with the given options."""
    from feedsim.contact.upm import NORMAL_LOAD
    from feedsim.upm import crosstalk_study as cs

    load = NORMAL_LOAD.factor if args.load_factor is None else args.load_factor
    opt = cs.StudyOptions(load_factor=load, condim=args.condim, multiccd=not args.no_multiccd)
    emit(cs.pulse_study(args.part, amplitude_m_s=args.amplitude, options=opt), as_json=args.json, text=cs.study_text)
    return 0
