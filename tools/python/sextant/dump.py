"""Every event of LCM logs as one JSON line, the same text as the C++ sextant-lcmlog-dump."""
from __future__ import annotations

import argparse
import sys
import zlib
from typing import Any, List

from .log import iter_events


def _str(s: str) -> str:
    out = ['"']
    for c in s:
        if c in '"\\':
            out.append("\\" + c)
        elif ord(c) < 0x20:
            out.append("\\u%04x" % ord(c))
        else:
            out.append(c)
    out.append('"')
    return "".join(out)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v:
            return '"nan"'
        if v in (float("inf"), float("-inf")):
            return '"inf"' if v > 0 else '"-inf"'
        return "%.17g" % v
    if isinstance(v, str):
        return _str(v)
    if isinstance(v, (bytes, bytearray)):
        return '{"size":%d,"crc32":%d}' % (len(v), zlib.crc32(v))
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_value(x) for x in v) + "]"
    if hasattr(v, "__slots__"):
        return _message(v)
    raise TypeError(f"no JSON for {type(v)}")


def _message(m: Any) -> str:
    return "{" + ",".join(_str(k) + ":" + _value(getattr(m, k)) for k in m.__slots__) + "}"


def dump_lines(*paths: str):
    """(line, decoded) per event: the JSON text and whether the payload decoded."""
    for ev, msg in iter_events(*paths):
        head = '{"event":%d,"timestamp":%d,"channel":%s' % (ev.eventnum, ev.timestamp, _str(ev.channel))
        if msg is not None:
            yield head + ',"type":%s,"msg":%s}' % (_str(type(msg).__name__), _message(msg)), True
        else:
            yield head + ',"type":null,"size":%d,"crc32":%d}' % (len(ev.data), zlib.crc32(ev.data)), False


def main(argv: List[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="sextant-log-dump-py",
                                description="Every event of LCM logs as one JSON line (the text of sextant-lcmlog-dump).")
    p.add_argument("logs", nargs="+")
    a = p.parse_args(argv)
    ok = True
    for line, decoded in dump_lines(*a.logs):
        ok &= decoded
        sys.stdout.write(line + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
