#!/usr/bin/env bash
# Installs every Debian package t3dv needs to build, test and benchmark.
# Idempotent and quiet: runs `apt-get update` only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libeigen3-dev libdraco-dev draco libzstd-dev libopenimageio-dev openimageio-tools
  libgtest-dev libgmock-dev libxxhash-dev
  libcli11-dev nlohmann-json3-dev libtbb-dev libbenchmark-dev
  libmeshoptimizer-dev libnanoflann-dev libtinyobjloader-dev libembree-dev
  python3 python3-numpy python3-xxhash python3-zstandard
  graphviz chromium fonts-dejavu-core abigail-tools clang
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
