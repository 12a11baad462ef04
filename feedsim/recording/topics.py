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
