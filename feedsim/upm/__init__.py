"""Universal Planar Manipulator (UPM): a horizontally vibrating plate that feeds parts by friction.

Pure modules (no MuJoCo import): :mod:`feedsim.upm.theory` (mean Coulomb force of two
sinusoids, Reznik & Canny §5), :mod:`feedsim.upm.jets` (the jet velocity field, eq. 4, and
its averaged force map, eq. 2), :mod:`feedsim.upm.rotations` (the earlier rotations
method).  MuJoCo-side: :mod:`feedsim.upm.contact` (contact/solver settings) and
:mod:`feedsim.upm.gauge` (the force gauge).  Import the submodule you need; this package
imports nothing heavy.
"""
