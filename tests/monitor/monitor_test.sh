#!/bin/sh
# sextant-monitor against daemons started by sextant-launch, over LCM UDP multicast inside a
# private network namespace (its only interface is lo, multicast routed on lo, ttl=0): no
# traffic leaves the host.
# Usage: monitor_test.sh CASE BUILD_DIR OUT_DIR          Exit 77 = skipped.
#   once   --once --json / --once against a mapper (status every 0.5 s) and a localizer fed
#          ODOMETRY at 10 Hz by sextant-logplayer: pids equal the launcher's, rates match the
#          publication rates; no daemon -> exit 1; a bad URL -> exit 2
#   tmux   the terminal view in a tmux pane (send-keys / capture-pane) on a three-daemon stack:
#          redrawn in place, the mapper's row turns stale within 3 s of its exit, a daemon
#          killed and restarted by the launcher shows its new pid and 1 restart, q quits
set -u
case_name=$1
build=$2
out=$3/$case_name
if [ -z "${SEXTANT_IN_NETNS:-}" ]; then
  command -v ip >/dev/null 2>&1 || { echo "SKIP: ip (iproute2) not installed"; exit 77; }
  unshare -n true 2>/dev/null || { echo "SKIP: unshare -n not permitted here"; exit 77; }
  if [ "$case_name" = tmux ]; then
    command -v tmux >/dev/null 2>&1 || { echo "SKIP: tmux not installed"; exit 77; }
  fi
  SEXTANT_IN_NETNS=1 exec unshare -n sh "$0" "$@"
fi
ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || exit 1
URL='udpm://239.255.76.67:7667?ttl=0'
launch=$build/tools/launch/sextant-launch
monitor=$build/tools/monitor/sextant-monitor
mkdir -p "$out"
rm -rf "$out"/*
cd "$out" || exit 1
log=$out/launch.log
L=

fail() {
  echo "FAIL: $*"
  for f in "$log" "$out"/monitor.* "$out"/pane.txt; do
    [ -f "$f" ] && { echo "---- $f"; cat "$f"; }
  done
  [ -n "$L" ] && kill -KILL "$L" 2>/dev/null
  [ -S "$out/tmux.sock" ] && tmux -S "$out/tmux.sock" kill-server 2>/dev/null
  exit 1
}

# wait_for FILE PATTERN SECONDS (grep -E)
wait_for() {
  i=0
  while ! grep -qE "$2" "$1" 2>/dev/null; do
    i=$((i + 1))
    [ $i -gt $(($3 * 10)) ] && fail "no line matching '$2' in $1 within $3 s"
    sleep 0.1
  done
}

started() {
  grep -E "sextant-launch: (re)?start $1 " "$log" | tail -n 1 | sed -E 's/.* pid ([0-9]+).*/\1/'
}

# start_stack N: starts the launcher on stack.conf and waits for N effective-config lines
# ($log is truncated first, in this shell, so no wait reads an earlier run's lines).
start_stack() {
  : > "$log"
  "$launch" stack.conf > "$log" 2>&1 &
  L=$!
  i=0
  while [ "$(grep -c 'effective config:' "$log" 2>/dev/null)" -lt "$1" ]; do
    i=$((i + 1))
    [ $i -gt 150 ] && fail "the daemons did not start within 15 s"
    sleep 0.1
  done
}

stop_stack() {
  kill -TERM "$L"
  i=0
  while kill -0 "$L" 2>/dev/null; do
    i=$((i + 1))
    [ $i -gt 300 ] && fail "launcher still running 30 s after SIGTERM"
    sleep 0.1
  done
  wait "$L"
  rc=$?
  L=
  [ "$rc" -eq 0 ] || fail "launcher exit code $rc"
}

# field JSON_FILE DAEMON KEY: the value of "KEY": in DAEMON's object (numbers, strings, bools).
field() {
  sed -E 's/\{"name":/\n{"name":/g' "$1" | grep "^{\"name\":\"$2\"" |
    sed -E "s/.*\"$3\":(\"[^\"]*\"|[^,}]*).*/\1/" | head -n 1
}

# channel_field JSON_FILE DAEMON CHANNEL KEY: the same inside one channel object.
channel_field() {
  sed -E 's/\{"name":/\n{"name":/g' "$1" | grep "^{\"name\":\"$2\"" |
    sed -E 's/\{"channel":/\n{"channel":/g' | grep "^{\"channel\":\"$3\"" |
    sed -E "s/.*\"$4\":(\"[^\"]*\"|[^,}]*).*/\1/" | head -n 1
}

# within VALUE LO HI
within() { awk -v v="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(v != "" && v != "null" && v + 0 >= lo && v + 0 <= hi) }'; }

case $case_name in
once)
  printf 'lcm-url = %s\n[mapper]\nargs = --status_period 0.5 --scan_in SCAN_M\n[localizer]\n' "$URL" > stack.conf
  start_stack 2
  # 10 Hz ODOMETRY for 8 s of log time, played at real time during the monitor's window.
  : > odom.clf
  k=0
  while [ $k -lt 80 ]; do
    t=$(awk -v k=$k 'BEGIN { printf "%.3f", 100 + 0.1 * k }')
    echo "ODOM 0 0 0 0 0 0 $t monitor-test $t" >> odom.clf
    k=$((k + 1))
  done
  timeout 30 "$build/tools/logplayer/sextant-log-convert" odom.clf odom.lcmlog > monitor.convert 2>&1 ||
    fail "sextant-log-convert"
  timeout 30 "$build/tools/logplayer/sextant-logplayer" --quiet --no-keyboard --lcm-url "$URL" odom.lcmlog &
  P=$!
  sleep 2
  timeout 20 "$monitor" --once --json --window 3 --lcm-url "$URL" > monitor.json 2> monitor.err
  rc=$?
  [ "$rc" -eq 0 ] || fail "--once --json exit code $rc"
  timeout 20 "$monitor" --once --lcm-url "$URL" > monitor.table 2>> monitor.err || fail "--once"
  wait "$P"
  [ "$(field monitor.json mapper pid)" = "$(started mapper)" ] || fail "mapper pid"
  [ "$(field monitor.json localizer pid)" = "$(started localizer)" ] || fail "localizer pid"
  [ "$(field monitor.json mapper state)" = '"running"' ] || fail "mapper state"
  [ "$(field monitor.json mapper stale)" = false ] || fail "mapper stale"
  [ "$(field monitor.json mapper restarts)" = 0 ] || fail "mapper restarts"
  # The mapper publishes its status every 0.5 s: 2 per second on its own clock (one report
  # apart, so the tolerance covers the timer's lateness under load, +-20 %).
  r=$(channel_field monitor.json mapper SEXTANT_STATUS rate_hz)
  within "$r" 1.6 2.4 || fail "mapper status rate $r, expected 2"
  [ "$(channel_field monitor.json mapper SCAN_M input)" = true ] || fail "mapper input SCAN_M"
  r=$(channel_field monitor.json localizer ODOMETRY rate_hz)
  within "$r" 7 13 || fail "localizer ODOMETRY rate $r, expected 10"
  r=$(channel_field monitor.json localizer SEXTANT_STATUS rate_hz)
  within "$r" 0.8 1.2 || fail "localizer status rate $r, expected 1"
  grep -qE "^DAEMON +PID +STATE +UPTIME" monitor.table || fail "table header"
  grep -qE "^mapper +$(started mapper) +running " monitor.table || fail "table mapper row"
  grep -qE "^localizer +$(started localizer) +(running|degraded) " monitor.table ||
    fail "table localizer row"
  [ "$(wc -l < monitor.table)" -eq 3 ] || fail "table: expected a header and two rows"
  # Nobody on the channel: exit 1 and say so. A bad URL: exit 2.
  timeout 20 "$monitor" --once --window 1 --channel NOBODY --lcm-url "$URL" > monitor.none 2>&1
  [ $? -eq 1 ] || fail "--once on a silent channel should exit 1"
  grep -qF "sextant-monitor: no daemon status on NOBODY within 1.0 s" monitor.none || fail "silent message"
  timeout 20 "$monitor" --lcm-url bogus://x > monitor.bad 2>&1
  [ $? -eq 2 ] || fail "a bad URL should exit 2"
  grep -qF "sextant-monitor: --lcm-url 'bogus://x': cannot create LCM" monitor.bad || fail "bad URL message"
  timeout 10 "$monitor" --help > monitor.help 2>&1 || fail "--help exit code"
  grep -q "^usage: sextant-monitor \[options\]" monitor.help || fail "--help text"
  grep -qE -- "^  --stale-after=<number> +\(config file: stale_after\)" monitor.help ||
    fail "--help: --stale-after"
  grep -A2 -- "--stale-after=<number>" monitor.help | grep -qF "default: 2.5, range [0.01, 86400]" ||
    fail "--help: --stale-after default"
  stop_stack
  ;;
tmux)
  printf 'lcm-url = %s\n[mapper]\n[localizer]\n[icp-odometry]\n' "$URL" > stack.conf
  start_stack 3
  T="tmux -S $out/tmux.sock -f /dev/null"
  $T new-session -d -s mon -x 200 -y 20 sh || fail "tmux new-session"
  $T send-keys -t mon "'$monitor' --period 0.2 --lcm-url '$URL'; echo monitor-exit-\$?" Enter
  capture() { $T capture-pane -p -t mon > pane.txt; }
  # until_pane PATTERN SECONDS: capture until the pane matches (grep -E).
  until_pane() {
    i=0
    while capture && ! grep -qE "$1" pane.txt; do
      i=$((i + 1))
      [ $i -gt $(($2 * 10)) ] && fail "pane never matched '$1' within $2 s"
      sleep 0.1
    done
  }
  m=$(started mapper)
  until_pane "^mapper +$m +running" 10
  until_pane "^localizer +$(started localizer) +(running|degraded)" 10
  until_pane "^icp_odometry +$(started icp-odometry) +running" 10
  [ "$(grep -c '^DAEMON' pane.txt)" -eq 1 ] || fail "the view scrolled instead of redrawing in place"
  grep -qF "3 daemon(s)" pane.txt || fail "header"
  # Stop the mapper (exit 0: the launcher does not restart it); its row turns stale.
  kill -TERM "$m"
  i=0
  while [ -e /proc/$m/stat ] && [ "$(cut -d' ' -f3 /proc/$m/stat)" != Z ]; do
    i=$((i + 1))
    [ $i -gt 100 ] && fail "mapper did not exit within 10 s of SIGTERM"
    sleep 0.05
  done
  t0=$(date +%s.%N)
  until_pane "^mapper +$m +stale" 5
  t1=$(date +%s.%N)
  dt=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
  echo "mapper row stale $dt s after the mapper exited"
  within "$dt" 0 3.0 || fail "stale after $dt s, expected within 3 s"
  grep -qE "^localizer +[0-9]+ +(running|degraded)" pane.txt || fail "localizer turned stale too"
  grep -qE "^icp_odometry +[0-9]+ +running" pane.txt || fail "icp_odometry turned stale too"
  cp pane.txt pane_stale.txt
  # A crash (SIGKILL): the launcher restarts icp-odometry; the row shows the new pid, no drops,
  # nothing lost, no allocations, 1 restart.
  c=$(started icp-odometry)
  kill -KILL "$c"
  wait_for "$log" "restart icp-odometry \(restart 1\) pid" 10
  c2=$(started icp-odometry)
  until_pane "^icp_odometry +$c2 +running +[0-9:]+ +[0-9.]+ +[0-9.]+ +0 +0 +0 +1 " 10
  $T send-keys -t mon q
  until_pane "monitor-exit-0" 5
  $T kill-server
  stop_stack
  grep -qE "mapper \(pid $m\) exited with status 0 after [0-9.]+ s; not restarted" "$log" ||
    fail "mapper exit line"
  ;;
*)
  echo "unknown case $case_name"
  exit 2
  ;;
esac
echo "PASS: $case_name"
exit 0
