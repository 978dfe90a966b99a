"""JSON Schemas of the Foxglove well-known message types that sextant-mcap writes.

Field names and types follow the Foxglove schema reference (docs.foxglove.dev, "Schemas");
with JSON encoding, bytes fields are base64 strings and times are {sec, nsec}."""
from __future__ import annotations

import json
from typing import Any, Dict

_num = {"type": "number"}
_int = {"type": "integer"}
_str = {"type": "string"}
_bool = {"type": "boolean"}
_b64 = {"type": "string", "contentEncoding": "base64"}
_time = {"type": "object", "properties": {"sec": _int, "nsec": _int}}
_vec3 = {"type": "object", "properties": {"x": _num, "y": _num, "z": _num}}
_vec2 = {"type": "object", "properties": {"x": _num, "y": _num}}
_quat = {"type": "object", "properties": {"x": _num, "y": _num, "z": _num, "w": _num}}
_pose = {"type": "object", "properties": {"position": _vec3, "orientation": _quat}}
_color = {"type": "object", "properties": {"r": _num, "g": _num, "b": _num, "a": _num}}


def _obj(title: str, props: Dict[str, Any]) -> Dict[str, Any]:
    return {"title": title, "type": "object", "properties": props, "required": sorted(props)}


_sphere = {"type": "object", "properties": {"pose": _pose, "size": _vec3, "color": _color}}
_entity = {
    "type": "object",
    "properties": {
        "timestamp": _time, "frame_id": _str, "id": _str, "lifetime": _time, "frame_locked": _bool,
        "metadata": {"type": "array", "items": {"type": "object", "properties": {"key": _str, "value": _str}}},
        "arrows": {"type": "array"}, "cubes": {"type": "array"}, "spheres": {"type": "array", "items": _sphere},
        "cylinders": {"type": "array"}, "lines": {"type": "array"}, "triangles": {"type": "array"},
        "texts": {"type": "array"}, "models": {"type": "array"},
    },
}

SCHEMAS: Dict[str, Dict[str, Any]] = {
    "foxglove.LaserScan": _obj("foxglove.LaserScan", {
        "timestamp": _time, "frame_id": _str, "pose": _pose, "start_angle": _num, "end_angle": _num,
        "ranges": {"type": "array", "items": _num}, "intensities": {"type": "array", "items": _num}}),
    "foxglove.PoseInFrame": _obj("foxglove.PoseInFrame", {"timestamp": _time, "frame_id": _str, "pose": _pose}),
    "foxglove.FrameTransform": _obj("foxglove.FrameTransform", {
        "timestamp": _time, "parent_frame_id": _str, "child_frame_id": _str, "translation": _vec3,
        "rotation": _quat}),
    "foxglove.Grid": _obj("foxglove.Grid", {
        "timestamp": _time, "frame_id": _str, "pose": _pose, "column_count": _int, "cell_size": _vec2,
        "row_stride": _int, "cell_stride": _int,
        "fields": {"type": "array", "items": {"type": "object",
                                              "properties": {"name": _str, "offset": _int, "type": _int}}},
        "data": _b64}),
    "foxglove.CompressedImage": _obj("foxglove.CompressedImage", {
        "timestamp": _time, "frame_id": _str, "data": _b64, "format": _str}),
    "foxglove.RawImage": _obj("foxglove.RawImage", {
        "timestamp": _time, "frame_id": _str, "width": _int, "height": _int, "encoding": _str, "step": _int,
        "data": _b64}),
    "foxglove.SceneUpdate": _obj("foxglove.SceneUpdate", {
        "deletions": {"type": "array"}, "entities": {"type": "array", "items": _entity}}),
}


def schema_bytes(name: str) -> bytes:
    return json.dumps(SCHEMAS[name], sort_keys=True).encode()
