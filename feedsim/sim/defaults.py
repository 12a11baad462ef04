"""Defaults of the stepping loop that the command line shows without importing MuJoCo."""

DEFAULT_TF_RATE_HZ = 100.0  # recording frame rate in simulated time; divergence is checked at every frame
