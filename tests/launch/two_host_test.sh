#!/bin/sh
# tools/two-host-stack on 8 s of simulated driving: icp-odometry on "robot", the mapper on
# "base" (poses from the log's GROUND_TRUTH), joined by a veth pair. Clean link: every scan and
# pose crosses it (the mapper's input counts equal the log's, nothing lost) and the base's map
# agrees >= 0.999 with the lockstep mapper's on the same log. 5 % of the packets dropped (when
# nft is installed): both daemons keep running, the loss shows as stamp gaps on the mapper's
# periodic inputs, and the map still agrees >= 0.97: the kernel drops at random (nft numgen),
# and losing 4 of these 81 scans or their poses moved the agreement between 0.989 and 0.996 in
# repeated runs. The 0.99 bar of the full Intel run is measured by tools/live-stack.
# Usage: two_host_test.sh SOURCE_DIR BUILD_DIR OUT_DIR. Exit 77 = skipped.
set -eu
src=$1 build=$2 out=$3
ip netns add sextant-probe-$$ 2>/dev/null || { echo "ip netns not permitted here: skipped"; exit 77; }
ip netns del sextant-probe-$$
rm -rf "$out"
mkdir -p "$out"
cat >"$out/test.stack.conf" <<'STACK'
lcm-url = udpm://239.255.76.67:7667?ttl=0
[icp-odometry]
[mapper]
args = --pose_in GROUND_TRUTH --no_return_free_range 0 --origin_x -5 --origin_y -5 --width 800 --height 600 --snapshot_dir map --publish_period 5
STACK
"$build/tools/simulator/sextant-sim" --out "$out/sim.lcmlog" --duration 8 --quiet
"$build/daemons/mapper/sextant-mapper" --replay_in "$out/sim.lcmlog" --pose_in GROUND_TRUTH \
    --no_return_free_range 0 --origin_x -5 --origin_y -5 --width 800 --height 600 \
    --snapshot_dir "$out/lockstep_map" 2>"$out/lockstep_mapper.txt"

fail=0
check() {  # description, condition (shell test)
  if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi
}
# "  CHANNEL  in  messages dropped decode q_lost gaps" of one daemon's block in a report.
field() {  # report daemon channel column(3=messages, 6=q_lost, 7=gaps)
  awk -v d="$2" -v c="$3" -v k="$4" '/^== / { on = ($2 == d) } on && $1 == c && $2 == "in" { print $k }' "$1"
}
agreement() { awk '/agreement/ { print $NF }' "$1"; }

run() {  # name drop
  timeout --kill-after=10 90 "$src/tools/two-host-stack" --log "$out/sim.lcmlog" --out "$out/$1" \
      --stack "$out/test.stack.conf" --robot icp-odometry --base mapper --drop "$2" \
      >"$out/$1.txt" 2>&1 || { echo "FAIL: two-host-stack $1 exited $?"; cat "$out/$1.txt"; exit 1; }
  "$build/tools/map_tools/sextant-map-compare" "$out/$1/map/map_view.yaml" \
      "$out/lockstep_map/map_view.yaml" >"$out/$1_compare.txt"
  cat "$out/$1/status_report.txt" "$out/$1_compare.txt"
}

run clean 0
r=$out/clean/status_report.txt
check "mapper got every scan across the link" "[ \"$(field "$r" mapper LIDAR_FRONT 3)\" = \"$(field "$r" icp_odometry LIDAR_FRONT 3)\" ]"
check "mapper received scans" "[ \"$(field "$r" mapper LIDAR_FRONT 3)\" -gt 0 ]"
check "nothing lost on a clean link (scans)" "[ \"$(field "$r" mapper LIDAR_FRONT 7)\" = 0 ] && [ \"$(field "$r" mapper LIDAR_FRONT 6)\" = 0 ]"
check "nothing lost on a clean link (poses)" "[ \"$(field "$r" mapper GROUND_TRUTH 7)\" = 0 ]"
a=$(agreement "$out/clean_compare.txt")
check "clean-link map agrees >= 0.999 with lockstep ($a)" "awk -v a=$a 'BEGIN { exit !(a >= 0.999) }'"

if command -v nft >/dev/null; then
  run drop5 5
  r=$out/drop5/status_report.txt
  check "both daemons still running with 5 % loss" "[ \$(grep -cE '^== (icp_odometry|mapper) .* (running|degraded) ' \"$r\") = 2 ]"
  gaps=$(field "$r" mapper GROUND_TRUTH 7)
  check "the loss shows as stamp gaps on the mapper's poses ($gaps)" "[ \"$gaps\" -gt 0 ]"
  a=$(agreement "$out/drop5_compare.txt")
  check "5 %-loss map agrees >= 0.97 with lockstep ($a)" "awk -v a=$a 'BEGIN { exit !(a >= 0.97) }'"
else
  echo "nft not installed: the packet-loss case is skipped"
fi
exit "$fail"
