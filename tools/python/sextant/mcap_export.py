"""sextant-mcap: a Sextant LCM log as an MCAP file for Foxglove Studio (JSON encoding).

Channel mapping (topic = LCM channel unless said otherwise; every MCAP channel carries the
metadata lcm_channel, so the messages of each LCM channel can be counted back):
  laser_scan_t (LIDAR_FRONT ...)         foxglove.LaserScan in the scan's frame
  pose2d_t, pose3d_t, odometry2d_t       foxglove.PoseInFrame in the message's frame
  MAP_TO_ODOM (pose2d_t map -> odom),    also foxglove.FrameTransform on /tf (parent frame ->
  the --tf-odometry channel (ODOMETRY;   child_frame), so Foxglove places map -> odom -> base;
  odometry2d_t odom -> base_link)        other odometry channels (ICP_ODOMETRY, WHEEL_ODOMETRY)
                                         are poses only: two odometries on one edge would make
                                         base_link jump between them
  the frame of a scan (laser_front ...)  one static FrameTransform on /tf, base frame -> scan
                                         frame, stamped 0 so that it holds for every scan: the
                                         mount given with --sensor-mount FRAME=X,Y,THETA, else
                                         identity (the laser's offset on the robot is the
                                         robot's; FR-079's is -0.04,0,0, CARMEN's
                                         robot_frontlaser_offset)
  occupancy_grid_t (MAP_GRID tiles)      foxglove.Grid on <channel>/tile_<row>_<col>, one topic
                                         per tile (Foxglove draws the latest message per topic)
  image_t                                foxglove.CompressedImage (PNG, JPEG) or RawImage
  particle_set_t (PARTICLES)             foxglove.SceneUpdate: one entity, a sphere per particle
  everything else (SEXTANT_STATUS ...)   the message's fields as JSON, schema sextant.<type>
Log time is the event's receive timestamp, publish time the message's utime (ns).
"""
from __future__ import annotations

import argparse
import base64
import json
import math
import sys
import zlib
from typing import Any, Dict, List, Optional, Tuple

from mcap.writer import Writer

from .foxglove_schemas import schema_bytes
from .log import iter_events

IMAGE_ENCODINGS = {1: "rgb8", 2: "bgr8", 3: "mono8"}
IMAGE_FORMATS = {4: "png", 5: "jpeg"}
TF_TOPIC = "/tf"
# liblcm's udpm provider publishes a probe on this channel when it starts (its multicast self
# test); lcm-logger records it, but it is not an LCM message type.
LCM_SELF_TEST = "LCM_SELF_TEST"


def _time(utime: int) -> Dict[str, int]:
    sec, usec = divmod(int(utime), 1_000_000)
    return {"sec": sec, "nsec": usec * 1000}


def _yaw_quat(theta: float) -> Dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(0.5 * theta), "w": math.cos(0.5 * theta)}


def _pose2(x: float, y: float, theta: float) -> Dict[str, Any]:
    return {"position": {"x": x, "y": y, "z": 0.0}, "orientation": _yaw_quat(theta)}


def _identity() -> Dict[str, Any]:
    return _pose2(0.0, 0.0, 0.0)


def _finite(v: float) -> Optional[float]:
    return v if math.isfinite(v) else None


def generic(v: Any) -> Any:
    """A decoded LCM message as plain JSON values (bytes base64, non-finite numbers null)."""
    if isinstance(v, float):
        return _finite(v)
    if isinstance(v, (bytes, bytearray)):
        return base64.b64encode(v).decode()
    if isinstance(v, (list, tuple)):
        return [generic(x) for x in v]
    if hasattr(v, "__slots__"):
        return {k: generic(getattr(v, k)) for k in v.__slots__}
    return v


def generic_schema(v: Any, title: Optional[str] = None) -> Dict[str, Any]:
    """A JSON Schema of a decoded LCM message, from its Python values."""
    if isinstance(v, bool):
        s: Dict[str, Any] = {"type": "boolean"}
    elif isinstance(v, int):
        s = {"type": "integer"}
    elif isinstance(v, float):
        s = {"type": ["number", "null"]}
    elif isinstance(v, str):
        s = {"type": "string"}
    elif isinstance(v, (bytes, bytearray)):
        s = {"type": "string", "contentEncoding": "base64"}
    elif isinstance(v, (list, tuple)):
        s = {"type": "array"}
        if v:
            s["items"] = generic_schema(v[0])
    else:
        s = {"type": "object", "properties": {k: generic_schema(getattr(v, k)) for k in v.__slots__}}
    if title:
        s["title"] = title
    return s


def _laser_scan(m: Any) -> Dict[str, Any]:
    n = len(m.ranges)
    return {"timestamp": _time(m.utime), "frame_id": m.frame, "pose": _identity(),
            "start_angle": m.angle_min, "end_angle": m.angle_min + m.angle_increment * max(n - 1, 0),
            # No return (at or beyond range_max) and invalid readings: not drawn.
            "ranges": [r if math.isfinite(r) and m.range_min <= r < m.range_max else None for r in m.ranges],
            "intensities": [_finite(i) for i in m.intensities]}


def _pose_in_frame(m: Any, kind: str) -> Dict[str, Any]:
    if kind == "pose3d_t":
        w, x, y, z = m.orientation
        pose = {"position": dict(zip("xyz", m.position)), "orientation": {"x": x, "y": y, "z": z, "w": w}}
    else:
        pose = _pose2(m.x, m.y, m.theta)
    return {"timestamp": _time(m.utime), "frame_id": m.frame, "pose": pose}


def _transform(m: Any) -> Dict[str, Any]:
    return {"timestamp": _time(m.utime), "parent_frame_id": m.frame, "child_frame_id": m.child_frame,
            "translation": {"x": m.x, "y": m.y, "z": 0.0}, "rotation": _yaw_quat(m.theta)}


def _grid(m: Any) -> Dict[str, Any]:
    cells = bytes(m.data)
    if m.compression == 1:
        cells = zlib.decompress(cells)
    c, s = math.cos(m.origin_theta), math.sin(m.origin_theta)
    dx, dy = m.tile_col * m.resolution, m.tile_row * m.resolution
    return {"timestamp": _time(m.utime), "frame_id": m.frame,
            "pose": _pose2(m.origin_x + c * dx - s * dy, m.origin_y + s * dx + c * dy, m.origin_theta),
            "column_count": m.tile_width, "cell_size": {"x": m.resolution, "y": m.resolution},
            "row_stride": m.tile_width, "cell_stride": 1,
            "fields": [{"name": "occupancy", "offset": 0, "type": 2}],  # INT8: -1 unknown, 0..100
            "data": base64.b64encode(cells).decode()}


def _image(m: Any) -> Tuple[str, Dict[str, Any]]:
    data = base64.b64encode(bytes(m.data)).decode()
    if m.encoding in IMAGE_FORMATS:
        return "foxglove.CompressedImage", {"timestamp": _time(m.utime), "frame_id": m.frame, "data": data,
                                            "format": IMAGE_FORMATS[m.encoding]}
    return "foxglove.RawImage", {"timestamp": _time(m.utime), "frame_id": m.frame, "width": m.width,
                                 "height": m.height, "encoding": IMAGE_ENCODINGS.get(m.encoding, "unknown"),
                                 "step": m.row_stride, "data": data}


def _particles(m: Any, channel: str, size: float) -> Dict[str, Any]:
    wmax = max(m.weight) if m.weight else 1.0
    spheres = []
    for x, y, th, w in zip(m.x, m.y, m.theta, m.weight):
        a = 0.2 + 0.8 * (w / wmax if wmax > 0 else 1.0)
        spheres.append({"pose": _pose2(x, y, th), "size": {"x": size, "y": size, "z": size},
                        "color": {"r": 1.0, "g": 0.3, "b": 0.1, "a": a}})
    entity = {"timestamp": _time(m.utime), "frame_id": m.frame, "id": channel, "lifetime": {"sec": 0, "nsec": 0},
              "frame_locked": False, "metadata": [{"key": "total_particles", "value": str(m.total_particles)}],
              "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [], "lines": [], "triangles": [],
              "texts": [], "models": []}
    return {"deletions": [], "entities": [entity]}


def _mount_transform(utime: int, parent: str, child: str, mount: Tuple[float, float, float]) -> Dict[str, Any]:
    x, y, theta = mount
    return {"timestamp": _time(utime), "parent_frame_id": parent, "child_frame_id": child,
            "translation": {"x": x, "y": y, "z": 0.0}, "rotation": _yaw_quat(theta)}


def parse_mount(text: str) -> Tuple[str, Tuple[float, float, float]]:
    """'laser_front=0.12,0,0' -> ('laser_front', (0.12, 0.0, 0.0)); ValueError naming the problem."""
    frame, eq, values = text.partition("=")
    parts = values.split(",")
    if not frame or not eq or len(parts) != 3:
        raise ValueError(f"'{text}' is not FRAME=X,Y,THETA")
    try:
        x, y, theta = (float(v) for v in parts)
    except ValueError:
        raise ValueError(f"'{text}': X, Y, THETA must be numbers") from None
    if not all(math.isfinite(v) for v in (x, y, theta)):
        raise ValueError(f"'{text}': X, Y, THETA must be finite")
    return frame, (x, y, theta)


class Converter:
    def __init__(self, writer: Writer, particle_size: float = 0.05, base_frame: str = "base_link",
                 mounts: Optional[Dict[str, Tuple[float, float, float]]] = None, tf_odometry: str = "ODOMETRY"):
        self.w = writer
        self.particle_size = particle_size
        self.base_frame = base_frame
        self.mounts = dict(mounts or {})
        self.mounted: Dict[str, bool] = {}   # scan frames whose base -> frame transform is written
        self.tf_odometry = tf_odometry
        self.schemas: Dict[str, int] = {}
        self.channels: Dict[str, int] = {}
        self.counts: Dict[str, int] = {}      # per LCM channel, messages written
        self.undecoded: Dict[str, int] = {}   # per LCM channel, payloads that did not decode
        self.self_tests = 0                   # LCM_SELF_TEST probes, skipped
        self.transforms = 0

    def _schema(self, name: str, data: Optional[bytes] = None) -> int:
        if name not in self.schemas:
            self.schemas[name] = self.w.register_schema(name, "jsonschema", data or schema_bytes(name))
        return self.schemas[name]

    def _channel(self, topic: str, schema: int, lcm_channel: str) -> int:
        if topic not in self.channels:
            self.channels[topic] = self.w.register_channel(topic, "json", schema, {"lcm_channel": lcm_channel})
        return self.channels[topic]

    def _write(self, topic: str, schema_name: str, lcm_channel: str, body: Dict[str, Any], log_ns: int,
               pub_ns: int, schema_data: Optional[bytes] = None) -> None:
        cid = self._channel(topic, self._schema(schema_name, schema_data), lcm_channel)
        self.w.add_message(cid, log_time=log_ns, publish_time=pub_ns,
                           data=json.dumps(body, allow_nan=False, separators=(",", ":")).encode())

    def add(self, ev: Any, m: Any) -> None:
        ch = ev.channel
        log_ns = int(ev.timestamp) * 1000
        if m is None:
            if ch == LCM_SELF_TEST:
                self.self_tests += 1
            else:
                self.undecoded[ch] = self.undecoded.get(ch, 0) + 1
            return
        kind = type(m).__name__
        pub_ns = max(int(getattr(m, "utime", 0)), 0) * 1000
        if kind == "laser_scan_t":
            if m.frame and m.frame != self.base_frame and m.frame not in self.mounted:
                # A static mount: Foxglove uses the latest transform at or before a message's time.
                self.mounted[m.frame] = True
                body = _mount_transform(0, self.base_frame, m.frame, self.mounts.get(m.frame, (0.0, 0.0, 0.0)))
                self._write(TF_TOPIC, "foxglove.FrameTransform", TF_TOPIC, body, log_ns, pub_ns)
                self.transforms += 1
            self._write(ch, "foxglove.LaserScan", ch, _laser_scan(m), log_ns, pub_ns)
        elif kind in ("pose2d_t", "pose3d_t", "odometry2d_t"):
            self._write(ch, "foxglove.PoseInFrame", ch, _pose_in_frame(m, kind), log_ns, pub_ns)
            if (kind == "odometry2d_t" and ch == self.tf_odometry) or (
                    kind == "pose2d_t" and (m.frame, m.child_frame) == ("map", "odom")):
                self._write(TF_TOPIC, "foxglove.FrameTransform", TF_TOPIC, _transform(m), log_ns, pub_ns)
                self.transforms += 1
        elif kind == "occupancy_grid_t":
            self._write(f"{ch}/tile_{m.tile_row}_{m.tile_col}", "foxglove.Grid", ch, _grid(m), log_ns, pub_ns)
        elif kind == "image_t":
            schema, body = _image(m)
            self._write(ch, schema, ch, body, log_ns, pub_ns)
        elif kind == "particle_set_t":
            self._write(ch, "foxglove.SceneUpdate", ch, _particles(m, ch, self.particle_size), log_ns, pub_ns)
        else:
            name = "sextant." + kind
            data = None if name in self.schemas else json.dumps(generic_schema(m, name), sort_keys=True).encode()
            self._write(ch, name, ch, generic(m), log_ns, pub_ns, data)
        self.counts[ch] = self.counts.get(ch, 0) + 1


def convert(logs: List[str], out: str, particle_size: float = 0.05, base_frame: str = "base_link",
            mounts: Optional[Dict[str, Tuple[float, float, float]]] = None,
            tf_odometry: str = "ODOMETRY") -> Converter:
    with open(out, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="sextant-mcap")
        conv = Converter(w, particle_size, base_frame, mounts, tf_odometry)
        for ev, m in iter_events(*logs):
            conv.add(ev, m)
        w.finish()
    return conv


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="sextant-mcap", description=__doc__.split("\n\n")[0],
                                epilog="Channel mapping: see the module documentation (python -m pydoc sextant.mcap_export).")
    p.add_argument("logs", nargs="+", metavar="LOG", help="LCM event logs, converted in order into one file")
    p.add_argument("--out", required=True, help="MCAP file to write")
    p.add_argument("--particle-size", type=float, default=0.05, help="[m] sphere size of a particle (0.05)")
    p.add_argument("--base-frame", default="base_link",
                   help="robot body frame, the parent of every scan frame (base_link, the odometry's child frame)")
    p.add_argument("--sensor-mount", action="append", default=[], metavar="FRAME=X,Y,THETA",
                   help="[m, m, rad] pose of a scan frame in the base frame (repeatable; default identity)")
    p.add_argument("--tf-odometry", default="ODOMETRY", metavar="CHANNEL",
                   help="the odometry2d_t channel written as the odom -> base_link transform (ODOMETRY; "
                        "ICP_ODOMETRY for a localizer run on it)")
    a = p.parse_args(argv)
    if not a.particle_size > 0:
        p.error("--particle-size must be > 0")
    mounts = {}
    for text in a.sensor_mount:
        try:
            frame, mount = parse_mount(text)
        except ValueError as e:
            p.error(f"--sensor-mount {e}")
        if frame in mounts:
            p.error(f"--sensor-mount: frame '{frame}' given twice")
        if frame == a.base_frame:
            p.error(f"--sensor-mount: '{frame}' is the base frame")
        mounts[frame] = mount
    conv = convert(a.logs, a.out, a.particle_size, a.base_frame, mounts, a.tf_odometry)
    for frame in sorted(set(mounts) - set(conv.mounted)):
        print(f"sextant-mcap: warning: --sensor-mount {frame}: no scan in that frame (scan frames: "
              f"{', '.join(sorted(conv.mounted)) or 'none'})", file=sys.stderr)
    if a.tf_odometry not in conv.counts:
        print(f"sextant-mcap: warning: --tf-odometry {a.tf_odometry}: no such channel in the logs, no odom -> "
              f"{a.base_frame} transform written", file=sys.stderr)
    for ch in sorted(set(conv.counts) | set(conv.undecoded)):
        print(f"{ch}: {conv.counts.get(ch, 0)} messages" +
              (f", {conv.undecoded[ch]} not decodable (skipped)" if ch in conv.undecoded else ""))
    if conv.self_tests:
        print(f"{LCM_SELF_TEST}: {conv.self_tests} probes of LCM's multicast self test (not messages; skipped)")
    print(f"{TF_TOPIC}: {conv.transforms} frame transforms; written {a.out}")
    return 1 if conv.undecoded else 0


if __name__ == "__main__":
    sys.exit(main())
