"""The Python reader against the C++ tools on the same logs, message by message."""
import json
import subprocess

import lcm
import numpy as np
import pytest

import sextant
from sextant.dump import dump_lines

# Every Sextant channel the main job records (README: processes and channels), with its type.
EXPECTED = {
    "LIDAR_FRONT": "laser_scan_t", "ODOMETRY": "odometry2d_t", "GROUND_TRUTH": "pose2d_t",
    "WHEEL_TICKS": "wheel_ticks_t", "IMU": "imu_rates_t", "WHEEL_ODOMETRY": "odometry2d_t",
    "MAP_GRID": "occupancy_grid_t", "POSE_ESTIMATE": "pose2d_t", "PARTICLES": "particle_set_t",
    "MAP_TO_ODOM": "pose2d_t", "ICP_MOTION": "scan_registration_t", "ICP_POSE": "pose2d_t",
    "SEXTANT_STATUS": "daemon_status_t", "CAMERA": "image_t", "BALL_DETECTIONS": "ball_detections_t",
    "BALL_TRACK": "track_state_t",
}


@pytest.fixture(scope="session")
def cpp_lines(logs, bindir):
    r = subprocess.run([str(bindir / "tools/lcmlog_dump/sextant-lcmlog-dump"), *logs], capture_output=True,
                       text=True, check=False)
    assert r.returncode == 0, r.stderr
    return r.stdout.splitlines()


def test_every_channel_present_and_decoded(logs):
    log = sextant.read_log(*logs)
    for name, kind in EXPECTED.items():
        assert name in log, f"{name} missing from {logs}"
        assert log[name].type == kind
        assert len(log[name]) > 0
    for name, ch in log.items():
        assert ch.undecoded == 0, f"{name}: {ch.undecoded} payloads not decoded"
        assert len(ch.timestamp) == len(ch)


def test_python_dump_is_the_cpp_dump_message_by_message(logs, cpp_lines):
    py = [line for line, _ in dump_lines(*logs)]
    assert len(py) == len(cpp_lines)
    for k, (a, b) in enumerate(zip(py, cpp_lines)):
        assert a == b, f"event {k} differs:\n python {a[:400]}\n C++    {b[:400]}"


def test_numpy_columns_equal_the_cpp_values(logs, cpp_lines):
    cpp = {}
    for line in cpp_lines:
        d = json.loads(line)
        cpp.setdefault(d["channel"], []).append(d["msg"])
    log = sextant.read_log(*logs)
    scans = log["LIDAR_FRONT"]
    ranges = np.array([m["ranges"] for m in cpp["LIDAR_FRONT"]], dtype=np.float64)
    assert scans["ranges"].shape == ranges.shape == (len(scans), scans["nranges"][0])
    np.testing.assert_array_equal(scans["ranges"], ranges)
    for name in ("POSE_ESTIMATE", "GROUND_TRUTH", "ICP_POSE", "MAP_TO_ODOM"):
        ch = log[name]
        for f in ("x", "y", "theta"):
            np.testing.assert_array_equal(ch[f], [m[f] for m in cpp[name]])
        assert ch["cov"].shape == (len(ch), 9)
        np.testing.assert_array_equal(ch.utime, [m["utime"] for m in cpp[name]])
    st = log["SEXTANT_STATUS"]
    np.testing.assert_array_equal(st["latency_p99"], [m["latency_p99"] for m in cpp["SEXTANT_STATUS"]])
    assert set(st["name"]) == {m["name"] for m in cpp["SEXTANT_STATUS"]}
    parts = log["PARTICLES"]
    np.testing.assert_array_equal(parts["weight"], [m["weight"] for m in cpp["PARTICLES"]])


def test_each_payload_encodes_back_to_its_bytes(logs):
    n = 0
    for ev, msg in sextant.iter_events(*logs):
        assert msg is not None, ev.channel
        assert msg.encode() == ev.data, f"{ev.channel} event {ev.eventnum}"
        n += 1
    assert n > 1000


def test_garbled_payloads_are_reported_by_both(logs, bindir, outdir):
    """A truncated and a wrong-fingerprint payload: neither reader decodes them, both say so."""
    bad = outdir / "garbled.lcmlog"
    good = None
    for ev, _ in sextant.iter_events(logs[0]):
        if ev.channel == "POSE_ESTIMATE":
            good = ev.data
            break
    assert good is not None
    w = lcm.EventLog(str(bad), "w", overwrite=True)
    w.write_event(1, "POSE_ESTIMATE", good)
    w.write_event(2, "POSE_ESTIMATE", good[: len(good) // 2])
    w.write_event(3, "POSE_ESTIMATE", bytes([good[0] ^ 0xFF]) + good[1:])
    w.close()
    py = list(dump_lines(str(bad)))
    assert [ok for _, ok in py] == [True, False, False]
    r = subprocess.run([str(bindir / "tools/lcmlog_dump/sextant-lcmlog-dump"), str(bad)], capture_output=True,
                       text=True, check=False)
    assert r.returncode == 1
    assert r.stdout.splitlines() == [line for line, _ in py]
    assert sextant.read_log(str(bad))["POSE_ESTIMATE"].undecoded == 2


@pytest.mark.parametrize("channel", ["POSE_ESTIMATE", "GROUND_TRUTH", "ICP_POSE"])
def test_tum_export_is_sextant_localizer_tum(logs, bindir, outdir, channel):
    cpp = outdir / f"{channel}_cpp.tum"
    py = outdir / f"{channel}_py.tum"
    r = subprocess.run([str(bindir / "tools/trajectory_eval/sextant-localizer-tum"), "--channel", channel, logs[0],
                        str(cpp)], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    n = sextant.write_tum(str(py), sextant.read_log(logs[0], channels=[channel])[channel])
    assert n > 100
    assert py.read_text() == cpp.read_text()


def test_same_garbled_payloads_rejected_as_the_cpp_tool(fixture_dir, bindir):
    """The simulator's garbled payloads: Python rejects exactly the events C++ rejects."""
    garbled = str(fixture_dir / "garbled.lcmlog")
    r = subprocess.run([str(bindir / "tools/lcmlog_dump/sextant-lcmlog-dump"), garbled], capture_output=True,
                       check=False)
    assert r.returncode == 1
    cpp_bad = [k for k, line in enumerate(r.stdout.decode("utf-8", "replace").splitlines())
               if '"type":null' in line[:200] and line.count('"msg":') == 0]
    py_bad = [k for k, (_, msg) in enumerate(sextant.iter_events(garbled)) if msg is None]
    assert len(cpp_bad) > 10
    assert py_bad == cpp_bad
