#!/usr/bin/env bash
# What a user installing Sextant gets, checked end to end from one build tree:
#   1. cmake --install into a staging prefix: executables, headers, libraries, CMake package,
#      .lcm files, example configs and systemd units, each where the README says;
#   2. an outside project (consumer/) configured against the staged prefix with find_package,
#      built and run;
#   3. the staged systemd units pass systemd-analyze verify;
#   4. cpack -G DEB: the package's files, its Debian dependencies and conffiles, and that apt
#      would install it on this machine (apt-get --simulate).
# Usage: test_install.sh BUILD_DIR SOURCE_DIR OUT_DIR "CONSUMER_CXX_FLAGS"
set -euo pipefail
build=$1
src=$2
out=$3
consumer_flags=${4:-}
fail() { echo "FAIL: $*" >&2; exit 1; }

rm -rf "$out"
mkdir -p "$out"
stage=$out/stage
echo "== cmake --install $build --prefix $stage"
cmake --install "$build" --prefix "$stage" > "$out/install.log"

daemons="mapper localizer icp-odometry tracker odometry"
for d in $daemons; do
  [ -x "$stage/bin/sextant-$d" ] || fail "bin/sextant-$d missing"
  [ -f "$stage/etc/sextant/$d.conf" ] || fail "etc/sextant/$d.conf missing"
  unit=$stage/lib/systemd/system/sextant-$d.service
  [ -f "$unit" ] || fail "lib/systemd/system/sextant-$d.service missing"
  grep -qx "ExecStart=$stage/bin/sextant-$d --config $stage/etc/sextant/$d.conf" "$unit" ||
    fail "$unit: ExecStart does not name the staged binary and config"
  # The example config is the daemon's own defaults: it must read back without error (the
  # tracker's names the colour model the user still has to train, and says so).
  if [ "$d" = tracker ]; then
    if "$stage/bin/sextant-$d" --config "$stage/etc/sextant/$d.conf" --print-config \
         > /dev/null 2> "$out/tracker-conf.err"; then
      fail "sextant-tracker accepted a config whose model file does not exist"
    fi
    grep -q "model: /etc/sextant/ball_model.txt: cannot open" "$out/tracker-conf.err" ||
      fail "sextant-tracker: $(cat "$out/tracker-conf.err")"
  else
    "$stage/bin/sextant-$d" --config "$stage/etc/sextant/$d.conf" --print-config > /dev/null ||
      fail "sextant-$d rejects its own example config"
  fi
done
[ -f "$stage/lib/systemd/system/sextant.target" ] || fail "sextant.target missing"
for t in sextant-logplayer sextant-log-convert sextant-sim sextant-map-from-carmen sextant-register; do
  [ -x "$stage/bin/$t" ] || fail "bin/$t missing"
done
ls "$stage/bin" | grep -v '^sextant-' && fail "bin/ holds executables not named sextant-*"
[ -f "$stage/lib/cmake/Sextant/SextantConfig.cmake" ] || fail "CMake package missing"
[ -f "$stage/include/sextant/laser_scan_t.hpp" ] || fail "generated message headers missing"
[ -f "$stage/include/sextant/occupancy_grid/occupancy_grid.hpp" ] || fail "core headers missing"
[ -f "$stage/share/sextant/lcmtypes/laser_scan_t.lcm" ] || fail ".lcm files missing"
# The Java message types and sextant-spy, when the build has them (cmake/SextantBindings.cmake).
if [ -f "$build/lcmtypes/sextant_lcmtypes.jar" ]; then
  [ -f "$stage/share/java/sextant_lcmtypes.jar" ] || fail "share/java/sextant_lcmtypes.jar missing"
  [ -x "$stage/bin/sextant-spy" ] || fail "bin/sextant-spy missing"
  "$stage/bin/sextant-spy" --help > /dev/null || fail "sextant-spy --help"
fi
grep -q '^snapshot_dir = /var/lib/sextant/mapper$' "$stage/etc/sextant/mapper.conf" ||
  fail "mapper.conf does not keep maps in the unit's StateDirectory"
echo "install: $(find "$stage" -type f | wc -l) files"

echo "== consumer project against the staged install"
cmake -S "$src/tests/install/consumer" -B "$out/consumer" -G Ninja \
  -DCMAKE_PREFIX_PATH="$stage" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="$consumer_flags" -DCMAKE_EXE_LINKER_FLAGS="$consumer_flags" \
  > "$out/consumer-configure.log" || { cat "$out/consumer-configure.log"; fail "consumer configure"; }
cmake --build "$out/consumer" > "$out/consumer-build.log" ||
  { cat "$out/consumer-build.log"; fail "consumer build"; }
"$out/consumer/consumer" || fail "consumer run"

echo "== systemd-analyze verify"
( cd "$stage/lib/systemd/system" &&
  SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no sextant.target sextant-*.service ) \
  > "$out/verify.log" 2>&1 || { cat "$out/verify.log"; fail "systemd-analyze verify"; }
if [ -s "$out/verify.log" ]; then cat "$out/verify.log"; fail "systemd-analyze verify warned"; fi

echo "== cpack -G DEB"
( cd "$build" && cpack -G DEB -B "$out/deb" > "$out/cpack.log" 2>&1 ) ||
  { cat "$out/cpack.log"; fail "cpack"; }
deb=$(ls "$out"/deb/sextant_*.deb)
dpkg-deb -c "$deb" | awk '{print $6}' > "$out/deb-files.txt"
for f in ./usr/bin/sextant-mapper ./usr/bin/sextant-localizer ./usr/bin/sextant-icp-odometry \
         ./usr/bin/sextant-tracker ./etc/sextant/mapper.conf ./etc/sextant/localizer.conf \
         ./usr/lib/systemd/system/sextant-mapper.service ./usr/lib/systemd/system/sextant.target \
         ./usr/lib/cmake/Sextant/SextantConfig.cmake ./usr/include/sextant/laser_scan_t.hpp; do
  grep -qx "$f" "$out/deb-files.txt" || fail "$deb lacks $f"
done
dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/lib/systemd/system/sextant-mapper.service |
  grep -qx 'ExecStart=/usr/bin/sextant-mapper --config /etc/sextant/mapper.conf' ||
  fail "the packaged unit does not start /usr/bin/sextant-mapper with /etc/sextant/mapper.conf"
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for p in liblcm1 libopencv-core libsystemd0 liboctomap libstdc++6 liblcm-bin; do
  echo "$depends" | grep -q "$p" || fail "Depends lacks $p"
done
recommends=$(dpkg-deb -f "$deb" Recommends)
for p in liblcm-java libjchart2d-java java-runtime-headless; do
  echo "$recommends" | grep -q "$p" || fail "Recommends lacks $p (sextant-spy needs it)"
done
dpkg-deb -e "$deb" "$out/deb-control"
grep -qx /etc/sextant/mapper.conf "$out/deb-control/conffiles" || fail "configs are not conffiles"
apt-get install --simulate --no-install-recommends "$deb" > "$out/apt-simulate.log" 2>&1 ||
  { cat "$out/apt-simulate.log"; fail "apt-get would not install $deb"; }
echo "package: $(basename "$deb"), $(wc -l < "$out/deb-files.txt") entries"
echo "install test passed"
