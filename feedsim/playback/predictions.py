"""Predictions (``/feedsim/predictions``) in Rerun: ghosts, line strips, fate markers.

Entity layout: ``world/predicted/<name>/<label or kind>`` carries the predicted pose of body
``name`` on the ``sim_time`` timeline (from the prediction's ``t_s`` on); its children
``.../<geom>`` hold the body's geometry, translucent, with an outline.  A trajectory is a
``LineStrips3D`` and a fate a labelled ``Points3D`` at the same path.  A later prediction with
the same name and label replaces the earlier one (Rerun's latest-at).
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import rerun as rr

from feedsim.playback.shapes import outline_archetype, rgba8, shape_archetype
from feedsim.recording.geometry import GeomShape, wxyz_to_xyzw
from feedsim.recording.reader import Recording

PREDICTED_ROOT = "world/predicted"
GHOST_ALPHA = 0.35
OUTLINE_RGBA = (0.3, 0.95, 1.0, 1.0)  # cyan: nothing in the scenes uses it
# trajectories: one colour per label, in sorted label order (cyan, yellow, magenta, green)
TRAJECTORY_PALETTE = ((0.3, 0.95, 1.0, 0.9), (1.0, 0.85, 0.2, 0.9), (1.0, 0.35, 0.85, 0.9), (0.4, 1.0, 0.4, 0.9))
MAX_LABELLED_GHOSTS = 2  # more ghosts than this: no text labels (they would cover the scene)
FATE_RGBA = (1.0, 0.85, 0.2, 1.0)


def prediction_path(pred: dict) -> str:
    """``world/predicted/<name>/<label or kind>``; the name and label are escaped as entity-path
    parts (a label may contain spaces)."""
    parts = (pred["name"], pred["label"] or pred["kind"])
    return PREDICTED_ROOT + "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


def log_predictions(
    rec: Recording, stream: rr.RecordingStream, body_shapes: dict[str, list[GeomShape]], timeline: str
) -> int:
    """Log every prediction of ``rec``; returns how many were logged.

    ``body_shapes``: drawable geoms per body (in the body frame), for the ghosts.
    """
    shaped: set[str] = set()
    by_path: dict[str, list[dict]] = defaultdict(list)
    for pred in rec.predictions:
        by_path[prediction_path(pred)].append(pred)
    n_ghosts = sum(1 for preds in by_path.values() if preds[0]["kind"] == "pose")
    traj_labels = sorted({p["label"] for p in rec.predictions if p["kind"] == "trajectory"})
    traj_color = {lb: rgba8(TRAJECTORY_PALETTE[i % len(TRAJECTORY_PALETTE)]) for i, lb in enumerate(traj_labels)}
    for path, preds in sorted(by_path.items()):
        for pred in preds:
            stream.set_time(timeline, duration=pred["t_s"])
            kind = pred["kind"]
            if kind == "pose":
                q = np.asarray(pred["quat_xyzw"], float)
                stream.log(path, rr.Transform3D(translation=pred["pos_m"], quaternion=q))
                if path not in shaped:
                    # logged at the first prediction's time, so no ghost shows before it exists
                    _log_ghost_geometry(stream, path, body_shapes.get(pred["name"], []))
                    if n_ghosts <= MAX_LABELLED_GHOSTS:
                        stream.log(
                            f"{path}/label",
                            rr.Points3D([[0, 0, 0]], radii=[rr.Radius.ui_points(0.5)], colors=[rgba8(OUTLINE_RGBA)],
                                        labels=[f"predicted {pred['label'] or 'pose'}"], show_labels=True),
                        )
                    shaped.add(path)
            elif kind == "trajectory":
                stream.log(
                    path,
                    rr.LineStrips3D([pred["points_m"]], colors=[traj_color[pred["label"]]],
                                    radii=[rr.Radius.ui_points(2.0)]),
                )
            elif kind == "fate":
                where = pred["pos_m"] if pred["pos_m"] is not None else _body_position(rec, pred)
                if where is not None:
                    stream.log(
                        path,
                        rr.Points3D([where], colors=[rgba8(FATE_RGBA)], radii=[rr.Radius.ui_points(6.0)],
                                    labels=[f"{pred['name']}: {pred['fate']}"], show_labels=True),
                    )
    stream.reset_time()
    return len(rec.predictions)


def _log_ghost_geometry(stream: rr.RecordingStream, path: str, shapes: list[GeomShape]) -> None:
    if not shapes:  # a body without geometry: a marker at its predicted origin
        stream.log(f"{path}/marker", rr.Points3D([[0, 0, 0]], colors=[rgba8(OUTLINE_RGBA)],
                                                 radii=[rr.Radius.ui_points(5.0)]))
        return
    for s in shapes:
        ghost = s.rgba.copy()
        ghost[3] = GHOST_ALPHA
        child = f"{path}/{s.name}"
        stream.log(child, rr.Transform3D(translation=s.pos, quaternion=wxyz_to_xyzw(s.quat_wxyz)))
        solid = shape_archetype(s, ghost)
        if solid is not None:
            stream.log(child, solid)
        outline = outline_archetype(s, OUTLINE_RGBA)
        if outline is not None:
            stream.log(f"{child}/outline", outline)


def _body_position(rec: Recording, pred: dict) -> list[float] | None:
    """The recorded position of ``pred['name']`` at the frame nearest ``pred['t_s']``."""
    if pred["name"] not in rec.frame_names or not len(rec.tf_times_s):
        return None
    j = rec.frame_names.index(pred["name"])
    i = int(np.argmin(np.abs(rec.tf_times_s - pred["t_s"])))
    return rec.positions[i, j].tolist()
