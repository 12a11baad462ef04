"""Topic names, JSON schemas and the version of the recording format.

These names are a public interface (``docs/recording-format.md``): keep them stable.
"""

from __future__ import annotations

FORMAT_VERSION = 1

TF = "/tf"                       # foxglove.FrameTransforms: world pose of every body
SCENE = "/scene"                 # foxglove.SceneUpdate: geometry, frame-locked to the bodies
METADATA = "/feedsim/metadata"   # JSON: scenario, parameters, seed, versions
EVENTS = "/feedsim/events"       # JSON: settled, fell off, plan step started, summary...
METRICS = "/feedsim/metrics"     # JSON: named scalars sampled at one time per message
LOG = "/feedsim/log"                             # foxglove.Log: the events as log lines (Foxglove's Log panel)
PREDICTIONS = "/feedsim/predictions"              # JSON: what a planner predicted (poses, trajectories, fates)
PREDICTIONS_SCENE = "/feedsim/predictions/scene"  # foxglove.SceneUpdate: the same predictions drawn as ghosts

WORLD_FRAME = "world"
MODEL_ATTACHMENT = "model.xml"   # the compiled MJCF; assets are attached as assets/<name>
ASSET_PREFIX = "assets/"

METADATA_SCHEMA = {
    "title": "feedsim.Metadata",
    "type": "object",
    "properties": {
        "format_version": {"type": "integer"},
        "scenario": {"type": "string"},
        "device": {"type": "string"},
        "seed": {"type": "integer"},
        "parameters": {"type": "object"},
        "units": {"type": "object"},
        "tf_rate_hz": {"type": "number"},
        "versions": {"type": "object"},
    },
    "required": ["format_version", "scenario", "seed", "parameters"],
}

EVENT_SCHEMA = {
    "title": "feedsim.Event",
    "type": "object",
    "properties": {
        "t_s": {"type": "number", "description": "simulated time, s"},
        "kind": {"type": "string"},
        "message": {"type": "string"},
        "data": {"type": "object"},
    },
    "required": ["t_s", "kind"],
}

METRIC_SCHEMA = {
    "title": "feedsim.Metrics",
    "type": "object",
    "properties": {
        "t_s": {"type": "number", "description": "simulated time, s"},
        "values": {
            "type": "object",
            "description": "metric name -> value at t_s (SI units; the name carries the unit)",
            "additionalProperties": {"type": ["number", "null"]},
        },
    },
    "required": ["t_s", "values"],
}

PREDICTION_KINDS = ("pose", "trajectory", "fate")

PREDICTION_SCHEMA = {
    "title": "feedsim.Prediction",
    "type": "object",
    "properties": {
        "t_s": {"type": "number", "description": "simulated time the prediction refers to, s (the log time)"},
        "issued_t_s": {"type": "number", "description": "simulated time at which it was made, s"},
        "kind": {"enum": list(PREDICTION_KINDS)},
        "name": {"type": "string", "description": "the simulated body the prediction is about"},
        "label": {"type": "string", "description": "which prediction of that body (goal, rest_pose...)"},
        "pos_m": {
            "type": ["array", "null"],
            "items": {"type": "number"},
            "description": "world position of the body frame, m (pose; optional for fate)",
        },
        "quat_xyzw": {
            "type": ["array", "null"],
            "items": {"type": "number"},
            "description": "world orientation of the body frame, unit quaternion (x, y, z, w) (pose)",
        },
        "points_m": {
            "type": ["array", "null"],
            "items": {"type": "array", "items": {"type": "number"}},
            "description": "(N, 3) world positions of the body frame along the path, m (trajectory)",
        },
        "times_s": {
            "type": ["array", "null"],
            "items": {"type": "number"},
            "description": "(N,) simulated times of points_m, s, when known (trajectory)",
        },
        "fate": {"type": ["string", "null"], "description": "predicted outcome, e.g. fed, rejected, sorted (fate)"},
    },
    "required": ["t_s", "issued_t_s", "kind", "name", "label"],
}
