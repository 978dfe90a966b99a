#!/bin/sh
# Multi-process round trip in a private network namespace:
#   sextant-log-convert (first 20 s of the Intel log) -> sextant-logplayer --speed 5 over
#   udpm://239.255.76.67:7667?ttl=0 -> stock lcm-logger, then the recording is compared payload for
#   payload (channel, bytes, order) with the converted source.
# Usage: netns_roundtrip.sh BIN_DIR DATA_DIR OUT_DIR      Exit 77 = skipped (ctest SKIP_RETURN_CODE).
# Traffic never leaves the namespace: its only interface is lo, with the multicast route on lo.
set -eu
bin=$1
data=$2
out=$3
log="$data/radish/intel.clf.bz2"
[ -f "$log" ] || { echo "SKIP: missing $log"; exit 77; }
command -v lcm-logger >/dev/null 2>&1 || { echo "SKIP: lcm-logger not installed"; exit 77; }
command -v ip >/dev/null 2>&1 || { echo "SKIP: ip (iproute2) not installed"; exit 77; }
unshare -n true 2>/dev/null || { echo "SKIP: unshare -n not permitted here"; exit 77; }
mkdir -p "$out"
rm -f "$out/source.lcmlog" "$out/recorded.lcmlog" "$out/probe.lcmlog"

"$bin/sextant-log-convert" --end 20 "$log" "$out/source.lcmlog"
printf 'ODOM 0 0 0 0 0 0 1.0 probe 0\n' > "$out/probe.clf"
"$bin/sextant-log-convert" --rename ODOMETRY=SEXTANT_PROBE "$out/probe.clf" "$out/probe.lcmlog"

export BIN="$bin" OUT="$out"
unshare -n sh -eu -c '
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  URL="udpm://239.255.76.67:7667?ttl=0"
  lcm-logger -q -f --flush-interval=50 --lcm-url="$URL&recv_buf_size=4194304" "$OUT/recorded.lcmlog" &
  logger=$!
  # Ready when a probe message shows up in the recording (at most ~10 s).
  i=0
  while [ ! -s "$OUT/recorded.lcmlog" ] && [ $i -lt 100 ]; do
    kill -0 $logger 2>/dev/null || { echo "lcm-logger exited"; exit 1; }
    "$BIN/sextant-logplayer" --speed 0 --quiet --no-keyboard --lcm-url "$URL" "$OUT/probe.lcmlog"
    sleep 0.1
    i=$((i + 1))
  done
  "$BIN/sextant-logplayer" --speed 5 --quiet --no-keyboard --lcm-url "$URL" "$OUT/source.lcmlog"
  sleep 0.5
  kill -INT $logger
  wait $logger || true
'
"$bin/sextant-lcmlog-diff" --ignore SEXTANT_PROBE "$out/source.lcmlog" "$out/recorded.lcmlog"
