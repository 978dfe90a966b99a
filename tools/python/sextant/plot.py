"""sextant-plot-run: a run at a glance with matplotlib: the trajectories over the map, and each
daemon's handler latency from SEXTANT_STATUS.

    sextant-plot-run --map out/main/intel_map/map_view.yaml --out run.png out/main/intel_localizer_out.lcmlog

The map is a ROS map_server YAML (image, resolution, origin), drawn in metres."""
from __future__ import annotations

import argparse
import os
import sys
from typing import Dict, List, Optional, Tuple

import numpy as np

from .log import Channel, read_log

POSE_TYPES = ("pose2d_t", "odometry2d_t")


def read_map_yaml(path: str) -> Tuple[str, float, Tuple[float, float]]:
    """(image path, resolution [m], origin (x, y) [m]) of a ROS map_server YAML."""
    image, res, origin = None, None, None
    with open(path) as f:
        for line in f:
            key, _, val = line.partition(":")
            key, val = key.strip(), val.strip()
            if key == "image":
                image = val.strip("'\"")
            elif key == "resolution":
                res = float(val)
            elif key == "origin":
                origin = tuple(float(v) for v in val.strip("[]").split(",")[:2])
    if image is None or res is None or origin is None:
        raise ValueError(f"{path}: needs image, resolution and origin")
    if not os.path.isabs(image):
        image = os.path.join(os.path.dirname(path), image)
    return image, res, origin  # type: ignore[return-value]


def plot_run(log: Dict[str, Channel], out: str, map_yaml: Optional[str] = None,
             pose_channels: Optional[List[str]] = None) -> List[str]:
    """Writes the figure; returns the pose channels drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    poses = pose_channels or [n for n, c in sorted(log.items()) if c.type in POSE_TYPES and len(c) > 1]
    status = log.get("SEXTANT_STATUS")
    fig, (ax, lat) = plt.subplots(1, 2, figsize=(14, 6), gridspec_kw={"width_ratios": [1.2, 1]})
    if map_yaml:
        image, res, (ox, oy) = read_map_yaml(map_yaml)
        img = plt.imread(image)
        h, w = img.shape[:2]
        ax.imshow(img, cmap="gray", extent=(ox, ox + w * res, oy, oy + h * res), origin="upper")
    for name in poses:
        c = log[name]
        ax.plot(c["x"], c["y"], lw=1.0, label=f"{name} ({len(c)})")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("trajectories" + (" over " + os.path.basename(map_yaml) if map_yaml else ""))
    if poses:
        ax.legend(loc="best", fontsize=8)
        xs = np.concatenate([log[n]["x"] for n in poses])
        ys = np.concatenate([log[n]["y"] for n in poses])
        pad = 2.0
        ax.set_xlim(xs.min() - pad, xs.max() + pad)
        ax.set_ylim(ys.min() - pad, ys.max() + pad)
    if status is not None and len(status):
        names = np.array(status["name"])
        t = status["uptime"]
        for d in sorted(set(names)):
            sel = names == d
            lat.plot(t[sel], status["latency_p50"][sel] * 1e-3, label=f"{d} p50")
            lat.plot(t[sel], status["latency_p99"][sel] * 1e-3, "--", label=f"{d} p99")
        lat.legend(loc="best", fontsize=8)
    else:
        lat.text(0.5, 0.5, "no SEXTANT_STATUS in the log", ha="center", transform=lat.transAxes)
    lat.set_xlabel("daemon uptime [s]")
    lat.set_ylabel("handler latency [ms]")
    lat.set_title("daemon latency (SEXTANT_STATUS)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return poses


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="sextant-plot-run", description=__doc__.split("\n\n")[0])
    p.add_argument("logs", nargs="+", metavar="LOG")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--map", help="ROS map_server YAML drawn under the trajectories")
    p.add_argument("--channels", help="comma-separated pose channels (default: every pose channel)")
    a = p.parse_args(argv)
    log = read_log(*a.logs)
    chans = a.channels.split(",") if a.channels else None
    for c in chans or []:
        if c not in log:
            p.error(f"--channels: no {c} in the logs")
    drawn = plot_run(log, a.out, a.map, chans)
    print(f"sextant-plot-run: {', '.join(drawn) or 'no pose channels'} -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
