#!/bin/sh
# Measures the log player on the whole Intel log inside a private network namespace (nothing
# leaves lo). Not a test: it takes about 4 minutes. Prints every figure with what produced it.
#   1. conversion: sextant-log-convert intel.clf.bz2 -> intel.lcmlog (time, message counts)
#   2. stock lcm-logplayer --speed $STOCK_SPEED replays it, stock lcm-logger records: compared
#      payload for payload with sextant-lcmlog-diff
#   3. sextant-logplayer --speed 1 --end 120 with sextant-replay-timing subscribed: |error| of each
#      receipt vs t0 + (utime - utime0)/speed
#   4. sextant-logplayer --speed 0 (whole log) with sextant-replay-timing and lcm-logger: msg/s, drops
# Usage: tools/logplayer/measure_replay.sh BIN_DIR [DATA_DIR] [OUT_DIR]
#   BIN_DIR = <build>/tools/logplayer; DATA_DIR default ../shared/data; OUT_DIR default /tmp/sextant-measure
set -eu
bin=$(cd "$1" && pwd)
data=${2:-$(dirname "$0")/../../../shared/data}
out=${3:-/tmp/sextant-measure}
STOCK_SPEED=${STOCK_SPEED:-10}
log="$data/radish/intel.clf.bz2"
[ -f "$log" ] || { echo "missing $log" >&2; exit 1; }
mkdir -p "$out"
echo "== 1. convert: $bin/sextant-log-convert $log $out/intel.lcmlog"
/usr/bin/time -f "conversion wall %e s, max RSS %M KiB" "$bin/sextant-log-convert" "$log" "$out/intel.lcmlog"
printf 'ODOM 0 0 0 0 0 0 1.0 probe 0\n' > "$out/probe.clf"
"$bin/sextant-log-convert" --rename ODOMETRY=SEXTANT_PROBE "$out/probe.clf" "$out/probe.lcmlog" 2>/dev/null

export BIN="$bin" OUT="$out" STOCK_SPEED
unshare -n sh -eu -c '
  ip link set lo up
  ip link set lo multicast on
  ip route add 224.0.0.0/4 dev lo
  URL="udpm://239.255.76.67:7667?ttl=0"
  # Receivers ask for a 4 MiB socket buffer (the default 208 KiB overflows in bursts; capped by
  # net.core.rmem_max).
  RXURL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
  start_logger() {
    rm -f "$1"
    # SCHED_FIFO (chrt) so the stock logger keeps up with the bursts of the log (up to 47 messages in
    # 10 ms of log time; lcm-logger drops past 30 queued messages).
    chrt -f 20 lcm-logger -q -f --flush-interval=50 --lcm-url="$RXURL" "$1" &
    logger=$!
    i=0
    while [ ! -s "$1" ] && [ $i -lt 100 ]; do
      "$BIN/sextant-logplayer" --speed 0 --quiet --no-keyboard --lcm-url "$URL" "$OUT/probe.lcmlog"
      sleep 0.1; i=$((i + 1))
    done
  }
  stop_logger() { sleep 1; kill -INT $logger; wait $logger || true; }

  echo "== 2. stock: chrt -f 20 lcm-logplayer --speed=$STOCK_SPEED --lcm-url=$URL intel.lcmlog, recorded by lcm-logger"
  start_logger "$OUT/stock_recorded.lcmlog"
  /usr/bin/time -f "stock replay wall %e s" chrt -f 20 lcm-logplayer --speed=$STOCK_SPEED --lcm-url="$URL" "$OUT/intel.lcmlog"
  stop_logger
  "$BIN/sextant-lcmlog-diff" --ignore SEXTANT_PROBE "$OUT/intel.lcmlog" "$OUT/stock_recorded.lcmlog" || true

  echo "== 3. timing: sextant-logplayer --realtime --speed 1 --end 120 + sextant-replay-timing --realtime --speed 1"
  "$BIN/sextant-replay-timing" --realtime --lcm-url "$RXURL" --speed 1 --idle 3 > "$OUT/timing_speed1.txt" &
  probe=$!
  sleep 1
  "$BIN/sextant-logplayer" --realtime --speed 1 --end 120 --no-keyboard --lcm-url "$URL" "$OUT/intel.lcmlog" 2>&1 | tail -6
  wait $probe || true
  cat "$OUT/timing_speed1.txt"

  echo "== 4. speed 0: sextant-logplayer --speed 0 (whole log) + sextant-replay-timing + lcm-logger"
  start_logger "$OUT/fast_recorded.lcmlog"
  "$BIN/sextant-replay-timing" --realtime --lcm-url "$RXURL" --channel "LIDAR_FRONT|ODOMETRY|POSE_RECORDED" --speed 0 --idle 3 > "$OUT/timing_speed0.txt" &
  probe=$!
  sleep 1
  "$BIN/sextant-logplayer" --speed 0 --no-keyboard --lcm-url "$URL" "$OUT/intel.lcmlog" 2>&1 | tail -5
  wait $probe || true
  stop_logger
  cat "$OUT/timing_speed0.txt"
  "$BIN/sextant-lcmlog-diff" --ignore SEXTANT_PROBE "$OUT/intel.lcmlog" "$OUT/fast_recorded.lcmlog" || true
'
