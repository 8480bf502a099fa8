"""The JSON Schemas of the recorded channels, built here so that nothing is downloaded.

Foxglove and Lichtblick recognise a channel by its schema *name* (`foxglove.LaserScan`, …) and
decode JSON messages by their field names; the bodies below give those fields as Foxglove's
well-known schemas define them (https://docs.foxglove.dev/docs/sdk/schemas), limited to the
fields bnet writes.  The `bnet.*` schemas are bnet's own: the runtime's state and BAC row, and
the sonar rings (unequally spaced, so not a `LaserScan`).
"""

from __future__ import annotations

import json
from typing import Any

Schema = dict[str, Any]


def _object(title: str, **properties: Schema) -> Schema:
    return {"title": title, "type": "object", "properties": properties}


def _array(items: Schema) -> Schema:
    return {"type": "array", "items": items}


NUMBER: Schema = {"type": "number"}
INTEGER: Schema = {"type": "integer"}
STRING: Schema = {"type": "string"}
BOOLEAN: Schema = {"type": "boolean"}
TIME = _object(
    "time",
    sec={"type": "integer", "minimum": 0},
    nsec={"type": "integer", "minimum": 0, "maximum": 999_999_999},
)
DURATION = _object("duration", sec=INTEGER, nsec={"type": "integer", "minimum": 0})
VECTOR3 = _object("foxglove.Vector3", x=NUMBER, y=NUMBER, z=NUMBER)
QUATERNION = _object("foxglove.Quaternion", x=NUMBER, y=NUMBER, z=NUMBER, w=NUMBER)
POSE = _object("foxglove.Pose", position=VECTOR3, orientation=QUATERNION)
COLOR = _object("foxglove.Color", r=NUMBER, g=NUMBER, b=NUMBER, a=NUMBER)
POINT2 = _object("foxglove.Point2", x=NUMBER, y=NUMBER)
KEY_VALUE = _object("foxglove.KeyValuePair", key=STRING, value=STRING)

COMPRESSED_IMAGE = _object(
    "foxglove.CompressedImage",
    timestamp=TIME,
    frame_id=STRING,
    data={"type": "string", "contentEncoding": "base64"},
    format=STRING,
)

POINTS_ANNOTATION = _object(
    "foxglove.PointsAnnotation",
    timestamp=TIME,
    # 1 POINTS, 2 LINE_LOOP, 3 LINE_STRIP, 4 LINE_LIST
    type={"type": "integer", "enum": [0, 1, 2, 3, 4]},
    points=_array(POINT2),
    outline_color=COLOR,
    outline_colors=_array(COLOR),
    fill_color=COLOR,
    thickness=NUMBER,
)
TEXT_ANNOTATION = _object(
    "foxglove.TextAnnotation",
    timestamp=TIME,
    position=POINT2,
    text=STRING,
    font_size=NUMBER,
    text_color=COLOR,
    background_color=COLOR,
)
IMAGE_ANNOTATIONS = _object(
    "foxglove.ImageAnnotations",
    circles=_array(_object("foxglove.CircleAnnotation", timestamp=TIME, position=POINT2)),
    points=_array(POINTS_ANNOTATION),
    labels=_array(TEXT_ANNOTATION),
)

LASER_SCAN = _object(
    "foxglove.LaserScan",
    timestamp=TIME,
    frame_id=STRING,
    pose=POSE,
    start_angle=NUMBER,
    end_angle=NUMBER,
    ranges=_array(NUMBER),
    intensities=_array(NUMBER),
)

FRAME_TRANSFORM = _object(
    "foxglove.FrameTransform",
    timestamp=TIME,
    parent_frame_id=STRING,
    child_frame_id=STRING,
    translation=VECTOR3,
    rotation=QUATERNION,
)
FRAME_TRANSFORMS = _object("foxglove.FrameTransforms", transforms=_array(FRAME_TRANSFORM))
POSE_IN_FRAME = _object("foxglove.PoseInFrame", timestamp=TIME, frame_id=STRING, pose=POSE)

_PRIMITIVE_POSE_SIZE_COLOR = {"pose": POSE, "size": VECTOR3, "color": COLOR}
SCENE_ENTITY = _object(
    "foxglove.SceneEntity",
    timestamp=TIME,
    frame_id=STRING,
    id=STRING,
    lifetime=DURATION,
    frame_locked=BOOLEAN,
    metadata=_array(KEY_VALUE),
    cubes=_array(_object("foxglove.CubePrimitive", **_PRIMITIVE_POSE_SIZE_COLOR)),
    cylinders=_array(
        _object(
            "foxglove.CylinderPrimitive",
            **_PRIMITIVE_POSE_SIZE_COLOR,
            bottom_scale=NUMBER,
            top_scale=NUMBER,
        )
    ),
    # Primitives bnet does not draw: their lists are written empty, as Foxglove's panels
    # expect every list of an entity to be there.
    arrows=_array(_object("foxglove.ArrowPrimitive", pose=POSE, color=COLOR)),
    spheres=_array(_object("foxglove.SpherePrimitive", **_PRIMITIVE_POSE_SIZE_COLOR)),
    lines=_array(_object("foxglove.LinePrimitive", pose=POSE, color=COLOR)),
    triangles=_array(_object("foxglove.TriangleListPrimitive", pose=POSE, color=COLOR)),
    models=_array(_object("foxglove.ModelPrimitive", pose=POSE, color=COLOR)),
    texts=_array(
        _object(
            "foxglove.TextPrimitive",
            pose=POSE,
            billboard=BOOLEAN,
            font_size=NUMBER,
            scale_invariant=BOOLEAN,
            color=COLOR,
            text=STRING,
        )
    ),
)
SCENE_UPDATE = _object(
    "foxglove.SceneUpdate",
    deletions=_array(
        _object("foxglove.SceneEntityDeletion", timestamp=TIME, type=INTEGER, id=STRING)
    ),
    entities=_array(SCENE_ENTITY),
)

LOG = _object(
    "foxglove.Log",
    timestamp=TIME,
    # 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL
    level={"type": "integer", "enum": [0, 1, 2, 3, 4, 5]},
    message=STRING,
    name=STRING,
    file=STRING,
    line=INTEGER,
)

SONAR = _object(
    "bnet.Sonar",
    timestamp=TIME,
    frame_id=STRING,
    max_range=NUMBER,
    front_angles=_array(NUMBER),
    front_ranges=_array(NUMBER),
    rear_angles=_array(NUMBER),
    rear_ranges=_array(NUMBER),
)

# Foxglove reads one JSON type per field (no ["string", "null"]); a field with nothing to
# say holds null all the same.
BAC_ROW = _object(
    "bnet.BacRow",
    timestamp=TIME,
    task={**STRING, "description": "the current task (null: none)"},
    fusion={**STRING, "description": "the driving fusion primitive (null: none drives)"},
    behaviors=_array(STRING),
    bac={**INTEGER, "description": "the applicability vector's value, first behavior MSB"},
    bits={**STRING, "description": "the applicability vector, one 0/1 per behavior"},
    weights=_array(NUMBER),
)

RUNTIME_STATE = _object(
    "bnet.RuntimeState",
    timestamp=TIME,
    current=STRING,
    step={**STRING, "description": "the active top-level step, as '2 visit(target1)'"},
    queue=_array(STRING),
    attention=_object("bnet.Attention", mode=STRING, user=STRING),
)

SCHEMAS: dict[str, Schema] = {
    schema["title"]: schema
    for schema in (
        COMPRESSED_IMAGE,
        IMAGE_ANNOTATIONS,
        LASER_SCAN,
        FRAME_TRANSFORMS,
        POSE_IN_FRAME,
        SCENE_UPDATE,
        LOG,
        SONAR,
        BAC_ROW,
        RUNTIME_STATE,
    )
}


def schema_bytes(name: str) -> bytes:
    """The schema named `name` as the bytes an MCAP Schema record holds (sorted keys, so that
    the same run gives the same file)."""
    return json.dumps(SCHEMAS[name], sort_keys=True, separators=(",", ":")).encode()
