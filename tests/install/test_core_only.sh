#!/usr/bin/env bash
# SEXTANT_CORE_ONLY: the cores configure, build and install with Eigen and OctoMap alone, and an
# outside project links one of them.
#   test_core_only.sh SOURCE_DIR OUT_DIR
# The configure step runs with LCM (pkg-config), OpenCV, zlib, bzip2 and GoogleTest disabled, so
# it fails if the core-only path looks for any of them.
set -euo pipefail
src=$1 out=$2
fail() { echo "test_core_only: FAIL: $*" >&2; exit 1; }
rm -rf "$out"
mkdir -p "$out"
echo "== configure with SEXTANT_CORE_ONLY=ON and every other dependency disabled"
cmake -S "$src" -B "$out/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEXTANT_CORE_ONLY=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_ZLIB=ON -DCMAKE_DISABLE_FIND_PACKAGE_BZip2=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON --no-warn-unused-cli > "$out/configure.log" 2>&1 ||
  { cat "$out/configure.log"; fail "configure"; }
grep -q "lcm-gen" "$out/build/build.ninja" && fail "the core-only build runs lcm-gen"
echo "== build and install the cores"
cmake --build "$out/build" -j "${SEXTANT_JOBS:-2}" > "$out/build.log" 2>&1 ||
  { tail -50 "$out/build.log"; fail "build"; }
cmake --install "$out/build" --prefix "$out/stage" > "$out/install.log" 2>&1 ||
  { cat "$out/install.log"; fail "install"; }
[ -f "$out/stage/lib/libsextant_occupancy_grid.a" ] || fail "libsextant_occupancy_grid.a not installed"
ls "$out/stage/bin" 2>/dev/null | grep -q . && fail "a core-only install holds programs"
echo "== consumer project links Sextant::occupancy_grid from the core-only install"
cmake -S "$src/tests/install/consumer" -B "$out/consumer" -G Ninja -DCORE_ONLY=ON \
  -DCMAKE_PREFIX_PATH="$out/stage" > "$out/consumer-configure.log" 2>&1 ||
  { cat "$out/consumer-configure.log"; fail "consumer configure"; }
cmake --build "$out/consumer" > "$out/consumer-build.log" 2>&1 ||
  { cat "$out/consumer-build.log"; fail "consumer build"; }
"$out/consumer/consumer" || fail "consumer run"
echo "test_core_only: PASS"
