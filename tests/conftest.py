"""Shared test set-up: headless rendering and a scratch recordings folder."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def feedsim_cmd() -> list[str]:
    """The CLI as a subprocess command (the same interpreter as the tests)."""
    return [sys.executable, "-m", "feedsim"]
