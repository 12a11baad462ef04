"""MuJoCo side of feedsim: scene composition, the stepping loop, divergence checks, the Plant.

:mod:`~feedsim.sim.scene` loads ``models/<device>/scene.xml`` and composes parts into it;
:mod:`~feedsim.sim.simulation` steps and records it; :mod:`~feedsim.sim.plant` gives a device
named access, its full state and the one open-loop rollout path; :mod:`~feedsim.sim.force_fields`
applies averaged planar force fields through ``xfrc_applied``.  Nothing here imports a
device package.
"""

import os

# Headless rendering: EGL unless the user chose a backend (dm_control reads this on import).
os.environ.setdefault("MUJOCO_GL", "egl")
