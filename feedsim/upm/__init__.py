"""Universal Planar Manipulator (UPM): a horizontally vibrating plate that feeds parts by friction.

Pure modules (no MuJoCo import; ``lint-imports`` checks it): :mod:`~feedsim.upm.theory` (mean
Coulomb force of two sinusoids, Reznik & Canny §5), :mod:`~feedsim.upm.jets` (the jet velocity
field, eq. 4, and its averaged force map, eq. 2), :mod:`~feedsim.upm.rotations` (the earlier
rotations method), :mod:`~feedsim.upm.plate` and :mod:`~feedsim.upm.discs` (plate and part
values), :mod:`~feedsim.upm.trajectory` and :mod:`~feedsim.upm.feedforward` (the plate
controller), :mod:`~feedsim.upm.predictions` (Coulomb predictions of applied jets),
:mod:`~feedsim.upm.sort_planner` (the sort's goals, with detours around oncoming chips).

MuJoCo side: :mod:`~feedsim.upm.plant` (:class:`~feedsim.upm.plant.UpmPlant`, a
:class:`feedsim.sim.plant.Plant`), :mod:`~feedsim.upm.parts` (scene and parts),
:mod:`~feedsim.upm.calibration`, :mod:`~feedsim.upm.manipulator` (round-robin jets),
:mod:`~feedsim.upm.rotations_plant`, :mod:`~feedsim.upm.crosstalk_study`, the force gauge
(:mod:`~feedsim.upm.gauge`, :mod:`~feedsim.upm.gauge_scene`, :mod:`~feedsim.upm.gauge_drive`,
:mod:`~feedsim.upm.jet_map`).  Scenario support: :mod:`~feedsim.upm.runs`.  Contact regimes:
:mod:`feedsim.contact.upm`.  Import the submodule you need; this package imports nothing heavy.
"""
