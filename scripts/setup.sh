#!/usr/bin/env bash
# Install every Debian package tstsim uses (when missing), then configure and build.
# Idempotent: with everything present it only runs an incremental build.
#   scripts/setup.sh [BUILD_DIR] [extra cmake args...]
# With -DTSTSIM_FUZZ=ON among the arguments it also installs clang-14 and libclang-rt-14-dev
# (libFuzzer) and builds only the fuzz targets.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
shift || true

packages=(
  build-essential cmake pkg-config git mold ninja-build
  libode-dev libeigen3-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  liboctomap-dev libassimp-dev libosmesa6-dev
  nlohmann-json3-dev libcli11-dev libpng-dev
  libzstd-dev liblz4-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  ffmpeg
  libsqlite3-dev gnuplot-nox
  python3 python3-jsonschema
)

fuzz=0
for arg in "$@"; do
  [ "$arg" = "-DTSTSIM_FUZZ=ON" ] && fuzz=1
done
((fuzz)) && packages+=(clang-14 libclang-rt-14-dev)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=${TSTSIM_JOBS:-2}
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  # A new build folder uses the Ninja generator (CMAKE_GENERATOR set by the caller wins): its
  # objects compile as soon as their sources' dependencies exist, not after every library the
  # target links is built, so the last objects (the tstsim command's) no longer form a serial
  # tail (docs/build.md, "The generator"). An existing folder keeps its generator.
  export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
fi
if [ ! -f "$build_dir/CMakeCache.txt" ] || [ "$#" -gt 0 ]; then
  # Release by default: -O3 without debug info keeps a clean build within CI's budget.
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@"
fi
if ((fuzz)) || grep -q "^TSTSIM_FUZZ:BOOL=ON" "$build_dir/CMakeCache.txt"; then
  cmake --build "$build_dir" -j"$jobs" --target fuzz_targets
else
  cmake --build "$build_dir" -j"$jobs"
fi
