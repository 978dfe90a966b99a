"""Sextant LCM logs in Python.

    import sextant
    log = sextant.read_log("run.lcmlog")           # {channel: Channel}
    est = log["POSE_ESTIMATE"]
    est.utime, est["x"], est["cov"]                 # numpy arrays, one row per message
    sextant.write_tum("estimate.tum", est)          # TUM trajectory, as sextant-localizer-tum

Message types come from sextant_lcmtypes (lcm-gen --python of lcmtypes/*.lcm, built by CMake).
"""
from .log import Channel, decode, iter_events, read_log, TYPES
from .tum import tum_lines, write_tum

__all__ = ["Channel", "decode", "iter_events", "read_log", "TYPES", "tum_lines", "write_tum"]
