"""Offline playback of feedsim recordings in Rerun."""
