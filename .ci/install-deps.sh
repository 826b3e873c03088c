#!/usr/bin/env bash
# Installs the Debian packages irtrack builds and tests with. Idempotent; needs root (or sudo).
# Usage: bash .ci/install-deps.sh [--full] [--cross]
#   --full   adds the Python/model side and ONNX tooling
#   --cross  adds the AArch64 cross compiler and qemu-user (NEON kernels built and tested)
set -euo pipefail
pkgs=(build-essential cmake ninja-build clang libclang-rt-14-dev
      libxsimd-dev libeigen3-dev nlohmann-json3-dev
      libgtest-dev libgmock-dev libbenchmark-dev libopencv-dev libonnx-dev libprotobuf-dev
      libonnx-testdata)
for arg in "$@"; do
  case "$arg" in
    --full) pkgs+=(protobuf-compiler python3-torch python3-onnx python3-opencv python3-numpy) ;;
    --cross) pkgs+=(g++-aarch64-linux-gnu qemu-user) ;;
    *) echo "install-deps: unknown option $arg" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
