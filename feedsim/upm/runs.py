"""Scenario support for the UPM scenarios (``scenarios/upm_*.py``): set-up, shared parameters, checks.

* :func:`jet_params` / :func:`hardware_params`: the jet and hardware parameters every UPM
  scenario takes, with one set of help texts and physicist's bounds; :func:`jet_settings`
  turns a run's values into :class:`feedsim.upm.manipulator.JetSettings`.
* :func:`random_layout`: seeded non-overlapping start positions.
* :func:`prepare_run`: calibrate a bare plate with seeded coil variation, compose and simulate the
  scene, settle it.
* :func:`prediction_report`: the Coulomb-vs-MuJoCo metrics, checks and note of a jet scenario.

Units: metres, seconds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from feedsim.errors import InputError
from feedsim.scenario import Check, Param
from feedsim.sim.simulation import Simulation
from feedsim.upm import calibration as cal
from feedsim.upm import parts
from feedsim.upm.manipulator import JetManipulator, JetSettings
from feedsim.upm.plant import UpmPlant
from feedsim.upm.predictions import JetRecord, prediction_checks

SETTLE_S = 0.1  # parts settle onto the plate under their (scaled) load before the first jet
PIPELINED_GAP_S = 0.0  # pipelined jets follow each other with no settle gap (paper §4)
SETTLED_GAP_S = 0.03  # otherwise the plate rests 30 ms after a jet: the parts coast to rest (mu g: < 10 ms)
MAX_LAYOUT_TRIES = 20000  # rejection sampling of start positions before giving up


def jet_params(
    *,
    amplitude_m_s: float,
    rho_m: float,
    max_pairs: int,
    metres_per_pair: float,
    coil_margin: float = 0.95,
    what: str = "part",
) -> tuple[Param, ...]:
    """The jet parameters of a UPM scenario, with this scenario's defaults."""
    return (
        Param(
            "amplitude_m_s",
            float,
            amplitude_m_s,
            unit="m/s",
            help="jet |d| (eq. 4), lowered where coils saturate",
            minimum=1e-3,  # below 1 mm/s a jet moves nothing (the part sticks)
            maximum=1.0,  # 2 |d| = 2 m/s peak plate speed: far beyond the 222 N coils at any rho
        ),
        Param(
            "coil_margin",
            float,
            coil_margin,
            unit=None,
            help="fraction of the 222 N coil limit a jet may use",
            minimum=0.1,
            maximum=1.0,
        ),
        Param(
            "rho_m",
            float,
            rho_m,
            unit="m",
            help="jet focus scale rho (eq. 4); the focus circle has radius 2 rho",
            minimum=5e-3,  # a focus smaller than a penny
            maximum=0.2,  # a focus circle of 0.4 m covers the whole plate
        ),
        Param(
            "max_pairs", int, max_pairs, unit=None, help="largest pulse, in pairs of jet periods", minimum=1, maximum=20
        ),
        Param(
            "metres_per_pair",
            float,
            metres_per_pair,
            unit="m",
            help="pulse sizing: expected metres per pair",
            minimum=1e-4,
            maximum=0.05,  # 5 cm per 86 ms pair: beyond what the coils can give a part
        ),
        Param("pipelined", bool, True, help=f"track the next {what} while a jet runs (paper §4)"),
    )


def hardware_params(*, n_predict: int, max_time_s: float) -> tuple[Param, ...]:
    """Unit variation, tracking noise, time limit and the number of jets compared with Coulomb."""
    return (
        Param(
            "coil_spread",
            float,
            0.15,
            unit=None,
            help="coil gain/lag unit variation (+-), learnt by calibration",
            minimum=0.0,
            maximum=cal.MAX_COIL_SPREAD,
        ),
        Param(
            "tracking_noise_m",
            float,
            0.0005,
            unit="m",
            help="tracking noise std (overhead camera)",
            minimum=0.0,
            maximum=0.01,  # 1 cm: half a chip radius, beyond any useful camera
        ),
        Param(
            "max_time_s",
            float,
            max_time_s,
            unit="s",
            help="simulated time limit",
            minimum=0.0,
            maximum=600.0,  # ten simulated minutes (the paper's tasks take about a minute)
        ),
        Param(
            "n_predict",
            int,
            n_predict,
            unit=None,
            help="jets compared with the Coulomb prediction",
            minimum=1,
            maximum=200,
        ),
    )


def jet_settings(p, **overrides) -> JetSettings:
    """:class:`JetSettings` from a run's parameters (:func:`jet_params`); ``overrides`` win."""
    values = dict(
        amplitude_m_s=p.amplitude_m_s,
        rho_m=p.rho_m,
        max_pairs=p.max_pairs,
        metres_per_pair=p.metres_per_pair,
        gap_s=PIPELINED_GAP_S if p.pipelined else SETTLED_GAP_S,
        coil_margin=p.coil_margin,
        pipelined=bool(p.pipelined),
    )
    values.update(overrides)
    return JetSettings(**values)


def predict_jet(ctx, plant: UpmPlant, part: int, goal_xy, from_xy, direction_xy, pairs: int, metres_per_pair: float):
    """Predictions for the viewer before a jet on part ``part``: the goal it aims at (pose) and the
    pulse-sizing model's expected displacement, ``pairs x metres_per_pair`` along the jet (a segment)."""
    name, z = plant.part_names[part], float(plant.part_positions()[part, 2])
    t = plant.sim.time_s
    ctx.predict_pose(name, t, [*goal_xy, z], plant.part_pose(name)[1], label="goal")
    reach = np.asarray(from_xy) + np.asarray(direction_xy) * pairs * metres_per_pair
    ctx.predict_trajectory(name, t, [[*from_xy, z], [*reach, z]], label="planned_displacement")


def random_layout(rng: np.random.Generator, n: int, half_m: float, min_gap_m: float, *, what: str) -> np.ndarray:
    """``(n, 2)`` uniform random centres in ``[-half_m, half_m]^2`` at least ``min_gap_m`` apart."""
    pts: list[np.ndarray] = []
    for _ in range(MAX_LAYOUT_TRIES):
        c = rng.uniform(-half_m, half_m, 2)
        if all(np.hypot(*(c - q)) >= min_gap_m for q in pts):
            pts.append(c)
            if len(pts) == n:
                return np.array(pts)
    raise InputError(f"cannot place {n} {what} {min_gap_m} m apart within +-{half_m} m")


@dataclass
class PreparedRun:
    """What :func:`prepare_run` sets up for a UPM scenario.

    Attributes:
      sim: the runner's recorded ``Simulation``.
      plant: named access to ``sim``'s model and data.
      manipulator: the jet manipulator driving ``plant`` (the plant's one rollout path).
      calibration: the accelerometer calibration the controller uses.
      true_gain, true_tau_s: ``(4,)`` the simulated coils' actual gains and time constants.
    """

    sim: Simulation
    plant: UpmPlant
    manipulator: JetManipulator
    calibration: cal.CalibrationReport
    true_gain: np.ndarray
    true_tau_s: np.ndarray


def prepare_run(
    ctx,
    add_parts: Callable[[object], list[str]],
    *,
    settings: JetSettings,
    coil_spread: float,
    tracking_noise_m: float,
    settle_s: float = SETTLE_S,
) -> PreparedRun:
    """Build, calibrate and settle a UPM scenario.

    ``add_parts(root) -> names`` adds the parts to the scene.  The simulated coils get seeded
    unit-to-unit variation (gain and time constant each ``1 +- coil_spread``, uniform), which the
    controller learns only through :func:`feedsim.upm.calibration.calibrate` run on the bare plate
    before the parts are placed (§3: "prior to an experiment").
    """
    rng = ctx.rng
    root = ctx.load_scene()
    names = add_parts(root)
    parts.apply_regime(root)
    bare_plant = UpmPlant.from_root(parts.apply_regime(parts.load_scene()), part_names=[])
    gain, tau = cal.seeded_coils(rng, coil_spread, bare_plant.params.coil_tau_s)
    bare_plant.set_true_coils(gain, tau)
    report = cal.calibrate(bare_plant, accel_noise_m_s2=cal.CALIBRATION_NOISE_M_S2, rng=rng)
    sim = ctx.simulate(root)
    plant = UpmPlant(sim, names)
    plant.set_true_coils(gain, tau)
    man = JetManipulator(plant, report.calib, settings, tracking_noise_m=tracking_noise_m, rng=rng)
    sim.step(int(round(settle_s / sim.timestep_s)))
    return PreparedRun(sim, plant, man, report, gain, tau)


def prediction_report(
    history: list[JetRecord],
    n_predict: int,
    rho_m: float,
    mu: float,
    timestep_s: float,
    freq_hz: float,
    *,
    radius_m: float,
    coast_s: float,
    part: str,
    along_rel_tol: float,
    crosstalk_tol: float,
    gravity_m_s2: float,
) -> tuple[dict[str, float], list[Check], str]:
    """The Coulomb-vs-MuJoCo part of a jet scenario's result.

    Runs :func:`prediction_checks` on the first ``n_predict`` jets and returns
    ``(metrics, checks, note)``: the ``focused_along_*``/``crosstalk_*`` and
    ``mean_jet_amplitude_m_s`` metrics, the two checks (focused displacement within
    ``along_rel_tol`` of the prediction, relative; cross-talk ratio within
    ``crosstalk_tol``, absolute) and a one-line note naming ``part`` ("penny", "chip").
    """
    pa, sa, pc, sc = prediction_checks(
        history[:n_predict],
        rho_m,
        mu,
        timestep_s,
        freq_hz,
        radius_m=radius_m,
        coast_s=coast_s,
        gravity_m_s2=gravity_m_s2,
    )
    metrics = {
        "focused_along_pred_m": pa,
        "focused_along_sim_m": sa,
        "crosstalk_pred": pc,
        "crosstalk_sim": sc,
        "mean_jet_amplitude_m_s": float(np.mean([r.amplitude_m_s for r in history])) if history else 0.0,
    }
    checks = [
        Check.close("focused_displacement_along_jet_m", pa, sa, along_rel_tol * abs(pa)),
        Check.close("crosstalk_ratio", pc, sc, crosstalk_tol),
    ]
    note = (
        f"cross-talk (others' displacement / focused {part}'s, first {min(n_predict, len(history))} jets): "
        f"flat-disc Coulomb model {pc:.3f}, MuJoCo {sc:.3f}; focused {part} along the jet: model "
        f"{1e3 * pa:.2f} mm, MuJoCo {1e3 * sa:.2f} mm."
    )
    return metrics, checks, note
