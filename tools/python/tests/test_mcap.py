"""sextant-mcap: the MCAP file read back by the PyPI mcap reader, every message against its schema
and the LCM log it came from."""
import base64
import json
import subprocess
import sys
import zlib
from collections import Counter

import pytest
from mcap.reader import make_reader

import sextant
from sextant.foxglove_schemas import SCHEMAS

FOXGLOVE = {"LIDAR_FRONT": "foxglove.LaserScan", "POSE_ESTIMATE": "foxglove.PoseInFrame",
            "GROUND_TRUTH": "foxglove.PoseInFrame", "ODOMETRY": "foxglove.PoseInFrame",
            "MAP_GRID": "foxglove.Grid", "CAMERA": "foxglove.CompressedImage",
            "PARTICLES": "foxglove.SceneUpdate", "SEXTANT_STATUS": "sextant.daemon_status_t"}


def _check(value, schema, where):
    """The JSON value has every required field of the schema, with the schema's JSON types."""
    t = schema.get("type")
    types = t if isinstance(t, list) else [t]
    ok = {"object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list),
          "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
          "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
          "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
          "null": lambda v: v is None, None: lambda v: True}
    # LaserScan ranges may be null (no return).
    assert any(ok[x](value) for x in types) or (value is None and where.endswith("]")), f"{where}: {value!r} not {t}"
    if isinstance(value, dict):
        for k in schema.get("required", []):
            assert k in value, f"{where}: no {k}"
        for k, sub in schema.get("properties", {}).items():
            if k in value:
                _check(value[k], sub, f"{where}.{k}")
    elif isinstance(value, list) and "items" in schema:
        for i, v in enumerate(value[:50]):
            _check(v, schema["items"], f"{where}[{i}]")


@pytest.fixture(scope="session")
def converted(logs, outdir):
    out = outdir / "fixture.mcap"
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", str(out), *logs],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    return out


def test_every_message_and_schema_reads_back(logs, converted):
    lcm_counts = Counter(ev.channel for ev, _ in sextant.iter_events(*logs))
    counts, tf = Counter(), Counter()
    seen_schemas = {}
    with open(converted, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count > 0
        for schema, channel, message in reader.iter_messages():
            assert schema is not None and schema.encoding == "jsonschema"
            assert channel.message_encoding == "json"
            body = json.loads(message.data)
            js = seen_schemas.setdefault(schema.name, json.loads(schema.data))
            _check(body, js, f"{channel.topic}:{schema.name}")
            if schema.name.startswith("foxglove."):
                assert js == SCHEMAS[schema.name]
            lcm_channel = channel.metadata["lcm_channel"]
            if channel.topic == "/tf":
                tf[(body["parent_frame_id"], body["child_frame_id"])] += 1
                continue
            counts[lcm_channel] += 1
            want = FOXGLOVE.get(lcm_channel)
            if want:
                assert schema.name == want, f"{channel.topic}: {schema.name}"
    assert counts == lcm_counts
    assert summary.statistics.message_count == sum(lcm_counts.values()) + sum(tf.values())
    log = sextant.read_log(*logs)
    # map -> odom from every MAP_TO_ODOM, odom -> base_link from every message of the one
    # --tf-odometry channel (ODOMETRY), not from the other odometry channels.
    assert tf[("map", "odom")] == len(log["MAP_TO_ODOM"])
    assert len(log["WHEEL_ODOMETRY"]) > 0
    assert tf[("odom", "base_link")] == len(log["ODOMETRY"])
    # base_link -> each scan frame once, so Foxglove can place the scans.
    scan_frames = {m.frame for m in log["LIDAR_FRONT"].messages} - {"base_link"}
    assert scan_frames, "the fixture's scans are in a sensor frame"
    for frame in scan_frames:
        assert tf[("base_link", frame)] == 1


def test_sensor_mount_sets_the_scan_frame_transform(logs, outdir):
    log = sextant.read_log(*logs)
    frame = log["LIDAR_FRONT"].messages[0].frame
    out = outdir / "mount.mcap"
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", str(out),
                        "--sensor-mount", f"{frame}=0.25,-0.1,1.5707963267948966", *logs],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    with open(out, "rb") as f:
        mounts = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages(topics=["/tf"])]
    mounts = [b for b in mounts if b["child_frame_id"] == frame]
    assert len(mounts) == 1
    assert "warning" not in r.stderr, r.stderr
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", str(out), "--sensor-mount",
                        "laser-frnt=0,0,0", *logs], capture_output=True, text=True, check=False)
    assert r.returncode == 0 and "--sensor-mount laser-frnt: no scan in that frame" in r.stderr, r.stderr
    t, q = mounts[0]["translation"], mounts[0]["rotation"]
    assert mounts[0]["parent_frame_id"] == "base_link"
    # Stamped 0: Foxglove finds a transform at or before each scan's time, also for scans older
    # than the first one in the file.
    assert mounts[0]["timestamp"] == {"sec": 0, "nsec": 0}
    assert (t["x"], t["y"], t["z"]) == (0.25, -0.1, 0.0)
    # A quarter turn about z: (x, y, z, w) = (0, 0, sin(pi/4), cos(pi/4)).
    assert q["z"] == pytest.approx(2 ** -0.5) and q["w"] == pytest.approx(2 ** -0.5) and q["x"] == q["y"] == 0.0


def test_foxglove_messages_carry_the_lcm_content(logs, converted):
    log = sextant.read_log(*logs)
    got = {}
    with open(converted, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            got.setdefault(channel.metadata["lcm_channel"], []).append((channel.topic, json.loads(message.data)))
    scan, body = log["LIDAR_FRONT"].messages[0], got["LIDAR_FRONT"][0][1]
    assert len(body["ranges"]) == scan.nranges
    assert body["start_angle"] == pytest.approx(scan.angle_min)
    assert body["end_angle"] == pytest.approx(scan.angle_min + scan.angle_increment * (scan.nranges - 1))
    for (topic, g), m in zip(got["MAP_GRID"], log["MAP_GRID"].messages):
        cells = base64.b64decode(g["data"])
        raw = zlib.decompress(bytes(m.data)) if m.compression == 1 else bytes(m.data)
        assert cells == raw and len(cells) == m.tile_width * m.tile_height
        assert g["column_count"] == m.tile_width and topic == f"MAP_GRID/tile_{m.tile_row}_{m.tile_col}"
        assert g["pose"]["position"]["x"] == pytest.approx(m.origin_x + m.tile_col * m.resolution)
    for (_, g), m in zip(got["PARTICLES"], log["PARTICLES"].messages):
        assert len(g["entities"][0]["spheres"]) == m.nparticles
    for (_, g), m in zip(got["CAMERA"], log["CAMERA"].messages):
        assert base64.b64decode(g["data"]) == bytes(m.data) and g["format"] == "png"
    for (_, g), m in zip(got["POSE_ESTIMATE"], log["POSE_ESTIMATE"].messages):
        assert g["pose"]["position"]["x"] == m.x and g["frame_id"] == "map"
    # Status from two logs: MCAP orders by log time, so compare by (daemon, utime).
    want = {(m.name, m.utime): m for m in log["SEXTANT_STATUS"].messages}
    have = {(g["name"], g["utime"]): g for _, g in got["SEXTANT_STATUS"]}
    assert have.keys() == want.keys()
    for k, g in have.items():
        assert len(g["channels"]) == want[k].nchannels and g["latency_p99"] == want[k].latency_p99


def test_help_and_bad_flags():
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--particle-size" in r.stdout
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", "/dev/null", "--particle-size", "0",
                        "x.lcmlog"], capture_output=True, text=True)
    assert r.returncode == 2 and "--particle-size" in r.stderr
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", "/dev/null", "--sensor-mount",
                        "a=0,0,0", "--sensor-mount", "a=1,0,0", "x.lcmlog"], capture_output=True, text=True)
    assert r.returncode == 2 and "given twice" in r.stderr, r.stderr
    r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", "/dev/null", "--sensor-mount",
                        "base_link=0,0,0", "x.lcmlog"], capture_output=True, text=True)
    assert r.returncode == 2 and "is the base frame" in r.stderr, r.stderr
    for bad in ("laser_front", "laser_front=1,2", "=1,2,3", "laser_front=1,x,3", "laser_front=1,nan,3"):
        r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", "/dev/null", "--sensor-mount", bad,
                            "x.lcmlog"], capture_output=True, text=True)
        assert r.returncode == 2 and "--sensor-mount" in r.stderr and bad in r.stderr, (bad, r.stderr)


def test_lcm_self_test_probes_are_skipped_and_garbled_payloads_fail(logs, outdir):
    """liblcm's udpm self-test probe (recorded by lcm-logger) is not a message: skipped, exit 0;
    a payload of a Sextant channel that does not decode is reported and fails the run (exit 1)."""
    import lcm

    src = next(ev for ev, m in sextant.iter_events(*logs) if m is not None and ev.channel == "LIDAR_FRONT")
    for name, extra, want_rc, want_text in (
            ("selftest", [("LCM_SELF_TEST", b"\x00probe")], 0, "LCM_SELF_TEST: 1 probes"),
            ("garbled", [("LCM_SELF_TEST", b"\x00probe"), ("LIDAR_FRONT", bytes(src.data[:20]))], 1,
             "LIDAR_FRONT: 1 messages, 1 not decodable")):
        path = outdir / f"{name}.lcmlog"
        log = lcm.EventLog(str(path), "w", overwrite=True)
        log.write_event(src.timestamp, src.channel, bytes(src.data))
        for channel, data in extra:
            log.write_event(src.timestamp + 1, channel, data)
        log.close()
        r = subprocess.run([sys.executable, "-m", "sextant.mcap_export", "--out", str(outdir / f"{name}.mcap"),
                            str(path)], capture_output=True, text=True, check=False)
        assert r.returncode == want_rc, (name, r.stdout, r.stderr)
        assert want_text in r.stdout, (name, r.stdout)
