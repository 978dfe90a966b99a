"""TUM trajectories (t x y z qx qy qz qw) from pose2d_t channels, as sextant-localizer-tum."""
from __future__ import annotations

import argparse
import math
import sys
from typing import List

from .log import Channel, read_log


def tum_lines(poses: Channel) -> List[str]:
    """One TUM line per pose2d_t message: t = utime in seconds, z = 0, yaw-only quaternion."""
    if poses.type not in ("pose2d_t", "odometry2d_t"):
        raise ValueError(f"{poses.name} holds {poses.type or 'nothing decodable'}, not pose2d_t/odometry2d_t")
    return ["%.6f %.9g %.9g 0 0 0 %.9g %.9g" % (m.utime * 1e-6, m.x, m.y, math.sin(0.5 * m.theta),
                                                 math.cos(0.5 * m.theta)) for m in poses.messages]


def write_tum(path: str, poses: Channel) -> int:
    lines = tum_lines(poses)
    with open(path, "w") as f:
        f.writelines(line + "\n" for line in lines)
    return len(lines)


def main(argv: List[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="sextant-log-tum",
                                description="The pose2d_t (or odometry2d_t) messages of one channel of an LCM log as a TUM trajectory.")
    p.add_argument("log")
    p.add_argument("out")
    p.add_argument("--channel", default="POSE_ESTIMATE", help="channel to export (default POSE_ESTIMATE)")
    a = p.parse_args(argv)
    log = read_log(a.log, channels=[a.channel])
    if a.channel not in log:
        print(f"sextant-log-tum: no {a.channel} in {a.log}", file=sys.stderr)
        return 1
    n = write_tum(a.out, log[a.channel])
    print(f"sextant-log-tum: {n} poses of {a.channel} written to {a.out}", file=sys.stderr)
    return 0 if log[a.channel].undecoded == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
