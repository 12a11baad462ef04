"""Screenshots of the real Rerun viewer, headless: Xvfb + Mesa's software Vulkan (lavapipe).

``rerun --renderer vulkan --window-size WxH --screenshot-to OUT.png REC.rrd`` opens the
recording with its blueprint, renders it and quits.  Under Xvfb there is no window manager:
the window sits at the screen's top-left and the pointer at the screen's centre, where it would
hover over a view (tooltip, highlight).  The virtual screen is therefore made only
:data:`SCREEN_HEIGHT_PX` pixels high: the pointer rests on the viewer's top bar, and the
window, larger than the screen, still renders in full.  The viewer runs with ``RUST_LOG=error``
(unless set): its warnings and notes would otherwise cover the plots as notification toasts.

Needs the Debian packages ``xvfb`` (``xvfb-run``, ``Xvfb``) and ``mesa-vulkan-drivers``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

LAVAPIPE_ICDS = (
    "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json",
    "/usr/share/vulkan/icd.d/lvp_icd.aarch64.json",
    "/usr/share/vulkan/icd.d/lvp_icd.json",
)
SCREEN_HEIGHT_PX = 40  # the pointer (screen centre) lands on the top bar (see module docstring)
DEFAULT_WINDOW = (1600, 1000)


def rerun_executable() -> str | None:
    """The ``rerun`` viewer next to the running interpreter, else on PATH."""
    return shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")


def lavapipe_icd() -> str | None:
    """Path of Mesa's software Vulkan driver manifest, if installed."""
    return next((p for p in LAVAPIPE_ICDS if Path(p).is_file()), None)


def missing_tools() -> list[str]:
    """What a headless screenshot needs and is not installed (empty when all is there)."""
    missing = []
    if shutil.which("xvfb-run") is None or shutil.which("Xvfb") is None:
        missing.append("xvfb-run/Xvfb (Debian package xvfb)")
    if lavapipe_icd() is None:
        missing.append("Mesa lavapipe Vulkan driver (Debian package mesa-vulkan-drivers)")
    if rerun_executable() is None:
        missing.append("rerun viewer (pip install rerun-sdk)")
    return missing


def screenshot(rrd: Path | str, png: Path | str, *, window=DEFAULT_WINDOW, timeout_s: float = 180.0) -> Path:
    """Render ``rrd`` in the Rerun viewer and save the picture to ``png``.

    Raises:
        RuntimeError: a tool is missing, or the viewer failed or wrote no picture (its log attached).
    """
    missing = missing_tools()
    if missing:
        raise RuntimeError("cannot take a viewer screenshot, missing: " + "; ".join(missing))
    png = Path(png)
    png.unlink(missing_ok=True)
    # The viewer shows its log's warnings and notes as toasts over the plots (software rasterizer,
    # container, graphics backend): errors only, unless the caller chose a log level.
    env = {"RUST_LOG": "error", **os.environ, "VK_ICD_FILENAMES": lavapipe_icd(), "RERUN_ANALYTICS": "0"}
    w, h = window
    cmd = [
        "xvfb-run", "-a", "-s", f"-screen 0 {max(w, 640)}x{SCREEN_HEIGHT_PX}x24",
        rerun_executable(), "--renderer", "vulkan", "--window-size", f"{w}x{h}",
        "--screenshot-to", str(png), str(rrd),
    ]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, env=env)
    if r.returncode != 0 or not png.is_file():
        raise RuntimeError(f"rerun screenshot failed (exit {r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return png


def readme_image(png: Path | str, out: Path | str, *, width: int = 1200, colors: int = 128) -> Path:
    """A small copy of a screenshot for the README: ``width`` pixels wide, ``colors``-colour PNG."""
    from PIL import Image

    img = Image.open(png).convert("RGB")
    img = img.resize((width, round(img.height * width / img.width)), Image.Resampling.LANCZOS)
    img = img.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out, optimize=True)
    return out
