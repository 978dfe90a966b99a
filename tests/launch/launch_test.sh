#!/bin/sh
# sextant-launch as a user runs it, on the build tree's daemons (found by the launcher's
# build-tree lookup) over memq:// (each daemon its own in-process bus: no network traffic).
# Usage: launch_test.sh CASE BUILD_DIR OUT_DIR
#   restart   a daemon killed with SIGKILL is restarted after 0.5 s, then 1 s (backoff doubles);
#             one that exits 0 is not restarted
#   signals   SIGTERM and SIGINT are forwarded to every daemon; all exit 0, the launcher exits 0;
#             a daemon ignoring SIGTERM is killed at --stop-timeout, or at once on a second signal
#   errors    unknown daemon / key, missing config, bad exec, a daemon exiting at start: exit
#             code and a message naming the stack file and line; --check with --bin-dir
#   orphans   the launcher killed with SIGKILL leaves no daemon running (PR_SET_PDEATHSIG)
# Every wait is bounded; a failure prints the launcher's output.
set -u
case_name=$1
build=$2
out=$3/$case_name
launch=$build/tools/launch/sextant-launch
src=$(cd "$(dirname "$0")/../../tools/launch" && pwd)
mkdir -p "$out"
rm -rf "$out"/*
cd "$out" || exit 1
log=$out/launch.log

L=
fail() {
  echo "FAIL: $*"
  echo "---- $log"
  cat "$log" 2>/dev/null
  [ -n "$L" ] && kill -KILL "$L" 2>/dev/null  # its daemons stop by PR_SET_PDEATHSIG
  exit 1
}

# wait_for PATTERN SECONDS: until the launcher's output matches PATTERN (grep -E). Every start
# truncates $log first, in this shell: the background job's own redirection may happen after
# the next wait_for has read the previous run's lines.
wait_for() {
  i=0
  while ! grep -qE "$1" "$log" 2>/dev/null; do
    i=$((i + 1))
    [ $i -gt $(($2 * 10)) ] && fail "no line matching '$1' within $2 s"
    sleep 0.1
  done
}

# gone PID: the process has exited (absent, or a zombie nobody reaped yet).
gone() {
  [ ! -e /proc/$1/stat ] && return 0
  [ "$(cut -d' ' -f3 /proc/$1/stat 2>/dev/null)" = Z ] && return 0
  [ ! -e /proc/$1/stat ]
}

# wait_gone PID SECONDS
wait_gone() {
  i=0
  until gone "$1"; do
    i=$((i + 1))
    [ $i -gt $(($2 * 10)) ] && fail "pid $1 still running after $2 s"
    sleep 0.1
  done
}

# started NAME: pid of the last "start NAME" / "restart NAME" line.
started() {
  grep -E "sextant-launch: (re)?start $1 " "$log" | tail -n 1 | sed -E 's/.* pid ([0-9]+).*/\1/'
}

# wait_launcher PID SECONDS: waits for the launcher to exit and sets rc.
wait_launcher() {
  i=0
  while kill -0 "$1" 2>/dev/null && ! gone "$1"; do
    i=$((i + 1))
    if [ $i -gt $(($2 * 10)) ]; then
      kill -KILL "$1"
      fail "launcher still running after $2 s"
    fi
    sleep 0.1
  done
  wait "$1"
  rc=$?
}

case $case_name in
restart)
  printf 'lcm-url = memq://\n[mapper]\n[localizer]\n' > stack.conf
  : > "$log"
  "$launch" stack.conf > "$log" 2>&1 &
  L=$!
  wait_for "start localizer pid" 10
  wait_for "effective config: scan_in=LIDAR_FRONT pose_in" 10
  m1=$(started mapper)
  kill -KILL "$m1"
  wait_for "mapper \(pid $m1\) killed by signal 9 \(Killed\) after [0-9.]+ s; restart 1 in 0.5 s" 5
  wait_for "restart mapper \(restart 1\) pid" 5
  m2=$(started mapper)
  [ "$m2" != "$m1" ] || fail "no new mapper pid"
  kill -0 "$m2" || fail "restarted mapper $m2 is not running"
  grep -q daemons/mapper/sextant-mapper /proc/"$m2"/cmdline || fail "pid $m2 is not the mapper"
  # Killed again within the start grace (5 s): the delay doubles.
  kill -KILL "$m2"
  wait_for "mapper \(pid $m2\) killed by signal 9 \(Killed\) after [0-9.]+ s; restart 2 in 1.0 s" 5
  wait_for "restart mapper \(restart 2\) pid" 5
  m3=$(started mapper)
  kill -TERM "$L"
  wait_launcher "$L" 30
  [ "$rc" -eq 0 ] || fail "launcher exit code $rc, expected 0"
  for p in "$m1" "$m2" "$m3" "$(started localizer)"; do wait_gone "$p" 5; done
  [ "$(grep -c 'sextant-launch: start localizer' "$log")" -eq 1 ] || fail "localizer restarted"
  # A daemon that exits 0 (here: --help) is not restarted, and the launcher then ends with 0.
  printf '[mapper]\nargs = --help\n' > once.conf
  : > "$log"
  "$launch" once.conf > "$log" 2>&1 &
  L=$!
  wait_launcher "$L" 10
  [ "$rc" -eq 0 ] || fail "launcher exit code $rc after a daemon exited 0"
  grep -qE "mapper \(pid [0-9]+\) exited with status 0 after [0-9.]+ s; not restarted" "$log" ||
    fail "no 'not restarted' line"
  grep "restart" "$log" | grep -vq "not restarted" && fail "restarted a daemon that exited 0"
  ;;
signals)
  for sig in TERM INT; do
    printf 'lcm-url = memq://\n[mapper]\n[localizer]\n[icp-odometry]\n' > stack.conf
    : > "$log"
    "$launch" stack.conf > "$log" 2>&1 &
    L=$!
    wait_for "start icp-odometry pid" 10
    i=0
    while [ "$(grep -c 'effective config:' "$log")" -lt 3 ]; do
      i=$((i + 1))
      [ $i -gt 100 ] && fail "the three daemons did not print their effective config in 10 s"
      sleep 0.1
    done
    pids="$(started mapper) $(started localizer) $(started icp-odometry)"
    kill -$sig "$L"
    wait_launcher "$L" 30
    [ "$rc" -eq 0 ] || fail "SIG$sig: launcher exit code $rc, expected 0"
    for p in $pids; do wait_gone "$p" 5; done
    for d in mapper localizer icp-odometry; do
      grep -qE "sextant-launch: $d \(pid [0-9]+\): sending $sig" "$log" || fail "SIG$sig not sent to $d"
      grep -qE "sextant-launch: $d \(pid [0-9]+\) exited with status 0 after" "$log" ||
        fail "SIG$sig: $d did not exit 0"
    done
    grep -q "sextant-launch: all daemons stopped" "$log" || fail "no final line"
    grep -q "restart" "$log" && fail "SIG$sig: a daemon was restarted while stopping"
  done
  # A daemon that ignores SIGTERM is killed --stop-timeout seconds later (exit code 1); a second
  # signal kills at once.
  printf '#!/bin/sh\ntrap "" TERM\necho deaf-started >&2\nwhile :; do sleep 0.1; done\n' > deaf.sh
  chmod 755 deaf.sh
  printf '[mapper]\nexec = deaf.sh\n[localizer]\nargs = --lcm_url memq://\n' > deaf.conf
  for second in no yes; do
    stop_s=1
    [ $second = yes ] && stop_s=60
    : > "$log"
    "$launch" --stop-timeout $stop_s deaf.conf > "$log" 2>&1 &
    L=$!
    wait_for "deaf-started" 10
    wait_for "effective config:" 10
    kill -TERM "$L"
    if [ $second = yes ]; then
      wait_for "localizer \(pid [0-9]+\) exited with status 0" 10
      kill -TERM "$L"
    fi
    wait_launcher "$L" 20
    [ "$rc" -eq 1 ] || fail "a daemon killed at the stop timeout: exit code $rc, expected 1"
    grep -qE "mapper \(pid [0-9]+\) killed by signal 9 \(Killed\)" "$log" || fail "deaf daemon not killed"
    grep -qE "localizer \(pid [0-9]+\) exited with status 0" "$log" || fail "localizer not stopped in order"
    if [ $second = no ]; then
      grep -qF "sextant-launch: mapper (pid $(started mapper)) still running 1 s after the signal: SIGKILL" "$log" ||
        fail "no stop-timeout line"
    else
      grep -q "still running" "$log" && fail "the second signal did not kill at once"
    fi
  done
  ;;
errors)
  # expect_error CODE MESSAGE ARGS...: the launcher exits CODE and prints MESSAGE (fixed string).
  expect_error() {
    code=$1
    msg=$2
    shift 2
    timeout 60 "$launch" "$@" > "$log" 2>&1
    rc=$?
    [ "$rc" -eq "$code" ] || fail "'$*': exit code $rc, expected $code"
    grep -qF -- "$msg" "$log" || fail "'$*': no message '$msg'"
  }
  printf 'lcm-url = memq://\n\n[mapr]\n' > unknown.conf
  expect_error 2 "sextant-launch: unknown.conf:3: unknown daemon 'mapr' (known: mapper, localizer, icp-odometry, tracker, odometry)" unknown.conf
  printf '[localizer]\n# the mapper\n[mapper]\nconfig = nothere.conf\n' > missing.conf
  expect_error 2 "sextant-launch: missing.conf:4: mapper: config file '$out/nothere.conf' not found" missing.conf
  printf '[mapper]\nconifg = mapper.conf\n' > key.conf
  expect_error 2 "sextant-launch: key.conf:2: unknown key 'conifg' (in a [daemon]: config, args, exec)" key.conf
  printf 'not a program\n' > notexec
  chmod 644 notexec
  printf '[mapper]\nexec = notexec\n' > exec.conf
  expect_error 2 "sextant-launch: exec.conf:2: exec '$out/notexec' is not an executable file" exec.conf
  printf '[mapper]\n[mapper]\n' > twice.conf
  expect_error 2 "sextant-launch: twice.conf:2: daemon 'mapper' already listed at line 1" twice.conf
  printf '[mapper]\nargs = --scan_in "A B\n' > quote.conf
  expect_error 2 "sextant-launch: quote.conf:2: args: unterminated quote" quote.conf
  expect_error 2 "sextant-launch: nofile.conf: cannot open the stack file" nofile.conf
  expect_error 2 "sextant-launch: command line: unknown option '--bogus' (see --help)" --bogus unknown.conf
  # A daemon that exits at start (a parameter its table does not have): given up after three
  # tries, naming the stack file and its section's line; the rest of the stack is stopped.
  printf 'lcm-url = memq://\n[localizer]\n\n[mapper]\nconfig = mapper.conf\nargs = --no_such_parameter 1\n' > start.conf
  printf 'scan_in = LIDAR_FRONT\n' > mapper.conf
  expect_error 1 "sextant-launch: start.conf:4: mapper exited with status 2 within 5.0 s of its start, 3 times in a row: giving up; stopping the stack" \
    --max-start-failures 3 --backoff-initial 0.05 start.conf
  grep -q "unknown option '--no_such_parameter'" "$log" || fail "the daemon's own message is missing"
  [ "$(grep -cE 'sextant-launch: (re)?start mapper' "$log")" -eq 3 ] || fail "mapper not started 3 times"
  grep -qE "localizer \(pid [0-9]+\) exited with status 0" "$log" || fail "localizer not stopped"
  # --check: the resolved commands; --bin-dir is searched first, --lcm-url overrides the file.
  mkdir -p bin
  ln -sf "$build/daemons/mapper/sextant-mapper" bin/sextant-mapper
  timeout 10 "$launch" --check --bin-dir "$out/bin" --lcm-url memq://check start.conf > "$log" 2>&1 ||
    fail "--check failed"
  grep -qxF "LCM_DEFAULT_URL=memq://check" "$log" || fail "--lcm-url not applied"
  grep -qxF "$out/bin/sextant-mapper --config $out/mapper.conf --no_such_parameter 1" "$log" ||
    fail "--bin-dir not searched first"
  grep -qxF "$build/daemons/localizer/sextant-localizer" "$log" || fail "build-tree lookup"
  # The README's example stack file reads and resolves.
  timeout 10 "$launch" --check "$src/replay.stack.conf" > "$log" 2>&1 || fail "example stack file"
  grep -qxF "LCM_DEFAULT_URL=udpm://239.255.76.67:7667?ttl=0" "$log" || fail "example: lcm-url"
  grep -qxF "$build/daemons/mapper/sextant-mapper --snapshot_dir /tmp/sextant-replay-map" "$log" ||
    fail "example: mapper args"
  [ "$(wc -l < "$log")" -eq 4 ] || fail "example: expected the URL and three commands"
  timeout 10 "$launch" --help > "$log" 2>&1 || fail "--help exit code"
  grep -q "^usage: sextant-launch \[options\] <stack>" "$log" || fail "--help text"
  ;;
orphans)
  printf 'lcm-url = memq://\n[mapper]\n[localizer]\n' > stack.conf
  : > "$log"
  "$launch" stack.conf > "$log" 2>&1 &
  L=$!
  wait_for "start localizer pid" 10
  i=0
  while [ "$(grep -c 'effective config:' "$log")" -lt 2 ]; do
    i=$((i + 1))
    [ $i -gt 100 ] && fail "the daemons did not print their effective config in 10 s"
    sleep 0.1
  done
  m=$(started mapper)
  l=$(started localizer)
  kill -KILL "$L"
  wait "$L"
  wait_gone "$m" 5
  wait_gone "$l" 5
  # SIGTERM from PR_SET_PDEATHSIG is an orderly stop: the localizer prints its summary.
  wait_for "localizer: [0-9]+ filter updates" 5
  ;;
*)
  echo "unknown case $case_name"
  exit 2
  ;;
esac
echo "PASS: $case_name"
exit 0
