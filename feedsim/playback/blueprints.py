"""The Rerun blueprint sent with a replayed recording, chosen by the recording's device.

Layout: a 3-D view of ``world`` (left) whose camera frames the device's working area; on the
right one time-series view per metric group (by unit suffix, split by scale:
:func:`summary.metric_views`) of the metrics sampled over time (past :data:`MAX_METRIC_VIEWS`
views, the last slot holds the rest as tabs), a table of the metrics sampled only once (``single_metrics``),
the checks table (``checks``), and the event log with the run info (``events``, ``info``).

The camera comes from :data:`FRAMINGS`, a per-device function keyed by the recording's
``device`` metadata; a device without an entry gets :func:`generic_framing` (the bounding box
of the bodies that move in the recording).  A device adds its own entry here::

    FRAMINGS["bowl"] = lambda scene: framing_around(centre, radius_m, elevation_deg=50)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import rerun.blueprint as rrb

from feedsim.playback import summary as text
from feedsim.recording.geometry import GeomShape
from feedsim.recording.reader import Recording

MOVING_TOL_M = 1e-4  # a body that travels less than this over the recording counts as fixed
MAX_METRIC_VIEWS = 4  # time-series slots; further views are tabs in the last one
SINGLE_METRICS = "single_metrics"  # entity of the table of metrics sampled once (a TextDocument)


@dataclass(frozen=True)
class Framing:
    """A 3-D camera: ``eye_m`` looks at ``target_m`` (world frame, metres), z up."""

    target_m: np.ndarray
    eye_m: np.ndarray


@dataclass
class SceneInfo:
    """What a framing function may use.

    Attributes:
        rec: the recording (``positions`` (T, N, 3) m of ``frame_names`` over ``tf_times_s``).
        body_shapes: drawable geoms per body name, in the body frame.
        moving: names of the bodies that move more than :data:`MOVING_TOL_M`.
    """

    rec: Recording
    body_shapes: dict[str, list[GeomShape]]
    moving: list[str] = field(default_factory=list)

    def radius_m(self, body: str) -> float:
        """Radius of a sphere about the body origin enclosing its drawn geoms, m (0 if none)."""
        r = 0.0
        for s in self.body_shapes.get(body, []):
            if s.type == "mesh" and s.vertices is not None:
                extent = float(np.max(np.linalg.norm(s.vertices, axis=1)))
            elif s.type == "plane":
                continue
            elif s.type == "box" or s.type == "ellipsoid":
                extent = float(np.linalg.norm(s.size))
            elif s.type in ("cylinder", "capsule"):
                extent = float(np.hypot(s.size[0], s.size[1]) + (s.size[0] if s.type == "capsule" else 0.0))
            else:
                extent = float(s.size[0])
            r = max(r, float(np.linalg.norm(s.pos)) + extent)
        return r

    def track(self, body: str) -> np.ndarray:
        """(T, 3) world positions of ``body``'s origin, m."""
        return self.rec.positions[:, self.rec.frame_names.index(body)]


def framing_around(
    target_m, radius_m: float, *, azimuth_deg: float = -60.0, elevation_deg: float = 35.0, fill: float = 0.5
) -> Framing:
    """A camera looking at ``target_m`` from the given azimuth (from +x towards +y) and elevation,
    at the distance where a sphere of ``radius_m`` fills about ``fill`` of the view's height."""
    target = np.asarray(target_m, float)
    half_fov = np.deg2rad(45.0) / 2  # Rerun's default vertical field of view (about 45 degrees)
    dist = max(radius_m, 1e-3) / (np.tan(half_fov) * fill)
    az, el = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
    direction = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    return Framing(target_m=target, eye_m=target + dist * direction)


def generic_framing(scene: SceneInfo) -> Framing:
    """The bounding box of the moving bodies over the whole recording (with their radii);
    all non-plane geometry at t = 0 when nothing moves."""
    names = scene.moving or [n for n in scene.rec.frame_names if scene.radius_m(n) > 0]
    if not names or not len(scene.rec.tf_times_s):
        return framing_around(np.zeros(3), 0.3)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for n in names:
        track, r = scene.track(n), scene.radius_m(n)
        lo = np.minimum(lo, track.min(axis=0) - r)
        hi = np.maximum(hi, track.max(axis=0) + r)
    return framing_around((lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2, fill=0.8)


def testbed_framing(scene: SceneInfo) -> Framing:
    """The parts where they come to rest on the plate, close enough to see their shape."""
    if not scene.moving:
        return generic_framing(scene)
    final = np.array([scene.track(n)[-1] for n in scene.moving])
    radius = max(scene.radius_m(n) for n in scene.moving)
    lo, hi = final.min(axis=0) - radius, final.max(axis=0) + radius
    target = (lo + hi) / 2
    # the part(s) fill about a third of the view: the plate around them stays in sight
    return framing_around(target, max(float(np.linalg.norm(hi - lo)) / 2, 0.01), elevation_deg=35.0, fill=0.6)


def upm_framing(scene: SceneInfo) -> Framing:
    """The whole plate (body ``plate``) from above at an angle."""
    if "plate" not in scene.rec.frame_names:
        return generic_framing(scene)
    centre = scene.track("plate").mean(axis=0)
    half = max(
        (float(np.max(np.abs(s.size[:2]))) for s in scene.body_shapes.get("plate", []) if s.type == "box"), default=0.2
    )
    return framing_around(centre, half * 1.15, azimuth_deg=-90.0, elevation_deg=62.0, fill=0.9)


def predicted_positions(scene: SceneInfo, bodies: list[str]) -> np.ndarray:
    """(K, 3) positions of the pose and fate predictions about ``bodies``, m (the ghosts)."""
    pts = [p["pos_m"] for p in scene.rec.predictions if p["name"] in bodies and p.get("pos_m") is not None]
    return np.asarray(pts, float).reshape(-1, 3)


def _parts_box(scene: SceneInfo, parts: list[str], first_frame: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) world box, m, of the parts' tracks (from ``first_frame`` on) and their ghosts,
    widened by each part's radius."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for n in parts:
        track, r = scene.track(n)[first_frame:], scene.radius_m(n)
        lo = np.minimum(lo, track.min(axis=0) - r)
        hi = np.maximum(hi, track.max(axis=0) + r)
    ghosts = predicted_positions(scene, parts)
    if len(ghosts):
        r = max(scene.radius_m(n) for n in parts)
        lo, hi = np.minimum(lo, ghosts.min(axis=0) - r), np.maximum(hi, ghosts.max(axis=0) + r)
    return lo, hi


def _parts(scene: SceneInfo) -> list[str]:
    """The moving bodies the predictions are about (the parts: ``part``, ``part2``, ``coupon``);
    without predictions, the moving bodies named ``part...`` (not a ``..._carrier``)."""
    predicted = {p["name"] for p in scene.rec.predictions}
    parts = [n for n in scene.moving if n in predicted]
    return parts or [n for n in scene.moving if n.startswith("part") and not n.endswith("carrier")]


def chladni_framing(scene: SceneInfo) -> Framing:
    """The parts' paths over the plate and their ghosts, seen steeply from above (planar parts:
    their outline is their shape), near enough that a 20 mm part is about a tenth of the view."""
    parts = _parts(scene)
    if not parts:
        return generic_framing(scene)
    lo, hi = _parts_box(scene, parts)
    half = float(np.linalg.norm((hi - lo)[:2])) / 2
    # at least 3 part radii: a lone part that hardly moves still shows the plate around it
    radius = max(half, 3.0 * max(scene.radius_m(n) for n in parts))
    return framing_around((lo + hi) / 2, radius, azimuth_deg=-90.0, elevation_deg=62.0, fill=0.75)


def throw_framing(scene: SceneInfo) -> Framing:
    """1JAG: the part's throws and landings (ghosts) on the arm, looking along the normal of the
    vertical plane the part moves in (seen from its -y side: x to the right, z up).

    The first recorded frame is left out: it is the model's default pose (part at the pivot),
    before the scenario places the part on the arm."""
    if "part" not in scene.moving or len(scene.rec.tf_times_s) < 2:
        return generic_framing(scene)
    lo, hi = _parts_box(scene, ["part"], first_frame=1)
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 3.0 * scene.radius_m("part"))
    return framing_around((lo + hi) / 2, radius, azimuth_deg=-90.0, elevation_deg=8.0, fill=0.8)


def bowl_framing(scene: SceneInfo) -> Framing:
    """Bowl track: the part's path across the V-trap and its predicted fate, from above the open
    (+y) side of the track, whose wall (at -y) would hide the part from the other side."""
    parts = _parts(scene)
    if not parts:
        return generic_framing(scene)
    lo, hi = _parts_box(scene, parts)
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 3.0 * max(scene.radius_m(n) for n in parts))
    return framing_around((lo + hi) / 2, radius, azimuth_deg=70.0, elevation_deg=40.0, fill=0.8)


FRAMINGS: dict[str, Callable[[SceneInfo], Framing]] = {
    "testbed": testbed_framing,
    "upm": upm_framing,
    "chladni": chladni_framing,
    "1jag": throw_framing,
    "bowl": bowl_framing,
}


def moving_bodies(rec: Recording, tol_m: float = MOVING_TOL_M) -> list[str]:
    """Bodies whose origin moves more than ``tol_m`` over the recording."""
    if not len(rec.tf_times_s):
        return []
    span = np.ptp(rec.positions, axis=0).max(axis=1)  # (N,)
    return [n for n, s in zip(rec.frame_names, span, strict=True) if s > tol_m]


def framing_for(rec: Recording, body_shapes: dict[str, list[GeomShape]]) -> Framing:
    """The device's framing (``FRAMINGS[device]``), else :func:`generic_framing`."""
    scene = SceneInfo(rec=rec, body_shapes=body_shapes, moving=moving_bodies(rec))
    return FRAMINGS.get(str(rec.metadata.get("device")), generic_framing)(scene)


def make_blueprint(rec: Recording, body_shapes: dict[str, list[GeomShape]]) -> rrb.Blueprint:
    """The blueprint for ``rec`` (see the module docstring)."""
    cam = framing_for(rec, body_shapes)
    view3d = rrb.Spatial3DView(
        name="3-D (ghosts: predictions)",
        origin="world",
        eye_controls=rrb.EyeControls3D(position=cam.eye_m, look_target=cam.target_m, eye_up=[0.0, 0.0, 1.0]),
        line_grid=rrb.LineGrid3D(visible=False),
        background=[38, 40, 46],
    )
    series, once = text.split_metrics(rec.metrics)
    plots: list = [
        rrb.TimeSeriesView(name=group, origin="metrics", contents=[f"$origin/{n}" for n in names])
        for group, names in text.metric_views(series).items()
    ]
    if len(plots) > MAX_METRIC_VIEWS:  # the views past the last slot become tabs in it (no mixed scales)
        plots = [*plots[: MAX_METRIC_VIEWS - 1], rrb.Tabs(*plots[MAX_METRIC_VIEWS - 1 :])]
    # metrics sampled once (a scenario's final values) as a table beside the checks, not as plots
    tables = [rrb.TextDocumentView(name="metrics (one sample)", origin=SINGLE_METRICS)] if once else []
    right = [
        *plots,
        *tables,
        rrb.TextDocumentView(name="checks", origin="checks"),
        rrb.Tabs(rrb.TextLogView(name="events", origin="events"), rrb.TextDocumentView(name="info", origin="info")),
    ]
    # the table's height grows with its rows (title bar, header, a line each; 3 rows: 0.9 of a plot)
    shares = [1.0] * len(plots) + [min(0.3 + 0.2 * len(once), 2.0)] * len(tables) + [1.3, 1.0]
    return rrb.Blueprint(
        rrb.Horizontal(view3d, rrb.Vertical(*right, row_shares=shares), column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        # following: the time cursor opens at the end of the run (rest pose, summary, all checks)
        rrb.TimePanel(state="collapsed", timeline="sim_time", play_state="following"),
    )
