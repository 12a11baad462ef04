"""feedsim: a MuJoCo testbed for sensorless, nonprehensile parts feeding."""

__version__ = "0.1.0"
