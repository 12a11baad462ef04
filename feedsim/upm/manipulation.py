"""Parallel manipulation on the UPM by round-robin jets (Reznik & Canny §2, §4).

Each jet is one open-loop pulse: a few closed periods of eq. 4 focused on one part and pointed
at its goal (:func:`feedsim.upm.trajectory.jet_trajectory`), turned into coil commands by the
plate controller's feed-forward and run inside MuJoCo in one call.  Between pulses the parts'
poses are read from the simulation (the paper's overhead camera), optionally with Gaussian
tracking noise, and the plate is brought back to rest at home.

Frames and units: world xy, metres, seconds.  The jet waveform and its averaged force map come
from :mod:`feedsim.upm.jets`; :func:`predict_free_part_displacement` is the Coulomb prediction
used by the scenarios' checks.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from feedsim.contact.coulomb import predict_flat_disc_displacement, predict_free_part_displacement
from feedsim.scenario import Check
from feedsim.upm import calibration as cal
from feedsim.upm import feedforward as fwd
from feedsim.upm import jets
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant


@dataclass(frozen=True)
class JetSettings:
    """Jet pulse parameters.

    Attributes:
      amplitude_m_s: nominal ``|d|`` of eq. 4 (m/s); lowered per pulse where the coils saturate.
      rho_m: focus scale of eq. 4 (m); the paper's focus circle has radius ``2 rho``.
      periods_per_pair: periods are run in (+spin, -spin) pairs (:func:`feedsim.upm.trajectory.jet_trajectory`).
      max_pairs: largest pulse, in pairs of periods.
      metres_per_pair: expected displacement of the focused part per pair, used to size pulses.
      gap_s: plate settle time after each pulse (the parts coast to rest meanwhile), s; 0 runs
        the next pulse straight after the previous one's 5 ms ramp to rest.
      coil_margin: fraction of the coil limit a pulse may use.
      freq_hz: the jet fundamental ``f``.
      pipelined: track the next part *while* the current jet runs (the paper, §4: "a jet is
        executed in parallel with part tracking and motion computation for the next part"):
        the pose used to aim a jet is the camera frame taken at the start of the previous jet,
        one pulse old, instead of a fresh frame after it.
      safe_half_m: jets never aim a part beyond ``|x|, |y| <= safe_half_m`` (plate frame at home,
        m); :meth:`JetManipulator.push_towards` clips goals into that box.
    """

    amplitude_m_s: float = 0.15
    rho_m: float = 0.05
    max_pairs: int = 2
    metres_per_pair: float = 0.005
    gap_s: float = 0.03
    coil_margin: float = 0.9
    freq_hz: float = jets.DEFAULT_FREQ_HZ
    pipelined: bool = False
    safe_half_m: float = 0.16


@dataclass
class JetRecord:
    """One applied jet.

    Attributes:
      t_start_s: simulated time at the pulse start.
      part: index of the focused part.
      center_xy: jet centre (the part's tracked position), m.
      direction_xy: unit feeding direction.
      amplitude_m_s: ``|d|`` used.
      n_periods: number of jet periods.
      duration_s: pulse plus settle time, s.
      xy_before, xy_after: ``(N, 2)`` true part positions before the pulse and after the settle.
      v_before: ``(N, 2)`` true part velocities at the pulse start, m/s (non-zero when pulses
        follow each other without a settle gap: the previous focused part is still coasting).
      saturation: peak ``|command| / limit`` of the pulse.
    """

    t_start_s: float
    part: int
    center_xy: np.ndarray
    direction_xy: np.ndarray
    amplitude_m_s: float
    n_periods: int
    duration_s: float
    xy_before: np.ndarray
    xy_after: np.ndarray
    saturation: float
    v_before: np.ndarray | None = None


@dataclass
class JetManipulator:
    """Applies jets to the parts of a :class:`UpmPlant`.

    Args:
      plant: named access to the model and data being simulated.
      calib: the controller's coil calibration.
      settings: jet parameters.
      tracking_noise_m: std of the Gaussian noise added to each tracked coordinate, m.
      rng: generator for the tracking noise.
    """

    plant: UpmPlant
    calib: fwd.CoilCalibration
    settings: JetSettings = field(default_factory=JetSettings)
    tracking_noise_m: float = 0.0
    rng: np.random.Generator | None = None
    history: list[JetRecord] = field(default_factory=list)
    _frame: np.ndarray | None = field(default=None, init=False, repr=False)

    def run_controls(self, ctrl4: np.ndarray) -> None:
        """Run ``(n, 4)`` coil commands inside MuJoCo (the plant's one rollout path)."""
        self.plant.run_coils(ctrl4)

    def track(self) -> np.ndarray:
        """``(N, 2)`` tracked part positions: the simulation's, plus tracking noise."""
        xy = self.plant.part_xy()
        if self.tracking_noise_m > 0:
            rng = self.rng if self.rng is not None else np.random.default_rng(0)
            xy = xy + rng.normal(0.0, self.tracking_noise_m, xy.shape)
        return xy

    def plan_pulse(self, traj: tr.PlateTrajectory) -> fwd.FeedforwardPlan:
        """Feed-forward for ``traj`` from the measured plate state (pulse-start feedback)."""
        p = self.plant.params
        q0, qd0 = self.plant.plate_pose(), self.plant.plate_velocity()
        traj = tr.blend_initial_error(traj, q0, qd0)
        act0 = self.plant.coil_states()
        return fwd.plan_feedforward(traj, p, self.calib, act0=act0)

    def frame(self) -> np.ndarray:
        """``(N, 2)`` positions to aim the next jet with (:attr:`JetSettings.pipelined`).

        Pipelined: the frame taken at the start of the last jet (a fresh one before the first);
        otherwise a fresh :meth:`track`.
        """
        if self.settings.pipelined and self._frame is not None:
            return self._frame.copy()
        return self.track()

    def refresh_frame(self) -> None:
        """Drop the pipelined frame: the next :meth:`frame` is a fresh :meth:`track`."""
        self._frame = None

    def pairs_for(self, distance_m: float) -> int:
        """Pulse length for a part ``distance_m`` from its goal: ``ceil(d / metres_per_pair)`` pairs,
        between 1 and ``max_pairs``."""
        s = self.settings
        return int(np.clip(math.ceil(distance_m / s.metres_per_pair - 1e-9), 1, s.max_pairs))

    def clip_goals(self, goals_xy: np.ndarray) -> np.ndarray:
        """Goals ``(N, 2)`` clipped into the safe box ``|x|, |y| <= safe_half_m``."""
        h = self.settings.safe_half_m
        return np.clip(np.asarray(goals_xy, float), -h, h)

    def settle(self, duration_s: float | None = None) -> None:
        """Bring the plate to rest at home (feed-forward from its measured state) for ``duration_s``."""
        dur = self.settings.gap_s if duration_s is None else duration_s
        if int(round(dur / self.plant.params.timestep_s)) < 1:
            return
        plan = self.plan_pulse(tr.rest_trajectory(dur, self.plant.params.timestep_s))
        self.run_controls(plan.ctrl)

    def amplitude_for(self, center_xy: np.ndarray, direction_xy: np.ndarray) -> float:
        """Largest ``|d|`` <= the nominal one that keeps a pulse within ``coil_margin`` of the limits."""
        s = self.settings
        traj = tr.jet_trajectory(
            center_xy=center_xy,
            direction_xy=direction_xy,
            amplitude_m_s=s.amplitude_m_s,
            rho_m=s.rho_m,
            n_periods=2,
            timestep_s=self.plant.params.timestep_s,
            freq_hz=s.freq_hz,
        )
        scale = fwd.max_feasible_scale(traj, self.plant.params, self.calib) * s.coil_margin
        return s.amplitude_m_s * min(1.0, scale)

    def jet(self, part: int, center_xy: np.ndarray, direction_xy: np.ndarray, n_pairs: int) -> JetRecord:
        """Apply one jet of ``n_pairs`` spin-alternating period pairs, then settle the plate."""
        s = self.settings
        d = np.asarray(direction_xy, float)
        d = d / np.linalg.norm(d)
        amp = self.amplitude_for(center_xy, d)
        traj = tr.jet_trajectory(
            center_xy=center_xy,
            direction_xy=d,
            amplitude_m_s=amp,
            rho_m=s.rho_m,
            n_periods=2 * n_pairs,
            timestep_s=self.plant.params.timestep_s,
            freq_hz=s.freq_hz,
        )
        t0 = float(self.plant.data.time)
        before = self.plant.part_xy()
        v_before = self.plant.part_velocities()[:, :2]
        if self.settings.pipelined:
            self._frame = self.track()  # the frame the next jet will be aimed with
        plan = self.plan_pulse(traj)
        self.run_controls(plan.ctrl)
        self.settle()
        rec = JetRecord(
            t_start_s=t0,
            part=part,
            center_xy=np.asarray(center_xy, float).copy(),
            direction_xy=d,
            amplitude_m_s=amp,
            n_periods=2 * n_pairs,
            duration_s=float(self.plant.data.time) - t0,
            xy_before=before,
            xy_after=self.plant.part_xy(),
            saturation=plan.saturation,
            v_before=v_before,
        )
        self.history.append(rec)
        return rec

    def push_towards(
        self, goals_xy: np.ndarray, *, active: np.ndarray | None = None, deadband_m: float = 0.002
    ) -> list[JetRecord]:
        """One round robin: a jet for every active part farther than ``deadband_m`` from its goal.

        Each part's pose comes from :meth:`frame` just before its jet (the others moved
        meanwhile); goals are clipped into the safe box; the pulse has :meth:`pairs_for` pairs.
        """
        goals = self.clip_goals(goals_xy)
        n = len(goals)
        active = np.ones(n, bool) if active is None else np.asarray(active, bool)
        out = []
        for i in range(n):
            if not active[i]:
                continue
            xy = self.frame()[i]
            err = goals[i] - xy
            dist = float(np.hypot(*err))
            if dist < deadband_m:
                continue
            out.append(self.jet(i, xy, err / dist, self.pairs_for(dist)))
        return out


def at_rest_force(record: JetRecord, rho_m: float) -> np.ndarray:
    """``(N, 2)`` averaged force of eq. 2 (units of mu m g) at every part's pre-jet position."""
    return jets.jet_force_map(
        record.xy_before, center_xy=record.center_xy, direction_xy=record.direction_xy, rho_m=rho_m
    )


def crosstalk_ratio(records: list[JetRecord]) -> float:
    """Mean displacement of the parts *not* focused by each jet over that of the focused part."""
    focused, others = [], []
    for r in records:
        d = np.hypot(*(r.xy_after - r.xy_before).T)
        focused.append(d[r.part])
        others.extend(np.delete(d, r.part).tolist())
    if not focused or not others or np.mean(focused) == 0:
        return math.nan
    return float(np.mean(others) / np.mean(focused))


# --------------------------------------------------------------------------------------------
# Scenario plumbing
# --------------------------------------------------------------------------------------------
@dataclass
class PreparedRun:
    """What :func:`prepare_run` sets up for a UPM scenario.

    Attributes:
      sim: the runner's recorded ``Simulation``.
      plant: named access to ``sim``'s model and data.
      manipulator: the jet manipulator driving ``sim`` through ``sim.run_open_loop``.
      calibration: the accelerometer calibration the controller uses.
      true_gain, true_tau_s: ``(4,)`` the simulated coils' actual gains and time constants.
    """

    sim: object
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
    settle_s: float = 0.1,
) -> PreparedRun:
    """Build, calibrate and settle a UPM scenario.

    ``add_parts(root) -> names`` adds the parts to the scene.  The simulated coils get seeded
    unit-to-unit variation (gain and time constant each ``1 +- coil_spread``, uniform), which the
    controller learns only through :func:`feedsim.upm.calibration.calibrate` run on the bare plate
    before the parts are placed (§3: "prior to an experiment").
    """
    from feedsim.upm import parts

    rng = ctx.rng
    gain = 1.0 + coil_spread * rng.uniform(-1, 1, 4)
    root = ctx.load_scene()
    names = add_parts(root)
    parts.apply_regime(root)
    bare = parts.load_scene()
    parts.apply_regime(bare)
    bare_plant = UpmPlant.from_root(bare, part_names=[])
    tau = bare_plant.params.coil_tau_s * (1.0 + coil_spread * rng.uniform(-1, 1, 4))
    bare_plant.set_true_coils(gain, tau)
    report = cal.calibrate(bare_plant, accel_noise_m_s2=0.2, rng=rng)
    sim = ctx.simulate(root)
    plant = UpmPlant(sim, names)
    plant.set_true_coils(gain, tau)
    man = JetManipulator(plant, report.calib, settings, tracking_noise_m=tracking_noise_m, rng=rng)
    sim.step(int(round(settle_s / sim.timestep_s)))
    return PreparedRun(sim, plant, man, report, gain, tau)


def prediction_checks(
    records: list[JetRecord],
    rho_m: float,
    mu: float,
    timestep_s: float,
    freq_hz: float,
    *,
    radius_m: float | None = None,
    coast_s: float = 0.05,
    gravity_m_s2: float,
):
    """Coulomb predictions for ``records``: (focused along-displacement, crosstalk ratio) pairs.

    Returns ``(pred_along_m, sim_along_m, pred_crosstalk, sim_crosstalk)``: the mean displacement
    of the focused part along the jet direction, predicted and simulated, and the ratio of the
    other parts' mean displacement to the focused part's, predicted and simulated.  The
    prediction is the flat-disc Coulomb model (:func:`predict_flat_disc_displacement`, 24 cells,
    2e-5 s steps: within 0.03 mm of the 96-cell default on a 6-period pulse) for discs of ``radius_m``, else the
    point-part model.  ``coast_s``: how long the records' parts coasted on the resting plate
    before ``xy_after`` was taken (the manipulator's ``gap_s``).  Part-part collisions are not
    predicted.  The models start from each record's measured part velocities.
    """
    pa, sa, po, so = [], [], [], []
    for r in records:
        traj = tr.jet_trajectory(
            center_xy=r.center_xy,
            direction_xy=r.direction_xy,
            amplitude_m_s=r.amplitude_m_s,
            rho_m=rho_m,
            n_periods=r.n_periods,
            timestep_s=timestep_s,
            freq_hz=freq_hz,
        )
        if radius_m is None:
            pred = predict_free_part_displacement(
                traj, r.xy_before, mu=mu, gravity_m_s2=gravity_m_s2, coast_s=coast_s, v0_xy=r.v_before
            )
        else:
            pred, _ = predict_flat_disc_displacement(
                traj,
                r.xy_before,
                radius_m=radius_m,
                mu=mu,
                gravity_m_s2=gravity_m_s2,
                coast_s=coast_s,
                step_s=2e-5,
                slip_band_m_s=6e-4,
                n_rings=3,
                n_sectors=8,
                v0_xy=r.v_before,
            )
        sim = r.xy_after - r.xy_before
        pa.append(float(pred[r.part] @ r.direction_xy))
        sa.append(float(sim[r.part] @ r.direction_xy))
        others = [j for j in range(len(pred)) if j != r.part]
        if others:
            po.extend(np.hypot(*pred[others].T).tolist())
            so.extend(np.hypot(*sim[others].T).tolist())
    pa_m, sa_m = float(np.mean(pa)), float(np.mean(sa))
    pc = float(np.mean(po) / pa_m) if po and pa_m > 0 else math.nan
    sc = float(np.mean(so) / sa_m) if so and sa_m > 0 else math.nan
    return pa_m, sa_m, pc, sc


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
