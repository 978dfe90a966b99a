"""The plotting example: trajectories over the map PNG and the daemons' latency."""
import subprocess
import sys

import numpy as np

import sextant
from sextant.plot import plot_run


def test_plot_writes_a_figure_with_the_trajectories(logs, fixture_dir, outdir):
    log = sextant.read_log(*logs)
    out = outdir / "run.png"
    drawn = plot_run(log, str(out), str(fixture_dir / "truth_map.yaml"), ["GROUND_TRUTH", "POSE_ESTIMATE"])
    assert drawn == ["GROUND_TRUTH", "POSE_ESTIMATE"]
    import matplotlib.image as mpimg
    img = mpimg.imread(out)
    assert img.shape[0] >= 400 and img.shape[1] >= 800
    # Not blank: many distinct colours (map, two lines, latency curves).
    colours = np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 50


def test_plot_cli(logs, outdir):
    out = outdir / "cli.png"
    r = subprocess.run([sys.executable, "-m", "sextant.plot", "--out", str(out), *logs], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "POSE_ESTIMATE" in r.stdout and out.stat().st_size > 10000
