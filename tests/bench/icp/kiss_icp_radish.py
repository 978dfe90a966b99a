#!/usr/bin/env python3
"""KISS-ICP as a peer of Sextant's 2D lidar odometry on the Radish logs (manual benchmark).

For each log: sextant-lidar-odometry-eval runs Sextant's odometry with its defaults and writes the
exact laser-frame points it gave the odometry (--scans-out); KISS-ICP (pip package kiss-icp) runs
on the same points, each scan as 3D points with z = 0; the eval tool then scores KISS-ICP's pose
per scan (--peer-trajectory) with its own reference association (corrected-log scans matched to
raw scans by identical ranges) and its own 1 m / 10 m segment errors, beside Sextant's and the
wheel odometry's. Both CPU times (process CPU time per scan) come from the same invocation.

Not a CI test: it needs kiss-icp, which the project does not install (see
tests/bench/icp/kiss_icp_requirements.txt and tools/icp_tools/README.md, "Peer: KISS-ICP").
Without kiss-icp it says so and exits 2.

    python kiss_icp_radish.py --eval build/tools/icp_tools/sextant-lidar-odometry-eval \\
        --data ../shared/data/radish [--logs intel,fr079,csail] [--max-range 100] [--voxel V]
"""
import argparse
import math
import os
import re
import struct
import subprocess
import sys
import time

LOGS = {
    "intel": ("intel.clf.bz2", "intel-corrected.log.gz"),
    "fr079": ("fr079.clf.bz2", "freiburg-079-corrected.log.gz"),
    "csail": ("mit-csail.clf.bz2", "csail-corrected.log.gz"),
}
MAGIC = b"SXSCAN2D"
RECORD_HEAD = struct.Struct("=QddddQ")  # raw_index, stamp, x, y, theta, n (peer_exchange.hpp)


def read_scans(path, np):
    """The records of a --scans-out file: (raw_index, stamp, (x, y, theta), points n x 2)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != MAGIC:
        raise ValueError(f"{path}: not a sextant-lidar-odometry-eval --scans-out file")
    pos, out = 8, []
    while pos < len(data):
        if pos + RECORD_HEAD.size > len(data):
            raise ValueError(f"{path}: truncated record header at byte {pos}")
        index, stamp, x, y, theta, n = RECORD_HEAD.unpack_from(data, pos)
        pos += RECORD_HEAD.size
        if pos + 16 * n > len(data):
            raise ValueError(f"{path}: record {len(out)} claims {n} points past the end")
        pts = np.frombuffer(data, dtype=np.float64, count=2 * n, offset=pos).reshape(n, 2)
        pos += 16 * n
        out.append((index, stamp, (x, y, theta), pts))
    return out


def kiss_config(args):
    """KISSConfig as the kiss_icp_pipeline command builds it (config/parser.py load_config):
    defaults, max_range from the command line, voxel_size = max_range / 100 unless given."""
    from kiss_icp.config.parser import load_config

    cfg = load_config(None, max_range=args.max_range)
    if args.voxel is not None:
        cfg.mapping.voxel_size = args.voxel
    # One thread, as Sextant's odometry runs. KISS-ICP sets TBB's process-wide parallelism once,
    # from the first Preprocessor / Registration built in the process.
    cfg.registration.max_num_threads = args.threads
    return cfg


def run_kiss(scans, cfg, prediction, np):
    """KISS-ICP's KissICP.register_frame per scan; returns poses (x, y, theta) by raw index, the
    CPU time per scan [s] and the largest |z| and tilt [rad] of any pose (planarity check)."""
    from kiss_icp.kiss_icp import KissICP

    odom = KissICP(config=cfg)
    empty = np.zeros(0)
    poses = {}
    cpu = 0.0
    max_z = max_tilt = 0.0
    prev_wheel = None
    for index, _stamp, wheel, pts in scans:
        frame = np.zeros((len(pts), 3))
        frame[:, :2] = pts
        if prediction == "odom" and prev_wheel is not None:
            # Wheel odometry as the initial guess instead of constant velocity: last_delta is
            # what register_frame composes onto the last pose (kiss_icp.py).
            odom.last_delta = se2_delta(prev_wheel, wheel, np)
        prev_wheel = wheel
        c0 = time.process_time()
        odom.register_frame(frame, empty)  # no per-point stamps: deskewing is skipped
        cpu += time.process_time() - c0
        t = odom.last_pose
        poses[index] = (t[0, 3], t[1, 3], math.atan2(t[1, 0], t[0, 0]))
        max_z = max(max_z, abs(t[2, 3]))
        max_tilt = max(max_tilt, math.acos(max(-1.0, min(1.0, t[2, 2]))))
    return poses, cpu / max(1, len(scans)), max_z, max_tilt


def se2_delta(a, b, np):
    """4x4 transform a^-1 b of two (x, y, theta) poses."""
    ca, sa = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    th = b[2] - a[2]
    t = np.eye(4)
    t[0, 0], t[0, 1], t[1, 0], t[1, 1] = math.cos(th), -math.sin(th), math.sin(th), math.cos(th)
    t[0, 3], t[1, 3] = ca * dx + sa * dy, -sa * dx + ca * dy
    return t


def run_eval(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"kiss_icp_radish: {' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


SEG = re.compile(r"^segment +([0-9.]+) m \((\d+) segments\): lidar ([0-9.]+) m ([0-9.]+) deg \| "
                 r"wheel ([0-9.]+) m ([0-9.]+) deg \| ratio t ([0-9.]+) h ([0-9.]+)", re.M)
PEER = re.compile(r"^peer segment +([0-9.]+) m \((\d+) segments\): peer ([0-9.]+) m ([0-9.]+) "
                  r"deg \| ratio to wheel t ([0-9.]+) h ([0-9.]+)", re.M)
CPU = re.compile(r"cpu per scan ([0-9.]+) ms, mean scan period ([0-9.]+) ms")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--eval", required=True, help="path of sextant-lidar-odometry-eval")
    ap.add_argument("--data", required=True, help="the Radish folder (shared data radish/)")
    ap.add_argument("--logs", default="intel,fr079,csail", help="comma list of " + ",".join(LOGS))
    ap.add_argument("--out", default="out/kiss-icp-radish", help="folder for scans and trajectories")
    ap.add_argument("--max-range", type=float, default=None,
                    help="KISS-ICP data.max_range [m] (default: KISS-ICP's, 100)")
    ap.add_argument("--voxel", type=float, default=None,
                    help="KISS-ICP mapping.voxel_size [m] (default: max_range / 100)")
    ap.add_argument("--threads", type=int, default=1, help="KISS-ICP max_num_threads [1]")
    ap.add_argument("--prediction", choices=["constvel", "odom"], default="constvel",
                    help="KISS-ICP's initial guess: its own constant velocity (its pipeline) or "
                         "the raw wheel odometry delta [constvel]")
    ap.add_argument("--sextant-args", default="",
                    help="extra options for Sextant's runs, e.g. '--prediction constvel "
                         "--fusion off'")
    args = ap.parse_args()
    try:
        import numpy as np
        import kiss_icp
    except ModuleNotFoundError as e:
        print(f"kiss_icp_radish: {e.name} is not installed; this peer needs "
              "'pip install -r tests/bench/icp/kiss_icp_requirements.txt' (kiss-icp 1.2.3)",
              file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    cfg = kiss_config(args)
    print(f"KISS-ICP {kiss_icp.__version__}, prediction {args.prediction}, config "
          f"{cfg.model_dump(exclude={'out_dir'})}")
    rows = []
    for name in args.logs.split(","):
        if name not in LOGS:
            sys.exit(f"kiss_icp_radish: unknown log '{name}' (one of {', '.join(LOGS)})")
        raw, corrected = (os.path.join(args.data, f) for f in LOGS[name])
        scans_file = os.path.join(args.out, f"{name}.scans")
        peer_file = os.path.join(args.out, f"{name}.kiss.traj")
        extra = args.sextant_args.split()
        ours = run_eval([args.eval, *extra, "--scans-out", scans_file, raw, corrected])
        scans = read_scans(scans_file, np)
        poses, kiss_cpu, max_z, max_tilt = run_kiss(scans, cfg, args.prediction, np)
        with open(peer_file, "w") as f:
            f.write("# raw_index x y theta: KISS-ICP pose of each raw scan's laser\n")
            for index in sorted(poses):
                x, y, th = poses[index]
                f.write(f"{index} {x:.12g} {y:.12g} {th:.12g}\n")
        scored = run_eval([args.eval, *extra, "--peer-trajectory", peer_file, raw, corrected])
        our_cpu, period = (float(v) for v in CPU.search(ours).groups())
        seg = {m[0]: m for m in SEG.findall(scored)}
        peer = {m[0]: m for m in PEER.findall(scored)}
        print(f"\n{name}: {len(scans)} scans; KISS-ICP max |z| {max_z:.2e} m, max tilt "
              f"{math.degrees(max_tilt):.2e} deg")
        print(f"  cpu per scan: Sextant {our_cpu:.3f} ms, KISS-ICP {kiss_cpu * 1e3:.3f} ms "
              f"(KISS-ICP / Sextant {kiss_cpu * 1e3 / our_cpu:.2f}), scan period {period:.1f} ms")
        for length in seg:
            s, p = seg[length], peer[length]
            print(f"  {float(length):4.0f} m ({s[1]} segments): Sextant {s[2]} m {s[3]} deg "
                  f"(ratio t {s[6]} h {s[7]}) | KISS-ICP {p[2]} m {p[3]} deg (ratio t {p[4]} "
                  f"h {p[5]}) | wheel {s[4]} m {s[5]} deg")
        rows.append((name, seg, peer, our_cpu, kiss_cpu * 1e3, period))
    print("\n| log | 1 m Sextant (t, h) | 1 m KISS-ICP (t, h) | 10 m Sextant (t, h) | "
          "10 m KISS-ICP (t, h) | CPU / scan Sextant, KISS-ICP (ratio) |")
    print("|---|---|---|---|---|---|")
    for name, seg, peer, our_cpu, kiss_cpu, _ in rows:
        cells = []
        for length in ("1.0", "10.0"):
            s, p = seg[length], peer[length]
            cells.append(f"{s[2]} m {s[3]}° ({s[6]}, {s[7]})")
            cells.append(f"{p[2]} m {p[3]}° ({p[4]}, {p[5]})")
        print(f"| {name} | {' | '.join(cells)} | {our_cpu:.2f}, {kiss_cpu:.2f} ms "
              f"({kiss_cpu / our_cpu:.2f}x) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
