"""The helical bowl model: geometry (trimesh + manifold3d trap cut, exact convex pieces) and its drive."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.bowl import helix
from feedsim.bowl import plant as bp
from feedsim.bowl.track import TRACK

TRAP = helix.HelixTrap(np.deg2rad(200.0), 0.4756, 2.7942)


def test_visual_ramp_is_watertight_and_the_pit_is_cut():
    plain = helix.ramp_visual(TRACK)
    cut = helix.ramp_visual(TRACK, TRAP)
    assert plain.is_watertight and cut.is_watertight
    removed = plain.volume - cut.volume
    # the pit removes the V (apex on the wall, both edges across the 45 mm track) through the ramp's
    # height there (~21-23 mm at 200 deg): between half and twice V-area x 22 mm (the V is cut wider
    # than the track and the helix curves it)
    w = TRACK.width_m
    v_area = 0.5 * w * w * (1 / np.tan(TRAP.alpha) - 1 / np.tan(TRAP.beta))
    assert 0.5 * v_area * 0.022 < removed < 2.0 * v_area * 0.022


def test_collision_pieces_leave_the_trap_open():
    import shapely.geometry as sg

    pieces = helix.ramp_pieces(TRACK, TRAP)
    hulls = [sg.MultiPoint(p[:, :2]).convex_hull for p in pieces]
    # floor points just inside the gap (trap frame: x = -1 mm, y = 10 mm; x = +20 mm, y = 20 mm) are in no
    # piece's plan, points just outside either edge are
    for x, y, over in ((-0.001, 0.010, True), (0.020, 0.020, True), (-0.030, 0.010, False), (0.060, 0.010, False)):
        psi = np.arctan2(y, -x)
        assert (TRAP.alpha < psi < TRAP.beta) == over
        X, Y = helix.trap_to_plan(TRACK, TRAP, np.array([x, y]))
        assert any(h.contains(sg.Point(X, Y)) for h in hulls) != over, (x, y)
    # and a floor point well upstream is covered
    r2, th2 = helix.developed_to_polar(TRACK, np.array([-0.15, 0.010]), TRAP.theta_rad)
    assert any(h.contains(sg.Point(r2 * np.cos(th2), r2 * np.sin(th2))) for h in hulls)


def test_trap_wall_is_a_chord_and_the_apex_lies_on_it():
    """The straight wall insert: at the floor's height its inner face is the chord wall_half_m either side
    of the apex (the trap frame's x axis, the designs' straight wall), leaning back by the floor's tilt
    (wall and floor at a right angle, as on the straight track); the lead-in wedges stay behind a line
    from the round wall to the chord."""
    piece = helix.trap_wall_piece(TRACK, TRAP)
    n = len(piece) // 2
    bot, top = piece[:n], piece[n:]
    z_f = float(helix.surface_z(TRACK, np.array(TRACK.radius_m), np.array(TRAP.theta_rad)))
    s = (z_f - bot[:, 2]) / (top[:, 2] - bot[:, 2])
    at_floor = helix.plan_to_trap(TRACK, TRAP, bot[:, :2] + s[:, None] * (top[:, :2] - bot[:, :2]))
    # at the floor every vertex lies behind the chord (y <= 0, to 0.1 mm: the arc is sampled 0.1 mm outside R)
    assert at_floor[:, 1].max() < 1e-4 + 1e-9
    ends = at_floor[np.abs(at_floor[:, 1]) < 2e-4, 0]
    assert ends.min() == pytest.approx(-TRAP.wall_half_m, abs=1e-4)
    assert ends.max() == pytest.approx(TRAP.wall_half_m, abs=1e-4)
    # the face leans back (away from the track, -y) by the tilt
    dy = helix.plan_to_trap(TRACK, TRAP, top[:, :2])[:, 1] - helix.plan_to_trap(TRACK, TRAP, bot[:, :2])[:, 1]
    assert np.allclose(np.arctan2(-dy, top[:, 2] - bot[:, 2]), TRACK.tilt_rad, atol=1e-9)
    # the chord stands its sagitta R (1 - cos d) inside the round wall at the apex (9 mm < the track's 45 mm)
    o, _, _ = helix.trap_frame_xy(TRACK, TRAP)
    sag = TRACK.radius_m - np.hypot(*o)
    d = np.arcsin(TRAP.wall_half_m / TRACK.radius_m)
    assert sag == pytest.approx(TRACK.radius_m * (1 - np.cos(d)), rel=1e-9)
    # lead-in: at the floor no wedge reaches past the line from its round-wall end to its chord end
    p1 = np.array(
        [helix.LEADIN_FROM_M, TRACK.radius_m * (np.cos(d) - np.cos(np.arcsin(helix.LEADIN_FROM_M / TRACK.radius_m)))]
    )
    q = np.array([helix.LEADIN_TO_M, 0.0])
    normal = np.array([-(q - p1)[1], (q - p1)[0]])  # points into the track (+y side of the line)
    for w in helix.trap_leadin_pieces(TRACK, TRAP):
        k = len(w) // 2
        sw = (z_f - w[:k, 2]) / (w[k:, 2] - w[:k, 2])
        fl = helix.plan_to_trap(TRACK, TRAP, w[:k, :2] + sw[:, None] * (w[k:, :2] - w[:k, :2]))
        assert np.all((fl - p1) @ normal <= 1e-9)


def test_zones():
    """zone_of on hand-placed points: the axis, under the shelf at the wall, on the helix, on the trap,
    past it, and 20 mm under the track over the trap."""
    R, W = TRACK.radius_m, TRACK.width_m
    lo, hi = helix.trap_span(TRACK, TRAP)
    r = R - 0.01

    def z_on(th: float, dz: float = 0.008) -> float:
        return float(helix.surface_z(TRACK, np.array(r), np.array(th))) + dz

    assert helix.zone_of(TRACK, TRAP, 0.0, 0.0, 0.03) == "centre"
    assert helix.zone_of(TRACK, TRAP, R - W - 0.004, 1.0, 0.01) == "centre"
    assert helix.zone_of(TRACK, TRAP, r, lo - 0.1, z_on(lo - 0.1)) == "helix"
    assert helix.zone_of(TRACK, TRAP, r, TRAP.theta_rad, z_on(TRAP.theta_rad)) == "trap"
    assert helix.zone_of(TRACK, TRAP, r, hi + 0.05, z_on(hi + 0.05)) == "past_trap"
    assert helix.zone_of(TRACK, TRAP, r, TRAP.theta_rad, z_on(TRAP.theta_rad, -0.02)) == "pit"
    th_shelf = np.deg2rad(260.0)  # the shelf part of the track (surface above 25 mm), trap at 200 deg
    assert helix.zone_of(TRACK, TRAP, r, th_shelf, 0.008) == "wall_bottom"


def test_helical_drive_realises_the_vibration_line():
    """Twist and lift follow the in-phase sinusoids whose resultant at the wall is A along psi + helix angle."""
    from feedsim.contact.bowl import BOWL_TRACK

    drive = bp.Drive(2.5, 20.0, np.deg2rad(20.0))
    plant = bp.HelixBowlPlant.from_root(bp.build_bowl(trap=TRAP, regime=BOWL_TRACK), drive=drive)
    plant.start_drive()
    dt = plant.model.opt.timestep
    n = int(round(3 / (drive.freq_hz * dt)))
    sens = plant.rollout(plant.controls(n))
    tw = sens[:, plant.sensor_slice("bowl_twist")][:, 0]
    lf = sens[:, plant.sensor_slice("bowl_lift")][:, 0]
    a_t = bp.realised_accel_g(tw, dt, drive.freq_hz) * bp.G * TRACK.radius_m
    a_z = bp.realised_accel_g(lf, dt, drive.freq_hz) * bp.G
    assert np.hypot(a_t, a_z) / bp.G == pytest.approx(drive.accel_g, rel=0.01)
    assert np.arctan2(a_z, a_t) == pytest.approx(drive.angle_rad + TRACK.slope_rad, abs=0.01)


@pytest.mark.parametrize("theta_deg", [200.0, 270.0])
def test_collision_pieces_cover_the_whole_track_but_the_pit(theta_deg):
    """4000 random points of the track's plan: every point off the pit lies in a collision piece, no
    point of the pit does (the pit: the V in the trap frame between the x where its edges reach y = W).
    Catches the curving track running into the V's extension far from the trap."""
    import shapely.geometry as sg
    from shapely.ops import unary_union

    trap = helix.HelixTrap(np.deg2rad(theta_deg), 0.6283, 2.7705)
    union = unary_union([sg.MultiPoint(p[:, :2]).convex_hull for p in helix.ramp_pieces(TRACK, trap)])
    R, W = TRACK.radius_m, TRACK.width_m
    rng = np.random.default_rng(1)
    th = rng.uniform(0.01, helix.ramp_end(TRACK) - 0.01, 4000)
    r = rng.uniform(R - W + 0.001, R - 0.001, 4000)
    XY = np.c_[r * np.cos(th), r * np.sin(th)]
    t = helix.plan_to_trap(TRACK, trap, XY)
    psi = np.arctan2(t[:, 1], -t[:, 0])
    x_l, x_r = -W / np.tan(trap.alpha), -W / np.tan(trap.beta)
    pit = (psi > trap.alpha) & (psi < trap.beta) & (t[:, 0] > x_l) & (t[:, 0] < x_r) & (t[:, 1] < 0.1)
    covered = np.array([union.contains(sg.Point(*p)) for p in XY])
    # 1e-4 m of the pit's edges either way is the pieces' float tolerance: skip points that close
    margin = np.minimum.reduce(
        [
            np.abs(t[:, 0] * np.sin(trap.alpha) + t[:, 1] * np.cos(trap.alpha)),
            np.abs(t[:, 0] * np.sin(trap.beta) + t[:, 1] * np.cos(trap.beta)),
            np.abs(t[:, 0] - x_l),
            np.abs(t[:, 0] - x_r),
        ]
    )
    clear = margin > 1e-4
    assert pit.sum() > 200
    assert not np.any(covered & pit & clear)
    assert np.all(covered | pit | ~clear)
