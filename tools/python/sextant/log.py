"""Reading Sextant LCM event logs (the PyPI lcm package's EventLog) into numpy arrays."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, Iterator, List, Optional, Tuple

import lcm
import numpy as np
import sextant_lcmtypes

# Every Sextant message class by its 8-byte wire fingerprint.
TYPES: Dict[bytes, type] = {}
for _name in dir(sextant_lcmtypes):
    _cls = getattr(sextant_lcmtypes, _name)
    if isinstance(_cls, type) and hasattr(_cls, "_get_packed_fingerprint"):
        TYPES[_cls._get_packed_fingerprint()] = _cls


def decode(data: bytes) -> Optional[Any]:
    """The Sextant message in an LCM payload, or None (unknown fingerprint, bad payload)."""
    cls = TYPES.get(bytes(data[:8]))
    if cls is None:
        return None
    try:
        return cls.decode(data)
    except Exception:  # truncated or garbled payloads: struct.error, ValueError, UnicodeError
        return None


def iter_events(*paths: "os.PathLike[str] | str") -> Iterator[Tuple[Any, Optional[Any]]]:
    """(event, decoded message or None) for every event of the logs, in file order.

    event has eventnum, timestamp [us, receive time], channel and data (the payload)."""
    for path in paths:
        log = lcm.EventLog(os.fspath(path), "r")
        try:
            for ev in log:
                yield ev, decode(ev.data)
        finally:
            log.close()


@dataclass
class Channel:
    """The messages of one channel.

    utime and timestamp are int64 arrays (message stamp, log receive time; microseconds). Each
    field of the message type is available as channel[field]: numbers as a 1-D array, fixed
    arrays and variable arrays of one length in every message as a 2-D array (one row per
    message), strings and variable arrays of changing length as lists."""

    name: str
    type: str
    timestamp: np.ndarray
    messages: List[Any] = field(repr=False)
    undecoded: int = 0
    _cache: Dict[str, Any] = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return len(self.messages)

    @property
    def utime(self) -> np.ndarray:
        return self["utime"]

    @property
    def fields(self) -> List[str]:
        return list(self.messages[0].__slots__) if self.messages else []

    def __getitem__(self, name: str) -> Any:
        if name not in self._cache:
            self._cache[name] = _column([getattr(m, name) for m in self.messages])
        return self._cache[name]


def _column(values: List[Any]) -> Any:
    if not values:
        return np.zeros(0)
    v0 = values[0]
    if isinstance(v0, bool):
        return np.array(values, dtype=bool)
    if isinstance(v0, int):
        return np.array(values, dtype=np.int64)
    if isinstance(v0, float):
        return np.array(values, dtype=np.float64)
    if isinstance(v0, (list, tuple)):
        numeric = all(_numeric(v) for v in values)
        if numeric and v0 and all(len(v) == len(v0) for v in values):
            try:
                return np.array(values)  # one length (and shape) in every message: 2-D or more
            except ValueError:
                pass
        return [np.array(v) if numeric else v for v in values]
    return values


def _numeric(v: Any) -> bool:
    """A (nested) list or tuple of numbers."""
    return all(_numeric(x) if isinstance(x, (list, tuple)) else isinstance(x, (int, float)) for x in v)


def read_log(*paths: "os.PathLike[str] | str", channels: Optional[Iterable[str]] = None) -> Dict[str, Channel]:
    """Every channel of the logs (or only `channels`) decoded, in file order."""
    wanted = set(channels) if channels is not None else None
    out: Dict[str, Channel] = {}
    stamps: Dict[str, List[int]] = {}
    for ev, msg in iter_events(*paths):
        if wanted is not None and ev.channel not in wanted:
            continue
        ch = out.get(ev.channel)
        if ch is None:
            ch = out[ev.channel] = Channel(ev.channel, "", np.zeros(0, np.int64), [])
            stamps[ev.channel] = []
        if msg is None:
            ch.undecoded += 1
            continue
        ch.type = type(msg).__name__
        ch.messages.append(msg)
        stamps[ev.channel].append(ev.timestamp)
    for name, ch in out.items():
        ch.timestamp = np.array(stamps[name], dtype=np.int64)
    return out
