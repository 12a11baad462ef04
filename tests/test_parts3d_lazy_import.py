"""``feedsim.parts3d`` loads trimesh only when a part is used (``feedsim --help`` stays light)."""

from __future__ import annotations

import subprocess
import sys


def test_parser_and_limits_do_not_import_trimesh():
    code = (
        "import sys; from feedsim.cli import build_parser; build_parser(); import feedsim.parts3d.limits; "
        "print('trimesh' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_package_names_still_resolve():
    import feedsim.parts3d as p3

    assert p3.load_part3d("box").name == "box" and "box" in p3.builtin_names()
    assert isinstance(p3.load_part3d("box"), p3.Part3D)
