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
    pieces = helix.ramp_pieces(TRACK, TRAP)
    # the floor point just inside the gap (track frame at the trap: x = -1 mm, y = 10 mm) is in no piece's plan
    r, th = helix.developed_to_polar(TRACK, np.array([-0.001, 0.010]), TRAP.theta_rad)
    x, y = r * np.cos(th), r * np.sin(th)
    import shapely.geometry as sg

    inside = [sg.MultiPoint(p[:, :2]).convex_hull.contains(sg.Point(x, y)) for p in pieces]
    psi = np.arctan2(0.010, 0.0 + 0.001)
    assert TRAP.alpha < psi < TRAP.beta  # the probe point is over the trap
    assert not any(inside)
    # and a floor point well upstream is covered
    r2, th2 = helix.developed_to_polar(TRACK, np.array([-0.15, 0.010]), TRAP.theta_rad)
    assert any(
        sg.MultiPoint(p[:, :2]).convex_hull.contains(sg.Point(r2 * np.cos(th2), r2 * np.sin(th2))) for p in pieces
    )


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
