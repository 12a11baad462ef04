"""The real Rerun viewer, headless: a screenshot of each device's replayed run, checked by its pixels.

``rerun --renderer vulkan --window-size 1600x1000 --screenshot-to shot.png REC.rrd`` runs under
Xvfb with Mesa's software Vulkan (:mod:`feedsim.playback.screenshot`); the picture is saved as
``recordings/viewer-<scenario>.png`` for a reviewer to look at.  Run alone: ``make viewer-test``.

Outside CI the test is skipped, with the reason, when Xvfb, Mesa's Vulkan driver or the viewer
is missing; in CI (``CI`` set to true) a missing tool fails it (``.ci/run`` installs them).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field

import numpy as np
import pytest

from feedsim.paths import RECORDINGS_DIR
from feedsim.playback.rerun_play import play
from feedsim.playback.screenshot import missing_tools, screenshot
from feedsim.runner import run_scenario

IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")

# Regions of the 1600x1000 window, as fractions of the picture (the blueprint puts the 3-D view
# in the left 3/5, below the 30-point top bar and above the time panel; views on the right).
VIEW3D = (slice(0.06, 0.95), slice(0.01, 0.58))
RIGHT = (slice(0.06, 0.95), slice(0.62, 0.99))
# The predicted pose's ghost outline and the planned paths (cyan) must show: a box's 12 edges
# at 1.5 points cover well over 1000 pixels at 2x scale; 300 is a safe floor.
MIN_GHOST_PIXELS = 300
# A predicted fate is a yellow point of 6 points radius (~450 pixels at 2x scale) with its yellow
# label; 200 is a safe floor.
MIN_FATE_PIXELS = 200


@dataclass(frozen=True)
class Case:
    """One device's recording and what its 3-D view must show.

    min_part_share: share of the 3-D view in the part's colour (orange: the drop-test part
    rgba 0.85 0.45 0.15, the UPM penny's copper).  min_plate_share: share in the plate's colour
    (None: not checked).
    """

    scenario: str
    seed: int
    overrides: dict = field(default_factory=dict)
    min_part_share: float = 0.0
    min_plate_share: float | None = None
    ghost: str = "outline"  # what the predictions draw: "outline" (pose ghosts), "fate" (a fate marker)
    min_view_std: float = 15.0  # contrast of the 3-D view (a blank view is one flat colour)


CASES = {
    # testbed, the demo's run (make demo: drop-test seed 7).  At 1.5 % of the 3-D view (~110 x 110
    # points of ~930 x 890) the part's faces and edges are plainly visible.
    "drop-test": Case("drop-test", 7, min_part_share=0.015),
    # upm: 3 s of the bowtie (16 jets).  The camera frames the whole plate (0.41 m square: over a
    # quarter of the view); three 19 mm pennies on it cover about 0.1 % (floor: 0.06 %).
    "upm-bowtie": Case(
        "upm-bowtie", 0, {"max_time_s": "3", "n_predict": "4"}, min_part_share=0.0006, min_plate_share=0.25
    ),
    # chladni: the R20 oriented by two squeezes (23 s simulated, ~8 s to run).  The camera looks
    # steeply down on the part and the first squeeze's ghost; the 20 x 24 mm part covers ~1.35 %
    # (floor 0.8 %).  The plate fills the view, so its contrast is lower (measured 15, floor 8).
    "chladni-orient": Case("chladni-orient", 0, min_part_share=0.008, min_view_std=8.0),
    # 1jag: six throws of the triangle, seen along the arm plane's normal; the 33 mm triangle
    # covers ~0.8 % (floor 0.4 %), its landing ghost outlined.
    "1jag-triangle": Case("1jag-triangle", 0, {"throws": "6"}, min_part_share=0.004),
    # bowl: the l-block in pose 0 is rejected by the V-trap; it covers ~1.4 % below the track
    # (floor 0.8 %), with the predicted fate's marker.
    "bowl-trap": Case("bowl-trap", 0, min_part_share=0.008, ghost="fate"),
}


def _region(img: np.ndarray, region) -> np.ndarray:
    h, w = img.shape[:2]
    ys, xs = region
    return img[int(ys.start * h) : int(ys.stop * h), int(xs.start * w) : int(xs.stop * w)]


def part_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the part's orange under any shading: red dominant, green about half, little blue."""
    r, g, b = (rgb[..., i].astype(float) for i in range(3))
    return (r > 90) & (g > 0.35 * r) & (g < 0.72 * r) & (b < 0.4 * r)


def plate_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the UPM plate's light grey (honeycomb rgba 0.78 0.78 0.74, lit)."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (np.abs(r - g) < 12) & (r > 150) & (b > 140) & (b <= r + 5)


def fate_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of a predicted fate's yellow (1.0, 0.85, 0.2): marker and label."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (r > 200) & (g > 170) & (g < r) & (b < 120)


def ghost_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the ghost outline's cyan (0.3, 0.95, 1.0)."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (g > 190) & (b > 190) & (r < 150)


@pytest.fixture(scope="module")
def tools():
    missing = missing_tools()
    if missing:
        if IN_CI:
            pytest.fail("viewer test in CI, but missing: " + "; ".join(missing))
        pytest.skip("headless viewer not available, missing: " + "; ".join(missing))


# drop-test and chladni-orient run in the default suite (one per kind of framing: resting part,
# planar part from above); the others (~20-40 s each with the screenshot) with make viewer-test
# or -m slow.
FAST_CASES = ("drop-test", "chladni-orient")


@pytest.mark.parametrize("case", [c if c in FAST_CASES else pytest.param(c, marks=pytest.mark.slow) for c in CASES])
def test_viewer_screenshot_shows_part_ghost_and_panels(tools, tmp_path, case):
    from PIL import Image

    c = CASES[case]
    mcap = tmp_path / f"{case}.mcap"
    run_scenario(c.scenario, seed=c.seed, overrides=c.overrides, out=mcap)
    rrd = play(mcap, save=tmp_path / f"{case}.rrd")
    png = screenshot(rrd, tmp_path / "shot.png")
    RECORDINGS_DIR.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(png, RECORDINGS_DIR / f"viewer-{case}.png")

    img = np.asarray(Image.open(png).convert("RGB"))
    assert img.shape[1] >= 1600 and img.shape[0] >= 1000
    view = _region(img, VIEW3D)
    # not blank: many distinct colours and contrast (a blank view is one flat colour)
    assert view.std() > c.min_view_std
    assert len(np.unique(view.reshape(-1, 3) // 16, axis=0)) > 20
    share = part_mask(view).mean()
    assert share >= c.min_part_share, f"part covers {share:.3%} of the 3-D view (< {c.min_part_share:.2%})"
    if c.min_plate_share is not None:
        plate = plate_mask(view).mean()
        assert plate >= c.min_plate_share, f"plate covers {plate:.1%} of the 3-D view (< {c.min_plate_share:.0%})"
    if c.ghost == "fate":
        assert fate_mask(view).sum() >= MIN_FATE_PIXELS, "no predicted-fate marker in the 3-D view"
    else:
        assert ghost_mask(view).sum() >= MIN_GHOST_PIXELS, "no predicted-pose ghost outline in the 3-D view"
    # the plots, checks table and event log on the right are drawn (text and lines, not blank)
    right = _region(img, RIGHT)
    assert right.std() > 10.0
