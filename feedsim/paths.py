"""Where the repository's data folders live.

feedsim is installed editable (``pip install -e .``) from its repository, so the
model and scenario folders sit beside the package.  ``FEEDSIM_ROOT`` overrides
the repository root, e.g. for an installed copy with its own data.
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(os.environ.get("FEEDSIM_ROOT", Path(__file__).resolve().parent.parent))
MODELS_DIR = REPO_ROOT / "models"
SCENARIOS_DIR = REPO_ROOT / "scenarios"
RECORDINGS_DIR = REPO_ROOT / "recordings"
CACHE_DIR = Path(os.environ.get("FEEDSIM_CACHE", REPO_ROOT / ".cache"))


def scene_path(device: str) -> Path:
    """Path of ``models/<device>/scene.xml`` (not checked for existence)."""
    return MODELS_DIR / device / "scene.xml"
