"""Parallel manipulation on the UPM by round-robin jets (Reznik & Canny §2, §4).

Each jet is one open-loop pulse: a few closed periods of eq. 4 focused on one part and pointed
at its goal (:func:`feedsim.upm.trajectory.jet_trajectory`), turned into coil commands by the
plate controller's feed-forward and run inside MuJoCo in one call
(:meth:`feedsim.upm.plant.UpmPlant.run_coils`).  Between pulses the parts' poses are read from
the simulation (the paper's overhead camera), optionally with Gaussian tracking noise, and the
plate is brought back to rest at home.

Frames and units: world xy, metres, seconds.  The jet waveform and its averaged force map come
from :mod:`feedsim.upm.jets`; the Coulomb predictions of applied jets from
:mod:`feedsim.upm.predictions`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from feedsim.upm import feedforward as fwd
from feedsim.upm import jets
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant
from feedsim.upm.predictions import JetRecord

DEADBAND_M = 0.002  # no jet for a part within 2 mm of its goal (four times the tracking noise)
SIZING_PERIODS = 2  # amplitude_for sizes |d| on a 2-period pulse (the commands scale with |d|)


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

    amplitude_m_s: float = 0.15  # the paper's jets (|d| ~ 0.15 m/s); the scenarios set their own
    rho_m: float = 0.05  # focus circle 2 rho = 10 cm: a few part sizes
    max_pairs: int = 2
    metres_per_pair: float = 0.005  # a focused penny moves ~5 mm per pair at the default |d|
    gap_s: float = 0.03  # parts coast to rest in < 10 ms (mu g); 30 ms leaves the plate settled too
    coil_margin: float = 0.9
    freq_hz: float = jets.DEFAULT_FREQ_HZ
    pipelined: bool = False
    safe_half_m: float = 0.16  # 4 cm inside the 0.203 m plate edge: a pulse's overshoot stays on it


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
            n_periods=SIZING_PERIODS,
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
        self, goals_xy: np.ndarray, *, active: np.ndarray | None = None, deadband_m: float = DEADBAND_M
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
