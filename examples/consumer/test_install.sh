#!/usr/bin/env bash
# CTest `install_consumer`: installs BUILD into a temporary prefix, builds
# main.cc against it with CMake (find_package) and with pkg-config, and runs
# both, which predict with the installed default model.
# Usage: test_install.sh BUILD_DIR
set -euo pipefail
build="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$here" -B "$work/cmake-build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/cmake-build" > "$work/build.log"
# Nothing of the build tree is needed: the source tree's model is hidden.
WRISTCOMPASS_MODEL= "$work/cmake-build/consumer" | tee "$work/cmake.out"
grep -q "model $work/prefix/share/wristcompass/default.wcm" "$work/cmake.out"
pc="$(dirname "$(find "$work/prefix" -name wristcompass.pc | head -1)")"
PKG_CONFIG_PATH="$pc" g++ -std=c++17 -O1 "$here/main.cc" -o "$work/consumer_pc" \
  $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs wristcompass)
"$work/consumer_pc"
# The whole pipeline from the installed library, on a real clip when ../shared is there.
clip="$here/../../../shared/data/hot3d_clips/clip-001907.mp4"
if [ -f "$clip" ]; then
  WRISTCOMPASS_MODEL= "$work/consumer_pc" "$clip" | tee "$work/run.out"
  grep -q "clip-001907: 150 of 150 frames with a rotation" "$work/run.out"
fi
# The installed CLI runs from the prefix too.
"$work/prefix/bin/wristcompass" --version
echo "install_consumer: CMake and pkg-config consumers built and ran against $work/prefix"
