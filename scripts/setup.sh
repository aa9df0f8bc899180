#!/usr/bin/env bash
# Installs every Debian package vbc needs (idempotent), then configures and builds.
# Usage: scripts/setup.sh [--deps-only] [BUILD_DIR]
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libvisp-dev visp-images-data libapriltag-dev libopencv-dev libopencv-contrib-dev libeigen3-dev
  libsimbody-dev liburdfdom-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libtorch-dev libonnx-dev libprotobuf-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev zlib1g-dev libhdf5-dev
  libjpeg-dev libpng-dev libtiff-dev libwebp-dev libstb-dev   # image headers read before decoding
  libgtest-dev libgmock-dev googletest libbenchmark-dev libmujoco-dev
  libopenmpi-dev openmpi-bin
  libgloo-dev libopenblas0-openmp
  ffmpeg time jq
  clang-14 libclang-rt-14-dev lld-14   # the fuzz preset: clang, libFuzzer, sanitizers, linker
)

deps_only=0
if [[ "${1:-}" == "--deps-only" ]]; then deps_only=1; shift; fi
build_dir="${1:-build}"

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if (( ${#missing[@]} )); then
  echo "[setup] installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# LibTorch links libblas.so.3, which is Debian's reference BLAS unless an alternative is chosen.
# OpenBLAS's OpenMP build shares LibTorch's libgomp and its thread count (the pthread build,
# which outranks it in auto mode, runs a thread pool of its own): select it explicitly.
openblas=/usr/lib/x86_64-linux-gnu/openblas-openmp
for lib in libblas.so.3 liblapack.so.3; do
  name="$lib-x86_64-linux-gnu"
  if [[ "$(readlink -f "/etc/alternatives/$name")" != "$openblas/$lib" ]]; then
    SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
    echo "[setup] selecting $openblas/$lib for $name"
    $SUDO update-alternatives --set "$name" "$openblas/$lib"
  fi
done
(( deps_only )) && exit 0

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmake -S "$root" -B "$root/$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/$build_dir" -j "$(nproc)"
