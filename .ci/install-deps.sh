#!/usr/bin/env bash
# Installs the Debian packages irtrack builds and tests with. Idempotent; needs root (or sudo).
# Usage: bash .ci/install-deps.sh [--full]   (--full adds the Python/model side and ONNX tooling)
set -euo pipefail
pkgs=(build-essential cmake ninja-build clang libclang-rt-14-dev
      libxsimd-dev libeigen3-dev nlohmann-json3-dev
      libgtest-dev libgmock-dev libbenchmark-dev libopencv-dev)
if [ "${1:-}" = "--full" ]; then
  pkgs+=(libonnx-dev libprotobuf-dev protobuf-compiler libonnx-testdata
         python3-torch python3-onnx python3-opencv python3-numpy)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
