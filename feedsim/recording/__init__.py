"""MCAP recordings of feedsim runs (format: ``docs/recording-format.md``)."""

from feedsim.recording.reader import Recording, read_recording
from feedsim.recording.writer import Recorder

__all__ = ["Recorder", "Recording", "read_recording"]
