"""Example: the localizer's estimate and the ground truth over the map, and latency, from the
Python reader directly (what sextant-plot-run does, spelled out).

    python tools/python/examples/plot_localizer_run.py sim.lcmlog localizer_out.lcmlog map.yaml out.png
"""
import sys

import sextant
from sextant.plot import plot_run

sim, est, map_yaml, out = sys.argv[1:5]
log = sextant.read_log(sim, est)
for name in ("GROUND_TRUTH", "POSE_ESTIMATE"):
    c = log[name]
    print(f"{name}: {len(c)} poses, x in [{c['x'].min():.2f}, {c['x'].max():.2f}] m")
plot_run(log, out, map_yaml, ["GROUND_TRUTH", "POSE_ESTIMATE"])
print("wrote", out)
