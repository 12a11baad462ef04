"""MuJoCo side of feedsim: scene composition, the stepping loop, divergence checks."""

import os

# Headless rendering: EGL unless the user chose a backend (dm_control reads this on import).
os.environ.setdefault("MUJOCO_GL", "egl")
