"""MuJoCo measurement of conveying on the straight segment: valid, or saying why not (issue 12, item 6).

It replaced ``plant.measure_conveying`` (the same call and return fields, plus new ones; the defaults
measure 20 of 50 periods instead of 10 of 40).  ``realised_accel_g`` and ``_segments`` stay in
``plant`` (its ``measure_pose_motion`` and the helix tests use them) and are imported here.  What the
old measurement got wrong, and what this one does (measurements in ``docs/bowl.md``, "Conveying:
theory vs MuJoCo"):

* **The measurement is planned before it runs** (:func:`plan_conveying`, pure, no MuJoCo): the track
  is sized to the part's expected excursion relative to the track (the conveying theory's run from
  the same start, its transient included, extended at its steady speed to the run's length; when
  hopping, with Coulomb and with frictionless landings; times :data:`TRAVEL_SAFETY`, plus
  :data:`END_MARGIN_M` at each end), the part placed so that excursion is centred on the track; the
  run settles at least as long as the theory took and the window holds whole flights (at least twice
  the theory's flight window).  Drives the
  straight segment cannot measure are refused with the reason (:class:`ConveyRefused`, an
  :class:`~feedsim.errors.InputError`: the CLI prints ``error: <reason>`` and exits 2): no steady state
  (runaway, frictionless), a track longer than :data:`MAX_TRACK_M`, more than :data:`MAX_STEPS` steps.
* **The timestep and the contact's time constant follow the frequency**: time constant
  min(1 ms, T / :data:`PERIOD_PER_TIMECONST`), timestep time constant / :data:`STEPS_PER_TIMECONST`
  (1280 steps per period from 7.8 Hz up; more below).  MuJoCo's soft friction lags the slip by about
  the contact time constant, so a fixed 1 ms lag grew with the frequency (+26.5 % at 60 Hz, 10 steps
  per period at 1000 Hz); a lag that is a fixed share of the period does not.
* **The floor is a box primitive** (box-box contact: a face of up to 4 points) instead of the mesh
  slab of ``plant.build_straight`` (the general convex collider: 1-3 points that jump between the
  part's corners).  With the 1 ms contact the jumping contact showed up as chatter (the contact
  force zero 40 % of the time, the speed 27 % high on the 3-degree slope); with a stiffer contact it
  kicked the part off the track (2 g, 30 Hz: thrown after 1.17 s).  Only for the untrapped segment;
  trap scenes keep their two convex floor pieces.
* **The part starts at rest relative to the track** (the track starts with the sinusoid's velocity
  A / omega; a part at rest in the world started with that slip: 2.4 m/s at 50 g, 30 Hz).
* **Leaving the track, falling or tipping invalidates the measurement** (``valid`` False, ``reason``):
  the part's centre outside the floor (x beyond the ends, y outside [0, width]), below the floor's
  surface by more than :data:`SINK_TOLERANCE_M`, or turned more than :data:`TIP_LIMIT_RAD` from flat.

Frames: positions are the part's centre in the vibrating track body's frame (x along the track, +x
the conveying direction, y across from the wall face, z up from the floor surface).  Metres,
seconds, radians; accelerations in g.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from feedsim.bowl import conveying
from feedsim.bowl.plant import (
    MOTION_SHARE,
    BowlPlant,
    Drive,
    _segments,
    add_coupon,
    build_straight,
    motion_form,
    realised_accel_g,
)
from feedsim.bowl.track import TRACK, BowlTrack
from feedsim.errors import InputError

G = conveying.G

COUPON_HALF_M = (0.01, 0.01, 0.0025)  # the 20 x 20 x 5 mm box part (half sizes, m)
MAX_TIMECONST_S = 1e-3  # the bowl-track regime's contact time constant (feedsim.contact.bowl.SOLREF)
PERIOD_PER_TIMECONST = 128.0  # contact time constant <= T / 128: 0.26 ms at 30 Hz (friction lag 0.8 % of T)
STEPS_PER_TIMECONST = 10.0  # MuJoCo's refsafe needs >= 2; 10 resolves the contact's transient
MIN_STEPS_PER_PERIOD = 1000  # guard for a caller's regime: below it a period is too coarse to measure
TRAVEL_SAFETY = 1.5  # 1.5x the theory's excursion (MuJoCo's sliding within 5 % of it; hopping between the
# two landing models, which both size the track)
END_MARGIN_M = 0.05  # floor kept free at each end beyond the sized travel
MIN_TRACK_M = 0.6  # the model's own straight segment
MAX_TRACK_M = 20.0  # longer: the run is minutes of steps at the speeds that need it; refused
MAX_STEPS = 2_000_000  # about 15-30 s of rollout on one core; refused beyond
SINK_TOLERANCE_M = 1e-3  # centre this far below its resting height: through or off the floor
TIP_LIMIT_RAD = math.radians(45.0)  # turned this far the box is going over (it lands on a side past 76 deg)
ROCK_NOTE_RAD = math.radians(10.0)  # turned this far from flat: still conveyed, but not the theory's flat part
STEADY_TOL_REL = 0.1  # the window's halves' speeds within 10 % of the gross (|forward| + |back|) speed = steady
STEADY_TOL_M_S = 1e-3  # floor of that tolerance: a sticking part's halves differ by creep only
SPEED_SIZING_STEPS = 200  # steps per cycle of the theory run that sizes the track (sizing only)
SIZING_WINDOWS = 40  # at most this many theory windows for the sizing run
MAX_SETTLE_CYCLES = 300  # settle no longer than this where the theory's hopping never repeats exactly (50 g,
# 1000 Hz: the theory takes 75 periods; cut at 60 the MuJoCo window was not steady, 63.5 vs 56.2 mm/s)


class ConveyRefused(InputError):
    """The straight segment cannot measure this drive; the message says why (CLI: exit 2)."""


@dataclass(frozen=True)
class ConveyPlan:
    """How one drive setting is measured (all from the theory and the drive, before any MuJoCo step).

    Attributes:
        timestep_s: MuJoCo timestep, s.
        timeconst_s: contact solref time constant (damping ratio 1), s.
        steps_per_period: timesteps per drive period (an integer: the period is a whole number of steps).
        cycles: periods simulated; measure_cycles: the last periods measured (whole flights).
        track_length_m: floor length; start_x_m: the part's start, track x (m).
        expected_speed_m_s: the theory's speed at the nominal drive (sizing; coarse integration).
        stroke_m: the track's displacement amplitude along the vibration line, A / omega^2 (m).  Not a
            limit: the part is measured relative to the track, which carries it.
        steps: total MuJoCo steps.
        window_cycles: the theory's flight window (periods that hold whole flights).
    """

    timestep_s: float
    timeconst_s: float
    steps_per_period: int
    cycles: int
    measure_cycles: int
    track_length_m: float
    start_x_m: float
    expected_speed_m_s: float
    stroke_m: float
    steps: int
    window_cycles: int = 1


def plan_conveying(
    accel_g: float,
    freq_hz: float,
    angle_rad: float,
    slope_rad: float,
    mu: float,
    *,
    cycles: int = 50,
    measure_cycles: int = 20,
    timestep_s: float | None = None,
    timeconst_s: float | None = None,
) -> ConveyPlan:
    """Plan the straight-segment measurement of one drive setting, or raise :class:`ConveyRefused`.

    ``timestep_s``/``timeconst_s`` None: chosen from the frequency (module docstring); given (a
    caller's regime): checked for :data:`MIN_STEPS_PER_PERIOD` steps per period.
    """
    if not (freq_hz > 0 and math.isfinite(freq_hz)):
        raise ConveyRefused(f"the drive frequency must be positive and finite, got {freq_hz!r} Hz")
    if measure_cycles < 1 or cycles < 2:
        raise ConveyRefused(f"need cycles >= 2 and measure_cycles >= 1, got {cycles} and {measure_cycles}")
    period = 1.0 / freq_hz
    if bool(conveying.runaway(slope_rad, mu)):
        raise ConveyRefused(
            f"no steady conveying to measure: the slope ({math.degrees(abs(slope_rad)):.2f} deg) is steeper "
            f"than the friction angle ({math.degrees(math.atan(mu)):.2f} deg), the part slides away"
        )
    if bool(conveying.frictionless(slope_rad, mu)):
        raise ConveyRefused("no steady conveying to measure: mu = 0 on a level track gives no tangential force")
    tc = min(MAX_TIMECONST_S, period / PERIOD_PER_TIMECONST) if timeconst_s is None else float(timeconst_s)
    if timestep_s is None:
        per = int(math.ceil(period / (tc / STEPS_PER_TIMECONST)))
        dt = period / per
    else:
        dt = float(timestep_s)
        per = int(round(period / dt))
        if per < MIN_STEPS_PER_PERIOD:
            raise ConveyRefused(
                f"{per} timesteps of {dt:g} s per {freq_hz:g} Hz period: at least {MIN_STEPS_PER_PERIOD} are needed "
                f"to resolve the stick-slip and flight phases (pass no timestep to have it chosen from the frequency)"
            )
        if abs(per * dt - period) > 1e-3 * dt:
            raise ConveyRefused(
                f"the {freq_hz:g} Hz period ({period:g} s) is not a whole number of {dt:g} s steps: "
                f"whole-period windows would drift in phase"
            )
    theory = conveying.steady_state(
        accel_g, freq_hz, angle_rad, slope_rad, mu, steps_per_cycle=SPEED_SIZING_STEPS, max_cycles=SIZING_WINDOWS
    )
    win = int(theory.window_cycles)
    meas = max(int(measure_cycles), 2 * win if win > 1 else 0)
    # settle at least as long as the theory took from the same start (at rest on the track, phase 0)
    total = max(int(cycles), min(int(theory.cycles_run), MAX_SETTLE_CYCLES) + meas)
    v = float(theory.speed_m_s)
    duration = total * period
    # the part's excursion relative to the track over the run: the theory's transient (which can run
    # backwards first), then its steady speed for the rest of the run.  Hopping: MuJoCo's landings lie
    # between the Coulomb-impact and the frictionless-impact theories, so both bound the excursion.
    runs = [theory]
    if str(theory.motion) == "hop":
        runs.append(
            conveying.steady_state(
                accel_g,
                freq_hz,
                angle_rad,
                slope_rad,
                mu,
                steps_per_cycle=SPEED_SIZING_STEPS,
                max_cycles=SIZING_WINDOWS,
                impact="smooth",
            )
        )
    lo = hi = 0.0
    for r in runs:
        end = float(r.disp_end_m) + float(r.speed_m_s) * max(duration - r.cycles_run * period, 0.0)
        lo = min(lo, TRAVEL_SAFETY * min(float(r.disp_min_m), end))
        hi = max(hi, TRAVEL_SAFETY * max(float(r.disp_max_m), end))
    free_end = END_MARGIN_M + COUPON_HALF_M[0]
    length = max(MIN_TRACK_M, hi - lo + 2 * free_end)
    if length > MAX_TRACK_M:
        raise ConveyRefused(
            f"the part would travel about {hi - lo:.1f} m relative to the track in {total} periods "
            f"({duration:.2f} s at a theory speed of {abs(v):.3g} m/s, with a {TRAVEL_SAFETY:g}x margin): more than "
            f"the {MAX_TRACK_M:g} m the straight segment is built to (fewer cycles or a higher frequency)"
        )
    steps = per * total
    if steps > MAX_STEPS:
        raise ConveyRefused(
            f"{steps} MuJoCo steps ({total} periods of {per} steps of {dt:.3g} s) exceed the {MAX_STEPS} "
            f"the measurement allows (a {freq_hz:g} Hz drive needs {duration:.1f} s of simulated time)"
        )
    start = -(hi + lo) / 2  # the excursion centred on the track
    omega = 2 * math.pi * freq_hz
    return ConveyPlan(
        timestep_s=dt,
        timeconst_s=tc,
        steps_per_period=per,
        cycles=total,
        measure_cycles=meas,
        track_length_m=length,
        start_x_m=start,
        expected_speed_m_s=v,
        stroke_m=accel_g * G / omega**2,
        steps=steps,
        window_cycles=win,
    )


def _box_floor(root, track: BowlTrack, length_m: float) -> None:
    """Replace the mesh floor slab of ``build_straight`` (untrapped) by a box primitive of the same extent."""
    mesh = root.find("geom", "floor0_collision")
    cls = mesh.dclass
    mesh.remove()
    h = track.floor_thickness_m
    root.find("body", "track").add(
        "geom",
        name="floor_box_collision",
        type="box",
        size=[length_m / 2, track.width_m / 2, h / 2],
        pos=[0.0, track.width_m / 2, -h / 2],
        dclass=cls,
    )


def conveying_scene(
    plan: ConveyPlan, track: BowlTrack, drive: Drive, slope_rad: float, regime=None, *, offset_m: float = 0.0
):
    """The planned straight segment (box floor of the plan's length, the plan's timestep and contact time
    constant) with the coupon ``coupon`` at the plan's start (+ ``offset_m`` along x, |offset| at most
    :data:`END_MARGIN_M`); an ``mjcf.RootElement``.  ``track.mu`` is the friction used."""
    if abs(offset_m) > END_MARGIN_M:
        raise ValueError(f"offset_m {offset_m} beyond the track's end margin {END_MARGIN_M} m")
    root = build_straight(
        track=track, drive=drive, slope_rad=slope_rad, length_m=plan.track_length_m, regime=_regime(regime, plan)
    )
    _box_floor(root, track, plan.track_length_m)
    add_coupon(root, "coupon", track=track, slope_rad=slope_rad, size_m=COUPON_HALF_M, x_m=plan.start_x_m + offset_m)
    return root


def start_at_rest_on_track(plant: BowlPlant, name: str = "coupon") -> None:
    """Start the drive (phase 0) with part ``name`` moving with the track (no initial slip)."""
    plant.start_drive()
    adr = plant.model.jnt_dofadr[plant.model.joint(f"{name}_free").id]
    plant.data.qvel[adr : adr + 3] = plant.axis_world * float(plant.drive.sdot(np.array(plant.data.time)))


def _regime(regime, plan: ConveyPlan):
    """``regime`` (None: ``feedsim.contact.bowl.BOWL_TRACK``) with the plan's timestep and contact time constant."""
    from feedsim.contact.bowl import BOWL_TRACK

    base = BOWL_TRACK if regime is None else regime
    contacts = tuple(replace(c, solref=(plan.timeconst_s, 1.0)) for c in base.contacts)
    solver = replace(base.solver, timestep_s=plan.timestep_s)
    return replace(base, solver=solver, contacts=contacts, name=f"{base.name}-period-scaled")


def off_track_reason(pos: np.ndarray, quat: np.ndarray, dt: float, track: BowlTrack, length_m: float) -> str | None:
    """Why the run is not a measurement of conveying (None: it is).  ``pos`` (n, 3) part centre in the
    track frame, ``quat`` (n, 4) wxyz relative to the track frame, one row per step."""
    half = COUPON_HALF_M
    x, y, z = pos[:, 0], pos[:, 1], pos[:, 2]
    cos_tip = 1.0 - 2.0 * (quat[:, 1] ** 2 + quat[:, 2] ** 2)  # part z axis . track normal
    checks = (
        (np.abs(x) > length_m / 2, "its centre passed the end of the {L:.2f} m track"),
        ((y < 0.0) | (y > track.width_m), "its centre left the {w:.0f} mm floor sideways (y = {y:.1f} mm)"),
        (z < half[2] - SINK_TOLERANCE_M, "it fell (its centre {dz:.1f} mm below its resting height)"),
        (cos_tip < math.cos(TIP_LIMIT_RAD), "it tipped over (turned more than {tip:.0f} deg from flat)"),
    )
    first = [(int(np.argmax(bad)), msg) for bad, msg in checks if bad.any()]
    if not first:
        return None
    k, msg = min(first)
    text = msg.format(
        L=length_m, w=track.width_m * 1e3, y=y[k] * 1e3, dz=(half[2] - z[k]) * 1e3, tip=math.degrees(TIP_LIMIT_RAD)
    )
    return f"the part left the track at t = {k * dt:.3f} s: {text}; at ({x[k]:.3f}, {y[k]:.4f}, {z[k]:.4f}) m"


def measure_conveying(
    settings: list[tuple[float, float, float, float, float]],
    *,
    track: BowlTrack = TRACK,
    cycles: int = 50,
    measure_cycles: int = 20,
    regime=None,
    on_refused: str = "raise",
) -> list[dict]:
    """Convey the flat box part on the straight track for each (accel_g, freq_hz, angle_rad, slope_rad, mu).

    Each setting is planned first (:func:`plan_conveying`): ``cycles`` and ``measure_cycles`` are
    minimums (raised to hold whole flights), the track length, start, timestep and contact time
    constant come from the plan.  ``regime`` None: ``BOWL_TRACK`` with the plan's timestep and time
    constant; a caller's regime gets them too (its other settings kept).

    ``on_refused``: ``raise`` (:class:`ConveyRefused`) or ``mark`` (the row says ``valid`` False with the
    ``reason``, the measured fields None).

    Returns per setting: ``speed_m_s`` (mean over the last
    ``measure_cycles`` periods, relative to the track), ``motion`` (stick/slide/hop), ``jump_m`` (mean
    relative displacement per flight), ``slide_m`` (forward slide in contact per period, when hopping),
    ``flight_fraction``, ``max_rise_m``, ``accel_g_measured`` (the track's realised amplitude),
    ``wall_s``, ``steps``, ``valid`` (bool), ``reason`` (None when valid), ``timestep_s``,
    ``steps_per_period``, ``contact_timeconst_s``, ``cycles``, ``measure_cycles``, ``track_length_m``,
    ``start_x_m``, ``stroke_m``, ``max_tilt_rad`` (largest turn from flat over the run),
    ``speed_first_half_m_s``/``speed_second_half_m_s`` and ``steady`` (the window's halves agree within
    :data:`STEADY_TOL_REL` of ``gross_speed_m_s``, the mean of |dx/dt|; not steady makes the row invalid),
    ``speed_stderr_m_s`` (standard error of the speed from its per-window advances: the sliding on a
    slope is not exactly periodic, its net advance a small difference of forward and back slides),
    ``notes`` (list of str: the part rocked).

    The defaults (50 cycles, the last 20 measured; the old measurement's 40 and 10) halve the
    speed's scatter on the slope (per-cycle advances 8.6-13.5 mm/s at 2 g, 30 Hz, 3 degrees).
    """
    from feedsim.contact.bowl import FLIGHT_THRESHOLD_M

    if on_refused not in ("raise", "mark"):
        raise ValueError(f"on_refused must be 'raise' or 'mark', got {on_refused!r}")
    out = []
    for a_g, f, psi, slope, mu in settings:
        a_g, f, psi, slope, mu = (float(v) for v in (a_g, f, psi, slope, mu))
        head = {"accel_g": a_g, "freq_hz": f, "angle_rad": psi, "slope_rad": slope, "mu": mu}
        try:
            plan = plan_conveying(a_g, f, psi, slope, mu, cycles=cycles, measure_cycles=measure_cycles)
        except ConveyRefused as exc:
            if on_refused == "raise":
                raise
            out.append({**head, **dict.fromkeys(_MEASURED), "valid": False, "reason": str(exc), "notes": []})
            continue
        out.append({**head, **_run(plan, track, a_g, f, psi, slope, mu, regime, FLIGHT_THRESHOLD_M)})
    return out


_MEASURED = (
    "speed_m_s",
    "motion",
    "jump_m",
    "slide_m",
    "flight_fraction",
    "max_rise_m",
    "accel_g_measured",
    "wall_s",
    "steps",
    "timestep_s",
    "steps_per_period",
    "contact_timeconst_s",
    "cycles",
    "measure_cycles",
    "track_length_m",
    "start_x_m",
    "stroke_m",
    "max_tilt_rad",
    "speed_first_half_m_s",
    "speed_second_half_m_s",
    "steady",
    "gross_speed_m_s",
    "speed_stderr_m_s",
)


def _run(plan: ConveyPlan, track: BowlTrack, a_g, f, psi, slope, mu, regime, flight_threshold_m) -> dict:
    trk = replace(track, mu=mu)
    drive = Drive(a_g, f, psi)
    plant = BowlPlant.from_root(conveying_scene(plan, trk, drive, slope, regime), drive=drive)
    start_at_rest_on_track(plant)
    dt = plant.model.opt.timestep
    per, nstep, nm = plan.steps_per_period, plan.steps, plan.measure_cycles * plan.steps_per_period
    t0 = time.perf_counter()
    sens = plant.rollout(plant.controls(nstep))
    wall = time.perf_counter() - t0
    pos = sens[:, plant.sensor_slice("coupon_pos")]
    quat = sens[:, plant.sensor_slice("coupon_quat")]
    s = sens[:, plant.sensor_slice("track_s")][:, 0]
    reason = off_track_reason(pos, quat, dt, trk, plan.track_length_m)
    x = pos[:, 0]
    i0 = nstep - nm - 1
    speed = (x[-1] - x[i0]) / (nm * dt)
    mid = i0 + (nm // 2)
    z = pos[nstep - nm :, 2] - COUPON_HALF_M[2]
    fly = z > flight_threshold_m
    xl = x[i0:]
    dx = np.diff(xl)
    flights = _segments(fly)
    jumps = [xl[b] - xl[a] for a, b in flights if b < len(fly)]
    moving = np.abs(dx / dt) > 1e-3
    hop = fly.mean() > MOTION_SHARE
    slide_fwd = float(np.sum(np.where(~fly & (dx > 0), dx, 0.0))) / plan.measure_cycles
    cos_tip = np.clip(1.0 - 2.0 * (quat[:, 1] ** 2 + quat[:, 2] ** 2), -1.0, 1.0)
    tilt = float(np.arccos(cos_tip.min()))
    v1 = float((x[mid] - x[i0]) / ((mid - i0) * dt))
    v2 = float((x[-1] - x[mid]) / ((nstep - 1 - mid) * dt))
    gross = float(np.sum(np.abs(dx))) / (nm * dt)  # forward and backward motion alike, m/s
    steady = abs(v2 - v1) <= max(STEADY_TOL_REL * gross, STEADY_TOL_M_S)
    if reason is None and not steady:
        reason = (
            f"not steady: the measured window's halves convey at {v1 * 1e3:.2f} and {v2 * 1e3:.2f} mm/s, more "
            f"than {100 * STEADY_TOL_REL:.0f} % of the part's gross motion ({gross * 1e3:.2f} mm/s) apart, after "
            f"{plan.cycles - plan.measure_cycles} periods"
        )
    # per-window advances (a window holds whole flights): the speed's standard error over the window
    wp = plan.window_cycles * per
    adv = np.diff(xl[::wp]) / (wp * dt)
    stderr = float(np.std(adv, ddof=1) / np.sqrt(len(adv))) if len(adv) > 1 else float("nan")
    notes = []
    if tilt > ROCK_NOTE_RAD and reason is None:
        notes.append(
            f"the part rocked up to {math.degrees(tilt):.1f} deg from flat (landing on an edge): the theory's "
            f"part stays flat"
        )
    return {
        "speed_m_s": float(speed),
        "motion": motion_form(fly, moving),
        "jump_m": float(np.mean(jumps)) if (hop and jumps) else 0.0,
        "slide_m": slide_fwd if hop else 0.0,
        "flight_fraction": float(fly.mean()),
        "max_rise_m": float(z.max()),
        "accel_g_measured": realised_accel_g(s[nstep - nm :], dt, f),
        "wall_s": wall,
        "steps": nstep,
        "valid": reason is None,
        "reason": reason,
        "timestep_s": float(dt),
        "steps_per_period": per,
        "contact_timeconst_s": plan.timeconst_s,
        "cycles": plan.cycles,
        "measure_cycles": plan.measure_cycles,
        "track_length_m": plan.track_length_m,
        "start_x_m": plan.start_x_m,
        "stroke_m": plan.stroke_m,
        "max_tilt_rad": tilt,
        "speed_first_half_m_s": v1,
        "speed_second_half_m_s": v2,
        "steady": bool(steady),
        "gross_speed_m_s": gross,
        "speed_stderr_m_s": stderr,
        "notes": notes,
    }
