"""The layer contracts of pyproject.toml ([tool.importlinter]) hold: ``lint-imports`` passes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

tomllib = pytest.importorskip("tomllib")  # Python >= 3.11

ROOT = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def test_contracts_cover_the_four_layer_rules():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    names = [c["name"] for c in config["contracts"]]
    assert len(names) == 4 and all(c["type"] == "forbidden" for c in config["contracts"])
    pure = next(c for c in config["contracts"] if "MuJoCo" in c["name"])
    assert {"mujoco", "dm_control"} <= set(pure["forbidden_modules"])


@pytest.mark.skipif(not LINT_IMPORTS.exists(), reason="import-linter not installed (pip install -e '.[test]')")
def test_lint_imports_passes():
    r = subprocess.run([str(LINT_IMPORTS), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
