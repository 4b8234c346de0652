#!/usr/bin/env bash
# Shared set-up for tools/demo.sh and tools/test.sh: install missing Debian packages, then
# configure and build incrementally in build/ (Release). Sourced, not run.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${ENGINE_BUILD_DIR:-$ROOT/build}"

# Every Debian 12 package the project builds, tests or demos with (see ../shared/TOOLCHAIN.md).
ENGINE_PACKAGES=(
  build-essential cmake pkg-config git
  mesa-vulkan-drivers libvulkan-dev vulkan-tools vulkan-validationlayers spirv-tools
  glslang-tools glslang-dev libglfw3-dev xvfb xauth
  libglm-dev libtinygltf-dev libstb-dev nlohmann-json3-dev
  libopenni2-dev libopenni2-0 libfreenect-dev libfreenect0.5
  libcli11-dev libfmt-dev libimgui-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  ffmpeg
  clang libclang-rt-14-dev
)

engine_install_deps() {
  local missing=()
  for p in "${ENGINE_PACKAGES[@]}"; do
    if [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)" != "install ok installed" ]; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  if [ "$(id -u)" -eq 0 ]; then
    echo "Installing ${#missing[@]} missing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "Missing Debian packages. Run this once, then re-run $0:"
    echo "  sudo apt-get install -y --no-install-recommends ${missing[*]}"
    exit 1
  fi
}

engine_build() {
  local jobs="${ENGINE_JOBS:-2}"
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@"
  fi
  cmake --build "$BUILD_DIR" -j"$jobs"
}
