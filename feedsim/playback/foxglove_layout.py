"""A Foxglove layout for a feedsim recording (``feedsim play REC --foxglove-layout OUT.json``).

Built with the Foxglove SDK's layout types (``foxglove.layouts``, the official schema), so
Foxglove imports the file as is (Layouts -> Import from file).  Panels: the 3-D panel (``/scene``
and the prediction ghosts on ``/feedsim/predictions/scene``, camera from the device's framing,
the same as the Rerun blueprint's), one plot per metric group (``/feedsim/metrics``), the event
log (``/feedsim/log``) and the checks table (the summary event's ``data.checks``).
"""

from __future__ import annotations

import json
from pathlib import Path

import foxglove.layouts as fl
import numpy as np

from feedsim import outputs
from feedsim.playback import summary as text
from feedsim.playback.blueprints import Framing, framing_for
from feedsim.recording import topics
from feedsim.recording.geometry import GeomShape
from feedsim.recording.reader import Recording


def camera_state(cam: Framing) -> fl.ThreeDeeCameraState:
    """Foxglove's orbit camera for ``cam``: distance (m), ``phi`` (degrees from +z, the up axis),
    ``thetaOffset`` (degrees about +z)."""
    offset = cam.eye_m - cam.target_m
    dist = float(np.linalg.norm(offset))
    phi = float(np.degrees(np.arccos(np.clip(offset[2] / dist, -1.0, 1.0))))
    theta = float(np.degrees(np.arctan2(offset[1], offset[0])))
    return fl.ThreeDeeCameraState(
        distance=round(dist, 6),  # micrometres and millidegrees: a readable file
        perspective=True,
        phi=round(phi, 3),
        theta_offset=round(theta, 3),
        target=tuple(round(float(v), 6) for v in cam.target_m),
        target_offset=(0.0, 0.0, 0.0),
        target_orientation=(0.0, 0.0, 0.0, 1.0),
        fovy=45.0,
        near=0.001,
        far=100.0,
    )


def make_layout(rec: Recording, body_shapes: dict[str, list[GeomShape]]) -> fl.Layout:
    """The layout for ``rec`` (see the module docstring)."""
    three_d = fl.ThreeDeePanel(
        title="3-D (ghosts: predictions)",
        config=fl.ThreeDeeConfig(
            camera_state=camera_state(framing_for(rec, body_shapes)),
            follow_tf=topics.WORLD_FRAME,
            follow_mode="follow-none",
            topics={
                topics.SCENE: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                topics.PREDICTIONS_SCENE: fl.BaseRendererSceneUpdateTopicSettings(visible=True, show_outlines=True),
            },
        ),
    )
    plots = [
        fl.SplitItem(
            content=fl.PlotPanel(
                title=group,
                config=fl.PlotConfig(
                    paths=[
                        fl.PlotSeries(
                            value=f"{topics.METRICS}.values.{name}", label=name, timestamp_method="receiveTime"
                        )
                        for name in names
                    ],
                    show_legend=True,
                    x_axis_val="timestamp",
                ),
            )
        )
        for group, names in text.metric_views(rec.metrics).items()
    ]
    log = fl.LogPanel(title="events", config=fl.LogConfig(topic_to_render=topics.LOG, show_name=False))
    checks = fl.TablePanel(
        title="checks", config=fl.TableConfig(topic_path=f'{topics.EVENTS}{{kind=="summary"}}.data.checks')
    )
    right = fl.SplitContainer(
        direction="column",
        items=[*plots, fl.SplitItem(proportion=1.2, content=checks), fl.SplitItem(content=log)],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[fl.SplitItem(proportion=3, content=three_d), fl.SplitItem(proportion=2, content=right)],
        )
    )


def layout_json(rec: Recording, body_shapes: dict[str, list[GeomShape]]) -> str:
    """The layout as indented JSON (stable key order, ends with a newline)."""
    return json.dumps(json.loads(make_layout(rec, body_shapes).to_json()), indent=2) + "\n"


def write_layout(rec: Recording, body_shapes: dict[str, list[GeomShape]], out: Path | str) -> Path:
    """Write the layout to ``out`` atomically; returns the path."""
    out = Path(out)
    with outputs.atomic_write(out, "w") as fh:
        fh.write(layout_json(rec, body_shapes))
    return out
